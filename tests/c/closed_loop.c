/* A closed attitude loop of two FMUs through the FMI 2.0 and the FMI 3.0
 * Co-Simulation APIs, in plain C99: the library is dlopen'ed as an importer loads
 * it, the plant and the controller are instantiated from it by their GUIDs, each
 * controller output drives the plant input of the same name and each plant state
 * the controller input of the same name, at 10 ms communication steps.
 *
 * Half way it saves both FMU states (serialized), runs to the end, restores them
 * into fresh instances and runs the second half again: the two ends must be equal
 * bit for bit. The loop must bring the attitude to the reference.
 *
 * usage: closed_loop LIB PLANT_GUID CONTROLLER_GUID STEPS N
 *            PLANT_MEASURED_VR x7 PLANT_COMMAND_VR xN CTRL_INPUT_VR x7 CTRL_OUTPUT_VR xN
 * (7 measured signals: the body rates and the quaternion; N <= 4 commands; further
 * arguments are ignored.)
 * prints: fmi2_... and fmi3_... key=value pairs; exit 0 when every check passed.
 */

#include <dlfcn.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *ptr;
typedef int (*setup2_t)(ptr, int, double, double, int, double);
typedef int (*simple_t)(ptr);
typedef int (*real_t)(ptr, const unsigned *, size_t, double *);
typedef int (*step2_t)(ptr, double, double, int);
typedef int (*state_t)(ptr, ptr *);
typedef int (*setstate_t)(ptr, ptr);
typedef int (*size_t_t)(ptr, ptr, size_t *);
typedef int (*ser_t)(ptr, ptr, char *, size_t);
typedef int (*deser_t)(ptr, const char *, size_t, ptr *);
typedef void (*free_t)(ptr);
typedef struct {
    void (*logger)(ptr, const char *, int, const char *, const char *, ...);
    ptr allocate, release, finished, env;
} callbacks2;
typedef ptr (*inst2_t)(const char *, int, const char *, const char *, const callbacks2 *, int, int);
typedef ptr (*inst3_t)(const char *, const char *, const char *, bool, bool, bool, bool, const uint32_t *, size_t, ptr, ptr, ptr);
typedef int (*enter3_t)(ptr, bool, double, double, bool, double);
typedef int (*f64_t)(ptr, const uint32_t *, size_t, double *, size_t);
typedef int (*step3_t)(ptr, double, double, bool, bool *, bool *, bool *, double *);
typedef int (*ser3_t)(ptr, ptr, uint8_t *, size_t);
typedef int (*deser3_t)(ptr, const uint8_t *, size_t, ptr *);

static void *lib;
static int failures;

static void *sym(const char *name)
{
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return f;
}

static void check(int status, const char *what)
{
    if (status != 0) {
        fprintf(stderr, "%s returned %d\n", what, status);
        exit(1);
    }
}

/* The standard-specific calls behind one interface. */
typedef struct {
    int version;
    ptr (*create)(const char *name, const char *guid);
    void (*get)(ptr, const unsigned *, size_t, double *);
    void (*set)(ptr, const unsigned *, size_t, double *);
    void (*step)(ptr, double, double);
    size_t (*save)(ptr, char *buffer, size_t capacity);
    void (*load)(ptr, const char *buffer, size_t size);
    void (*release)(ptr);
} api;

static callbacks2 no_callbacks = {0};

