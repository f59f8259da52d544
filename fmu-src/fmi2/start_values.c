/* Start values and resources of the FMI 2.0 layer: fmuResourceLocation decoded to a
 * local folder, the table's start values and resources/start_values.csv over them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2/internal.h"

static int hex_digit(char ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* fmuResourceLocation as a local path: file:/p, file:///p and file://localhost/p,
 * percent-decoded (RFC 8089, RFC 3986).  NULL when it is no local file URI or does
 * not decode: the only resource is optional (start_values.csv), so the caller warns. */
char *resource_path(const char *uri)
{
    const char *p = uri;
    const char *scheme = "file:";
    char *path, *q;
    int i;
    if (!uri) return NULL;
    for (i = 0; scheme[i]; i++, p++)
        if (*p == 0 || (*p | 0x20) != scheme[i]) return NULL;
    if (p[0] == '/' && p[1] == '/') {
        p += 2;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
        else if (*p != '/')
            return NULL; /* file://host/...: not on this machine */
    }
    if (*p != '/') return NULL;
    path = (char *)malloc(strlen(p) + 1);
    if (!path) return NULL;
    for (q = path; *p; p++) {
        if (*p == '%') {
            int hi = hex_digit(p[1]), lo = hi < 0 ? -1 : hex_digit(p[2]);
            if (lo < 0 || (hi == 0 && lo == 0)) {
                free(path);
                return NULL;
            }
            *q++ = (char)(hi * 16 + lo);
            p += 2;
        } else {
            *q++ = *p;
        }
    }
    *q = 0;
#ifdef _WIN32
    /* file:///C:/dir -> C:/dir */
    if (path[0] == '/' && path[1] && path[2] == ':') memmove(path, path + 1, strlen(path));
#endif
    while (q > path + 1 && q[-1] == '/') *--q = 0;
    return path;
}

void set_start_values(Instance *inst) { memcpy(inst->values, inst->starts, sizeof inst->values); }

/* Start values from resources/start_values.csv, if the FMU has one: lines
 * "name,value" (a header "name,value", blank lines and '#' comments allowed) for
 * parameters and inputs.  This is how one binary ships as packages with other
 * defaults (e.g. one per model for the cross-check); the package's
 * modelDescription.xml states the same start values. */
static int read_start_values(Instance *inst)
{
    char path[4096], line[512];
    FILE *f;
    int number = 0, bad = 0;
    if (!inst->resource_dir) return 0;
    if (snprintf(path, sizeof path, "%s/start_values.csv", inst->resource_dir) >= (int)sizeof path) return 0;
    f = fopen(path, "r");
    if (!f) return 0; /* no start values in this package */
    while (!bad && fgets(line, sizeof line, f)) {
        char *comma, *end, *name = line;
        double value;
        int i;
        number++;
        line[strcspn(line, "\r\n")] = 0;
        while (*name == ' ') name++;
        if (*name == 0 || *name == '#' || (number == 1 && strcmp(name, "name,value") == 0)) continue;
        comma = strchr(name, ',');
        if (comma) *comma = 0;
        for (i = 0; i < VARIABLE_COUNT && strcmp(VARIABLES[i].name, name) != 0; i++) {
        }
        value = comma ? strtod(comma + 1, &end) : 0.0;
        if (i == VARIABLE_COUNT || !comma || end == comma + 1 || *end != 0 || !isfinite(value) ||
            (VARIABLES[i].causality != CAUSALITY_PARAMETER && VARIABLES[i].causality != CAUSALITY_INPUT)) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                         "fmi2Instantiate: %s line %d: expected \"name,value\" with the name of a parameter or input "
                         "and a finite number",
                         path, number);
            bad = 1;
        } else {
            inst->starts[VARIABLES[i].vr] = value;
            LOG_CALL(inst, "fmi2Instantiate: start value %s = %.17g from %s", name, value, path);
        }
    }
    fclose(f);
    return bad;
}

int load_start_values(Instance *inst)
{
    int i;
    for (i = 0; i < VARIABLE_COUNT; i++) inst->starts[VARIABLES[i].vr] = VARIABLES[i].start;
    return read_start_values(inst);
}
