/* fmu_driver - a minimal FMI 2.0 Co-Simulation importer for benchmarking.
 *
 * Loads a shared library with dlopen, runs one fixed-step simulation, times
 * every fmi2DoStep and prints one JSON line with the statistics on stdout.
 *
 *   fmu_driver SO FMU_ROOT [--real VR=X]... [--int VR=N]... [--bool VR=0|1]...
 *              [--start T0] [--stop T] [--step H] [--output VR]
 *              [--bool-output VR] [--csv FILE] [--log]
 *
 * FMU_ROOT is the unzipped FMU (modelDescription.xml, resources/).
 * wall_time covers the stepping loop (fmi2DoStep plus reading the outputs),
 * init_time fmi2Instantiate to fmi2ExitInitializationMode; the percentiles
 * are of single fmi2DoStep calls (clock_ns: the cost of one clock read);
 * the output statistics exclude t = start.
 * The CSV has one row per communication point, t = start included.
 * Exit codes: 0 ok, 1 the FMU returned an error, 2 usage or loading error.
 */
#define _XOPEN_SOURCE 700 /* realpath, clock_gettime */

#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h"

#define MAX_SETTERS 256

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2DoStepTYPE *doStep;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2GetRealTYPE *getReal;
    fmi2GetBooleanTYPE *getBoolean;
} Api;

typedef struct {
    char kind; /* 'r' real, 'i' integer (also enumerations), 'b' boolean */
    fmi2ValueReference vr;
    double value;
} Setter;

typedef struct {
    const char *so_path;
    const char *fmu_root;
    const char *csv_path;
    double start, stop, step;
    fmi2ValueReference output_vr;
    int has_bool_output;
    fmi2ValueReference bool_output_vr;
    int logging;
    Setter setters[MAX_SETTERS];
    int n_setters;
} Options;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list args;
    (void)env;
    fprintf(stderr, "[%s] %s status=%d: ", category ? category : "", instance ? instance : "", (int)status);
    /* FMI 2.0: the message is a printf format with the variadic arguments. */
    va_start(args, message);
    vfprintf(stderr, message ? message : "", args);
    va_end(args);
    fputc('\n', stderr);
}

static void usage(void)
{
    fprintf(stderr, "usage: fmu_driver SO FMU_ROOT [--real VR=X]... [--int VR=N]...\n"
                    "                  [--bool VR=0|1]... [--start T0] [--stop T]\n"
                    "                  [--step H] [--output VR] [--bool-output VR]\n"
                    "                  [--csv FILE] [--log]\n");
}

static int parse_double(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return end != s && *end == '\0';
}

static int parse_vr(const char *s, fmi2ValueReference *out)
{
    char *end;
    unsigned long v = strtoul(s, &end, 10);
    if (end == s || *end != '\0' || v > 0xFFFFFFFFUL) return 0;
    *out = (fmi2ValueReference)v;
    return 1;
}

static int parse_setter(char kind, const char *arg, Options *o)
{
    char buf[128];
    char *eq;
    Setter *s;
    if (o->n_setters >= MAX_SETTERS || strlen(arg) >= sizeof buf) return 0;
    strcpy(buf, arg);
    eq = strchr(buf, '=');
    if (!eq) return 0;
    *eq = '\0';
    s = &o->setters[o->n_setters];
    s->kind = kind;
    if (!parse_vr(buf, &s->vr) || !parse_double(eq + 1, &s->value)) return 0;
    o->n_setters++;
    return 1;
}

