/* Rate damping of RigidSpacecraft through the FMI 2.0 co-simulation C API.
 *
 * A plain C importer linked against libattitude_fmu.so: it instantiates the model
 * with the GUID from the generated modelDescription.xml, closes the loop
 * M = -K omega (body torque from body rates) at 10 ms communication steps and
 * checks that |omega| decays by more than 100x. Its logger is a real C-variadic
 * function, so it also checks that a misuse logs exactly one sentence.
 *
 * usage: rate_damping GUID VR_OMEGA_X VR_OMEGA_Y VR_OMEGA_Z VR_M_X VR_M_Y VR_M_Z GAIN STEPS
 * prints: one line of key=value pairs; exit status 0 when every check passed.
 */

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The few declarations of fmi2Functions.h this program needs. */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

fmi2Component fmi2Instantiate(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                              fmi2Boolean, fmi2Boolean);
void fmi2FreeInstance(fmi2Component);
fmi2Status fmi2SetupExperiment(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
fmi2Status fmi2EnterInitializationMode(fmi2Component);
fmi2Status fmi2ExitInitializationMode(fmi2Component);
fmi2Status fmi2Terminate(fmi2Component);
fmi2Status fmi2Reset(fmi2Component);
fmi2Status fmi2GetReal(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
fmi2Status fmi2SetReal(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
fmi2Status fmi2DoStep(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

struct log_state {
    int messages;
    int errors;
    char last[1024];
};

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String format, ...)
{
    struct log_state *log = env;
    va_list args;

    va_start(args, format);
    vsnprintf(log->last, sizeof log->last, format, args);
    va_end(args);
    log->messages++;
    if (status == fmi2Error)
        log->errors++;
    fprintf(stderr, "[%s] %s (status %d): %s\n", category ? category : "-", instance ? instance : "-", (int)status,
            log->last);
}

/* A single sentence: one message, ending in '.', with no ". " inside. */
static int one_sentence(const struct log_state *log, int messages_before)
{
    size_t n = strlen(log->last);
    const char *inner = strstr(log->last, ". ");
    return log->messages == messages_before + 1 && n > 0 && log->last[n - 1] == '.' && (inner == NULL || inner == log->last + n - 1);
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

int main(int argc, char **argv)
{
    struct log_state log = {0, 0, ""};
    fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, &log};
    fmi2ValueReference omega[3], torque[3];
    double w[3], m[3], gain, h = 0.01, t = 0.0, w0;
    int i, k, steps, failures = 0, before;
    fmi2Component c;

    if (argc != 10) {
        fprintf(stderr, "usage: %s GUID VR_OMEGA_X VR_OMEGA_Y VR_OMEGA_Z VR_M_X VR_M_Y VR_M_Z GAIN STEPS\n", argv[0]);
        return 2;
    }
    for (i = 0; i < 3; i++) {
        omega[i] = (fmi2ValueReference)strtoul(argv[2 + i], NULL, 10);
        torque[i] = (fmi2ValueReference)strtoul(argv[5 + i], NULL, 10);
    }
    gain = strtod(argv[8], NULL);
    steps = atoi(argv[9]);

    /* Misuse 1: a wrong GUID is refused with one sentence. */
    before = log.messages;
    c = fmi2Instantiate("RigidSpacecraft", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", NULL,
                        &callbacks, 0, 0);
    if (c != NULL || !one_sentence(&log, before) || log.errors != 1) {
        fprintf(stderr, "check failed: a wrong GUID must give NULL and one error sentence\n");
        failures++;
    }

    c = fmi2Instantiate("RigidSpacecraft", fmi2CoSimulation, argv[1], NULL, &callbacks, 0, 0);
    if (c == NULL) {
        fprintf(stderr, "fmi2Instantiate failed for GUID %s\n", argv[1]);
        return 1;
    }

    /* Misuse 2: a step before initialization is refused with one sentence. */
    before = log.messages;
    if (fmi2DoStep(c, 0.0, h, fmi2OK) != fmi2Error || !one_sentence(&log, before)) {
        fprintf(stderr, "check failed: fmi2DoStep before initialization must be one fmi2Error sentence\n");
        failures++;
    }
    /* The error put the instance in the error state; fmi2Reset comes back from it. */
    if (fmi2Reset(c) != fmi2OK) {
        fprintf(stderr, "check failed: fmi2Reset after an error\n");
        failures++;
    }

    if (fmi2SetupExperiment(c, 1, 1e-10, 0.0, 1, steps * h) != fmi2OK || fmi2EnterInitializationMode(c) != fmi2OK ||
        fmi2ExitInitializationMode(c) != fmi2OK) {
        fprintf(stderr, "initialization failed\n");
        return 1;
    }
    if (fmi2GetReal(c, omega, 3, w) != fmi2OK)
        return 1;
    w0 = norm3(w);

    for (k = 0; k < steps; k++) {
        for (i = 0; i < 3; i++)
            m[i] = -gain * w[i];
        if (fmi2SetReal(c, torque, 3, m) != fmi2OK || fmi2DoStep(c, t, h, 1) != fmi2OK) {
            fprintf(stderr, "step %d at t = %.17g failed\n", k, t);
            return 1;
        }
        t = (k + 1) * h;
        if (fmi2GetReal(c, omega, 3, w) != fmi2OK)
            return 1;
    }
    if (fmi2Terminate(c) != fmi2OK)
        failures++;
    fmi2FreeInstance(c);

    printf("steps=%d t_end=%.17g omega0_norm=%.17g omega_end_norm=%.17g omega_end_x=%.17g omega_end_y=%.17g "
           "omega_end_z=%.17g ratio=%.17g log_messages=%d failures=%d\n",
           steps, t, w0, norm3(w), w[0], w[1], w[2], w0 / norm3(w), log.messages, failures);
    if (!(w0 / norm3(w) > 100.0)) {
        fprintf(stderr, "check failed: |omega| dropped only by %g\n", w0 / norm3(w));
        failures++;
    }
    return failures == 0 ? 0 : 1;
}