static ptr create2(const char *name, const char *guid)
{
    ptr c = ((inst2_t)sym("fmi2Instantiate"))(name, 1, guid, "file:///tmp/resources", &no_callbacks, 0, 0);
    if (!c)
        exit(1);
    check(((setup2_t)sym("fmi2SetupExperiment"))(c, 1, 1e-10, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(((simple_t)sym("fmi2EnterInitializationMode"))(c), "fmi2EnterInitializationMode");
    check(((simple_t)sym("fmi2ExitInitializationMode"))(c), "fmi2ExitInitializationMode");
    return c;
}
static void get2(ptr c, const unsigned *vr, size_t n, double *v) { check(((real_t)sym("fmi2GetReal"))(c, vr, n, v), "fmi2GetReal"); }
static void set2(ptr c, const unsigned *vr, size_t n, double *v) { check(((real_t)sym("fmi2SetReal"))(c, vr, n, v), "fmi2SetReal"); }
static void step2(ptr c, double t, double h) { check(((step2_t)sym("fmi2DoStep"))(c, t, h, 1), "fmi2DoStep"); }
static size_t save2(ptr c, char *buffer, size_t capacity)
{
    ptr s = NULL;
    size_t n = 0;
    check(((state_t)sym("fmi2GetFMUstate"))(c, &s), "fmi2GetFMUstate");
    check(((size_t_t)sym("fmi2SerializedFMUstateSize"))(c, s, &n), "fmi2SerializedFMUstateSize");
    if (n > capacity)
        exit(3);
    check(((ser_t)sym("fmi2SerializeFMUstate"))(c, s, buffer, n), "fmi2SerializeFMUstate");
    check(((state_t)sym("fmi2FreeFMUstate"))(c, &s), "fmi2FreeFMUstate");
    return n;
}
static void load2(ptr c, const char *buffer, size_t n)
{
    ptr s = NULL;
    check(((deser_t)sym("fmi2DeSerializeFMUstate"))(c, buffer, n, &s), "fmi2DeSerializeFMUstate");
    check(((setstate_t)sym("fmi2SetFMUstate"))(c, s), "fmi2SetFMUstate");
    check(((state_t)sym("fmi2FreeFMUstate"))(c, &s), "fmi2FreeFMUstate");
}
static void release2(ptr c) { ((free_t)sym("fmi2FreeInstance"))(c); }

static ptr create3(const char *name, const char *guid)
{
    ptr c = ((inst3_t)sym("fmi3InstantiateCoSimulation"))(name, guid, "/tmp/resources/", false, false, false, false, NULL, 0, NULL, NULL, NULL);
    if (!c)
        exit(1);
    check(((enter3_t)sym("fmi3EnterInitializationMode"))(c, true, 1e-10, 0.0, false, 0.0), "fmi3EnterInitializationMode");
    check(((simple_t)sym("fmi3ExitInitializationMode"))(c), "fmi3ExitInitializationMode");
    return c;
}
static void get3(ptr c, const unsigned *vr, size_t n, double *v) { check(((f64_t)sym("fmi3GetFloat64"))(c, vr, n, v, n), "fmi3GetFloat64"); }
static void set3(ptr c, const unsigned *vr, size_t n, double *v) { check(((f64_t)sym("fmi3SetFloat64"))(c, vr, n, v, n), "fmi3SetFloat64"); }
static void step3(ptr c, double t, double h)
{
    bool event, terminate, early;
    double last;
    check(((step3_t)sym("fmi3DoStep"))(c, t, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
    if (last != t + h || early)
        failures++;
}
static size_t save3(ptr c, char *buffer, size_t capacity)
{
    ptr s = NULL;
    size_t n = 0;
    check(((state_t)sym("fmi3GetFMUState"))(c, &s), "fmi3GetFMUState");
    check(((size_t_t)sym("fmi3SerializedFMUStateSize"))(c, s, &n), "fmi3SerializedFMUStateSize");
    if (n > capacity)
        exit(3);
    check(((ser3_t)sym("fmi3SerializeFMUState"))(c, s, (uint8_t *)buffer, n), "fmi3SerializeFMUState");
    check(((state_t)sym("fmi3FreeFMUState"))(c, &s), "fmi3FreeFMUState");
    return n;
}
static void load3(ptr c, const char *buffer, size_t n)
{
    ptr s = NULL;
    check(((deser3_t)sym("fmi3DeserializeFMUState"))(c, (const uint8_t *)buffer, n, &s), "fmi3DeserializeFMUState");
    check(((setstate_t)sym("fmi3SetFMUState"))(c, s), "fmi3SetFMUState");
    check(((state_t)sym("fmi3FreeFMUState"))(c, &s), "fmi3FreeFMUState");
}
static void release3(ptr c) { ((free_t)sym("fmi3FreeInstance"))(c); }

static unsigned plant_measured[7], plant_torque[4], ctrl_in[7], ctrl_out[4];
static size_t commands;

/* Steps `from` to `to` of the loop; the plant's measured values end in `y`. */
static void run(const api *a, ptr plant, ptr ctrl, int from, int to, double y[7])
{
    double m[4];
    int k;
    for (k = from; k < to; k++) {
        double t = k * 0.01;
        a->get(plant, plant_measured, 7, y);
        a->set(ctrl, ctrl_in, 7, y);
        a->step(ctrl, t, 0.01);
        a->get(ctrl, ctrl_out, commands, m);
        a->set(plant, plant_torque, commands, m);
        a->step(plant, t, 0.01);
    }
    a->get(plant, plant_measured, 7, y);
}

static double attitude_error(const double y[7])
{
    const double *q = y + 3;
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double v = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / n;
    return 2.0 * atan2(v, fabs(q[3]) / n);
}

static void loop(const api *a, const char *plant_guid, const char *ctrl_guid, int steps)
{
    static char saved_plant[1 << 16], saved_ctrl[1 << 16];
    double end[7], again[7];
    size_t np, nc;
    int i, same = 1;
    ptr plant = a->create("plant", plant_guid), ctrl = a->create("controller", ctrl_guid);

    run(a, plant, ctrl, 0, steps / 2, end);
    np = a->save(plant, saved_plant, sizeof saved_plant);
    nc = a->save(ctrl, saved_ctrl, sizeof saved_ctrl);
    run(a, plant, ctrl, steps / 2, steps, end);
    a->release(plant);
    a->release(ctrl);

    /* Fresh instances, restored from the bytes alone. */
    plant = a->create("plant again", plant_guid);
    ctrl = a->create("controller again", ctrl_guid);
    a->load(plant, saved_plant, np);
    a->load(ctrl, saved_ctrl, nc);
    run(a, plant, ctrl, steps / 2, steps, again);
    a->release(plant);
    a->release(ctrl);

    for (i = 0; i < 7; i++)
        same &= memcmp(&end[i], &again[i], sizeof(double)) == 0;
    printf("fmi%d_error_rad=%.3e fmi%d_rate_rad_s=%.3e fmi%d_restored_bit_identical=%d fmi%d_state_bytes=%zu ", a->version,
           attitude_error(end), a->version, sqrt(end[0] * end[0] + end[1] * end[1] + end[2] * end[2]), a->version, same,
           a->version, np);
    if (!same || !(attitude_error(end) < 1e-3))
        failures++;
}

int main(int argc, char **argv)
{
    static const api fmi2 = {2, create2, get2, set2, step2, save2, load2, release2};
    static const api fmi3 = {3, create3, get3, set3, step3, save3, load3, release3};
    int i, steps;

    commands = argc > 5 ? (size_t)atoi(argv[5]) : 0;
    if (commands < 1 || commands > 4 || argc < 6 + 14 + 2 * (int)commands) {
        fprintf(stderr, "usage: %s LIB PLANT_GUID CONTROLLER_GUID STEPS N VR x(14 + 2N)\n", argv[0]);
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    steps = atoi(argv[4]);
    for (i = 0; i < 7; i++) {
        plant_measured[i] = (unsigned)strtoul(argv[6 + i], NULL, 10);
        ctrl_in[i] = (unsigned)strtoul(argv[13 + (int)commands + i], NULL, 10);
    }
    for (i = 0; i < (int)commands; i++) {
        plant_torque[i] = (unsigned)strtoul(argv[13 + i], NULL, 10);
        ctrl_out[i] = (unsigned)strtoul(argv[20 + (int)commands + i], NULL, 10);
    }
    loop(&fmi2, argv[2], argv[3], steps);
    loop(&fmi3, argv[2], argv[3], steps);
    printf("failures=%d\n", failures);
    dlclose(lib);
    return failures == 0 ? 0 : 1;
}
