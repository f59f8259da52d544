/* The model compiled into the TopDrive FMU: one model; the `controller` parameter
 * selects the control law inside it. */
#include <stdio.h>

#include "fmi2/instance.h"

extern const ModelOps TOPDRIVE_MODEL;

const ModelOps *model_ops(const Instance *inst)
{
    (void)inst;
    return &TOPDRIVE_MODEL;
}

const char *model_selection(const Instance *inst, char *buffer, size_t size)
{
    const char *item = enumeration_item("ControllerKind", (int)V(inst, controller));
    snprintf(buffer, size, "controller = %d (%s)", (int)V(inst, controller),
             item ? item : "not an item of ControllerKind");
    return buffer;
}
