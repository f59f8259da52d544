/* The models compiled into the Drillstring FMU, selected by the `model` parameter. */
#include <stdio.h>

#include "fmi2/instance.h"

extern const ModelOps DLPM_MODEL;
extern const ModelOps FE_MODEL;
extern const ModelOps LUMPED_MODEL;

const ModelOps *model_ops(const Instance *inst)
{
    switch ((int)V(inst, model)) {
    case ModelKind_dlpm: return &DLPM_MODEL;
    case ModelKind_fe: return &FE_MODEL;
    case ModelKind_lumped: return &LUMPED_MODEL;
    default: return NULL;
    }
}

const char *model_selection(const Instance *inst, char *buffer, size_t size)
{
    const char *item = enumeration_item("ModelKind", (int)V(inst, model));
    snprintf(buffer, size, "model = %d (%s)", (int)V(inst, model), item ? item : "not an item of ModelKind");
    return buffer;
}
