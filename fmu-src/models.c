/* The models compiled into this FMU, by the value of the `model` parameter. */
#include <stddef.h>

#include "instance.h"

extern const ModelOps DLPM_MODEL;

const ModelOps *model_ops(int model_kind)
{
    switch (model_kind) {
    case ModelKind_dlpm: return &DLPM_MODEL;
    default: return NULL;
    }
}