static int parse_args(int argc, char **argv, Options *o)
{
    int i;
    memset(o, 0, sizeof *o);
    o->stop = 100.0;
    o->step = 0.001;
    o->output_vr = 100; /* bit_speed */
    if (argc < 3) return 0;
    o->so_path = argv[1];
    o->fmu_root = argv[2];
    for (i = 3; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int ok = 1;
        if (!strcmp(a, "--log")) {
            o->logging = 1;
            continue;
        }
        if (!v) {
            fprintf(stderr, "fmu_driver: %s needs a value\n", a);
            return 0;
        }
        if (!strcmp(a, "--real")) ok = parse_setter('r', v, o);
        else if (!strcmp(a, "--int"))
            ok = parse_setter('i', v, o);
        else if (!strcmp(a, "--bool"))
            ok = parse_setter('b', v, o);
        else if (!strcmp(a, "--start"))
            ok = parse_double(v, &o->start);
        else if (!strcmp(a, "--stop"))
            ok = parse_double(v, &o->stop);
        else if (!strcmp(a, "--step"))
            ok = parse_double(v, &o->step) && o->step > 0;
        else if (!strcmp(a, "--output"))
            ok = parse_vr(v, &o->output_vr);
        else if (!strcmp(a, "--bool-output"))
            ok = o->has_bool_output = parse_vr(v, &o->bool_output_vr);
        else if (!strcmp(a, "--csv"))
            o->csv_path = v;
        else {
            fprintf(stderr, "fmu_driver: unknown option %s\n", a);
            return 0;
        }
        if (!ok) {
            fprintf(stderr, "fmu_driver: bad value for %s: '%s'\n", a, v);
            return 0;
        }
        i++;
    }
    if (!(o->stop > o->start)) {
        fprintf(stderr, "fmu_driver: --stop (%g) must exceed --start (%g)\n", o->stop, o->start);
        return 0;
    }
    return 1;
}

/* The GUID is the first guid="..." in modelDescription.xml (it sits on the
 * root element); a full XML parser is not worth a dependency here. */
static int read_guid(const char *fmu_root, char *guid, size_t size)
{
    char path[PATH_MAX + 32];
    char *text, *p, *q;
    long n;
    FILE *f;
    int ok = 0;
    snprintf(path, sizeof path, "%s/modelDescription.xml", fmu_root);
    f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fmu_driver: cannot open %s\n", path);
        return 0;
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = n > 0 ? malloc((size_t)n + 1) : NULL;
    if (text && fread(text, 1, (size_t)n, f) == (size_t)n) {
        text[n] = '\0';
        p = strstr(text, "guid=\"");
        if (p) {
            p += 6;
            q = strchr(p, '"');
            if (q && (size_t)(q - p) < size) {
                memcpy(guid, p, (size_t)(q - p));
                guid[q - p] = '\0';
                ok = 1;
            }
        }
    }
    if (!ok) fprintf(stderr, "fmu_driver: no guid=\"...\" in %s\n", path);
    free(text);
    fclose(f);
    return ok;
}

static void *resolve(void *lib, const char *name, int *missing)
{
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "fmu_driver: symbol %s not found\n", name);
        *missing = 1;
    }
    return p;
}

static int load_api(void *lib, Api *api)
{
    int missing = 0;
    api->instantiate = resolve(lib, "fmi2Instantiate", &missing);
    api->freeInstance = resolve(lib, "fmi2FreeInstance", &missing);
    api->setupExperiment = resolve(lib, "fmi2SetupExperiment", &missing);
    api->enterInitializationMode = resolve(lib, "fmi2EnterInitializationMode", &missing);
    api->exitInitializationMode = resolve(lib, "fmi2ExitInitializationMode", &missing);
    api->terminate = resolve(lib, "fmi2Terminate", &missing);
    api->doStep = resolve(lib, "fmi2DoStep", &missing);
    api->setReal = resolve(lib, "fmi2SetReal", &missing);
    api->setInteger = resolve(lib, "fmi2SetInteger", &missing);
    api->setBoolean = resolve(lib, "fmi2SetBoolean", &missing);
    api->getReal = resolve(lib, "fmi2GetReal", &missing);
    api->getBoolean = resolve(lib, "fmi2GetBoolean", &missing);
    return !missing;
}

static int apply_setter(const Api *api, fmi2Component c, const Setter *s)
{
    fmi2Status st;
    if (s->kind == 'r') {
        fmi2Real x = s->value;
        st = api->setReal(c, &s->vr, 1, &x);
    } else if (s->kind == 'i') {
        fmi2Integer x = (fmi2Integer)s->value;
        st = api->setInteger(c, &s->vr, 1, &x);
    } else {
        fmi2Boolean x = s->value != 0.0 ? fmi2True : fmi2False;
        st = api->setBoolean(c, &s->vr, 1, &x);
    }
    if (st > fmi2Warning) {
        fprintf(stderr, "fmu_driver: setting vr %u = %g failed (status %d)\n", (unsigned)s->vr, s->value, (int)st);
        return 0;
    }
    return 1;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Cost of one now_s() call, to judge what the per-step timing itself adds. */
static double clock_cost_s(void)
{
    int i, n = 10000;
    double a = now_s(), b = a;
    for (i = 0; i < n; i++) b = now_s();
    return (b - a) / n;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest-rank percentile of a sorted array. */
static double percentile(const double *sorted, long n, double p)
{
    long k = (long)(p / 100.0 * (double)n + 0.999999999);
    if (k < 1) k = 1;
    if (k > n) k = n;
    return sorted[k - 1];
}

static int write_csv(const Options *o, const double *t, const double *y, const char *flag, long n)
{
    long i;
    FILE *f = fopen(o->csv_path, "w");
    if (!f) {
        fprintf(stderr, "fmu_driver: cannot write %s\n", o->csv_path);
        return 0;
    }
    fprintf(f, o->has_bool_output ? "time,output,bool_output\n" : "time,output\n");
    for (i = 0; i < n; i++) {
        if (o->has_bool_output) fprintf(f, "%.9g,%.17g,%d\n", t[i], y[i], flag[i]);
        else
            fprintf(f, "%.9g,%.17g\n", t[i], y[i]);
    }
    return fclose(f) == 0;
}

/* Runs the experiment on an instantiated FMU; returns the exit code. */
static int run(const Api *api, fmi2Component c, const Options *o, double t_instantiate)
{
    long n = (long)((o->stop - o->start) / o->step + 0.5);
    long i, done = 0, true_count = 0, warnings = 0;
    double *dt = NULL, *sorted = NULL, *ts = NULL, *ys = NULL;
    char *flags = NULL;
    double t = o->start, wall, t0, sum = 0.0, y_sum = 0.0, y_max = 0.0;
    double t_init = now_s(), clock_s;
    fmi2Status st;
    fmi2Real y;
    fmi2Boolean b = fmi2False;
    int rc = 1;

    if (n < 1) n = 1;
    dt = malloc((size_t)n * sizeof *dt);
    sorted = malloc((size_t)n * sizeof *sorted);
    ts = malloc((size_t)(n + 1) * sizeof *ts);
    ys = malloc((size_t)(n + 1) * sizeof *ys);
    flags = calloc((size_t)(n + 1), 1);
    if (!dt || !sorted || !ts || !ys || !flags) {
        fprintf(stderr, "fmu_driver: out of memory for %ld steps\n", n);
        goto out;
    }
    for (i = 0; i < o->n_setters; i++)
        if (!apply_setter(api, c, &o->setters[i])) goto out;
    if (api->setupExperiment(c, fmi2False, 0.0, o->start, fmi2True, o->stop) > fmi2Warning ||
        api->enterInitializationMode(c) > fmi2Warning || api->exitInitializationMode(c) > fmi2Warning) {
        fprintf(stderr, "fmu_driver: initialization failed\n");
        goto out;
    }
    /* Sample 0 is the state after initialization (not timed). */
    if (api->getReal(c, &o->output_vr, 1, &y) > fmi2Warning ||
        (o->has_bool_output && api->getBoolean(c, &o->bool_output_vr, 1, &b) > fmi2Warning)) {
        fprintf(stderr, "fmu_driver: reading the outputs failed\n");
        goto out;
    }
    t_init = t_instantiate + (now_s() - t_init);
    ts[0] = t;
    ys[0] = y;
    flags[0] = b != fmi2False;

    clock_s = clock_cost_s();
    t0 = now_s();
    for (i = 0; i < n; i++) {
        /* Communication points start + k*step, as fmpy does: no drift. */
        double t_next = o->start + (double)(i + 1) * o->step;
        double a = now_s();
        st = api->doStep(c, t, t_next - t, fmi2True);
        dt[i] = now_s() - a;
        if (st == fmi2Warning) warnings++;
        else if (st != fmi2OK) {
            fprintf(stderr,
                    "fmu_driver: fmi2DoStep(t = %.9g, h = %g) "
                    "returned status %d\n",
                    t, t_next - t, (int)st);
            goto out;
        }
        if (api->getReal(c, &o->output_vr, 1, &y) > fmi2Warning ||
            (o->has_bool_output && api->getBoolean(c, &o->bool_output_vr, 1, &b) > fmi2Warning)) {
            fprintf(stderr,
                    "fmu_driver: reading the outputs at t = %.9g "
                    "failed\n",
                    t_next);
            goto out;
        }
        t = t_next;
        ts[i + 1] = t;
        ys[i + 1] = y;
        flags[i + 1] = b != fmi2False;
        y_sum += y;
        if (i == 0 || y > y_max) y_max = y;
        true_count += b != fmi2False;
        sum += dt[i];
        done++;
    }
    wall = now_s() - t0;
    api->terminate(c);

    memcpy(sorted, dt, (size_t)n * sizeof *sorted);
    qsort(sorted, (size_t)n, sizeof *sorted, cmp_double);
    printf("{\"steps\": %ld, \"sim_time\": %.9g, \"wall_time\": %.9g, "
           "\"realtime_factor\": %.6g, \"mean_us\": %.6g, \"p50_us\": %.6g, "
           "\"p99_us\": %.6g, \"max_us\": %.6g, \"clock_ns\": %.4g, "
           "\"init_time\": %.9g, "
           "\"output_vr\": %u, \"output_mean\": %.17g, "
           "\"output_max\": %.17g, \"warnings\": %ld",
           done, t - o->start, wall, (t - o->start) / wall, 1e6 * sum / (double)n, 1e6 * percentile(sorted, n, 50.0),
           1e6 * percentile(sorted, n, 99.0), 1e6 * sorted[n - 1], 1e9 * clock_s, t_init, (unsigned)o->output_vr,
           y_sum / (double)n, y_max, warnings);
    if (o->has_bool_output)
        printf(", \"bool_output_vr\": %u, \"bool_true_fraction\": %.9g", (unsigned)o->bool_output_vr,
               (double)true_count / (double)n);
    printf("}\n");
    rc = 0;
    if (o->csv_path && !write_csv(o, ts, ys, flags, n + 1)) rc = 2;
out:
    free(dt);
    free(sorted);
    free(ts);
    free(ys);
    free(flags);
    return rc;
}

int main(int argc, char **argv)
{
    Options o;
    Api api;
    void *lib;
    char guid[256], root[PATH_MAX], resources[PATH_MAX + 32];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    double t_inst;
    int rc;

    if (!parse_args(argc, argv, &o)) {
        usage();
        return 2;
    }
    if (!realpath(o.fmu_root, root)) {
        fprintf(stderr, "fmu_driver: no such FMU root %s\n", o.fmu_root);
        return 2;
    }
    if (!read_guid(root, guid, sizeof guid)) return 2;
    lib = dlopen(o.so_path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "fmu_driver: dlopen failed: %s\n", dlerror());
        return 2;
    }
    if (!load_api(lib, &api)) {
        dlclose(lib);
        return 2;
    }
    snprintf(resources, sizeof resources, "file://%s/resources", root);
    t_inst = now_s();
    c = api.instantiate("bench", fmi2CoSimulation, guid, resources, &cb, fmi2False, o.logging ? fmi2True : fmi2False);
    if (!c) {
        fprintf(stderr, "fmu_driver: fmi2Instantiate returned NULL\n");
        dlclose(lib);
        return 1;
    }
    t_inst = now_s() - t_inst;
    rc = run(&api, c, &o, t_inst);
    api.freeInstance(c);
    dlclose(lib);
    return rc;
}
