/* Spin up RigidSpacecraft about its body z axis, through the FMI 2.0 co-simulation
 * C API of its FMU: a complete importer in one file, to copy.
 *
 * It reads the extracted FMU's modelDescription.xml for what an importer needs (the
 * model identifier, the GUID, the default experiment and the value references of
 * the variables it uses, by name), loads binaries/linux64/<model>.so, instantiates
 * the model with that GUID, applies a constant torque M_z for a number of
 * communication steps, reads the body rates and the angular momentum, and frees the
 * instance.
 *
 * build: cc -std=c99 -O2 -o spin_up spin_up.c -ldl
 * usage: spin_up FMU_DIR [M_Z_NEWTON_METRES [STEPS]]     (FMU_DIR: an unzipped .fmu)
 * prints: one line of key=value pairs; exit status 0 when every call succeeded.
 */

#define _XOPEN_SOURCE 700 /* dlopen, realpath */

#include <dlfcn.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The declarations of fmi2Functions.h this program uses. */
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

/* The functions, looked up in the FMU's binary. */
struct fmi2 {
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*Terminate)(fmi2Component);
    void (*FreeInstance)(fmi2Component);
};

/* The FMU's logger: the message is printf-like, so it is formatted with its arguments. */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list args;
    (void)env;
    fprintf(stderr, "%s [%s, status %d]: ", instance, category, (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

/* The whole file, NUL-terminated; NULL if it cannot be read. */
static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long size;
    if (f == NULL)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (size = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0
        && (text = malloc((size_t)size + 1)) != NULL) {
        size_t n = fread(text, 1, (size_t)size, f);
        text[n] = '\0';
    }
    fclose(f);
    return text;
}

/* The value of attribute `name` in the element that starts at or after `from`, copied
 * into `out` (at most `capacity` bytes); 0 if the element has no such attribute. A
 * model description is machine-written, so a search for ` name="` is enough here. */
static int attribute(const char *from, const char *name, char *out, size_t capacity)
{
    char key[64];
    const char *end = strchr(from, '>');
    const char *at;
    size_t n;
    snprintf(key, sizeof key, " %s=\"", name);
    at = strstr(from, key);
    if (at == NULL || (end != NULL && at > end))
        return 0;
    at += strlen(key);
    n = strcspn(at, "\"");
    if (n >= capacity)
        return 0;
    memcpy(out, at, n);
    out[n] = '\0';
    return 1;
}

/* The value reference of the variable called `variable`; -1 if there is none. */
static long value_reference(const char *xml, const char *variable)
{
    char key[128], vr[16];
    const char *at;
    snprintf(key, sizeof key, "<ScalarVariable name=\"%s\"", variable);
    at = strstr(xml, key);
    return at != NULL && attribute(at, "valueReference", vr, sizeof vr) ? strtol(vr, NULL, 10) : -1;
}

/* Looks up every function of `fmi`; 0 (after saying which) if one is missing. */
static int load(void *library, struct fmi2 *fmi)
{
    const struct {
        const char *name;
        void **slot;
    } table[] = {
        {"fmi2Instantiate", (void **)&fmi->Instantiate},
        {"fmi2SetupExperiment", (void **)&fmi->SetupExperiment},
        {"fmi2EnterInitializationMode", (void **)&fmi->EnterInitializationMode},
        {"fmi2ExitInitializationMode", (void **)&fmi->ExitInitializationMode},
        {"fmi2SetReal", (void **)&fmi->SetReal},
        {"fmi2GetReal", (void **)&fmi->GetReal},
        {"fmi2DoStep", (void **)&fmi->DoStep},
        {"fmi2Terminate", (void **)&fmi->Terminate},
        {"fmi2FreeInstance", (void **)&fmi->FreeInstance},
    };
    size_t k;
    for (k = 0; k < sizeof table / sizeof table[0]; k++) {
        *table[k].slot = dlsym(library, table[k].name);
        if (*table[k].slot == NULL) {
            fprintf(stderr, "spin_up: the FMU does not export %s\n", table[k].name);
            return 0;
        }
    }
    return 1;
}

/* Instantiates, applies the torque for `steps` steps of `h` seconds, prints the
 * result; 0 if a call failed. */
static int run(const struct fmi2 *fmi, const char *guid, const char *resources, double tolerance, double h,
               double torque, long steps, const fmi2ValueReference vr[5])
{
    const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    fmi2Real y[4];
    long k;
    int ok;
    fmi2Component c = fmi->Instantiate("spin_up", fmi2CoSimulation, guid, resources, &callbacks, 0, 0);
    if (c == NULL)
        return 0;
    ok = fmi->SetupExperiment(c, 1, tolerance, 0.0, 0, 0.0) == fmi2OK && fmi->EnterInitializationMode(c) == fmi2OK
         && fmi->ExitInitializationMode(c) == fmi2OK;
    for (k = 0; ok && k < steps; k++)
        ok = fmi->SetReal(c, &vr[0], 1, &torque) == fmi2OK && fmi->DoStep(c, (double)k * h, h, 1) == fmi2OK;
    ok = ok && fmi->GetReal(c, &vr[1], 4, y) == fmi2OK;
    if (ok)
        printf("steps=%ld t_end=%.17g omega_x=%.17g omega_y=%.17g omega_z=%.17g H_norm=%.17g\n", steps,
               (double)steps * h, y[0], y[1], y[2], y[3]);
    ok = ok && fmi->Terminate(c) == fmi2OK;
    fmi->FreeInstance(c);
    return ok;
}

/* What the program needs from the model description: 0 (after saying why) if the
 * file is not a co-simulation model description with the variables used here. */
struct description {
    char model[256], guid[64], tolerance[32], step[32];
    fmi2ValueReference vr[5]; /* M_z, then the four outputs printed */
};

static int describe(const char *dir, struct description *d)
{
    static const char *variables[5] = {"M_z", "omega_x", "omega_y", "omega_z", "H_norm"};
    char path[4200];
    const char *experiment;
    int k, ok;
    char *xml;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    xml = read_file(path);
    experiment = xml != NULL ? strstr(xml, "<DefaultExperiment") : NULL;
    ok = experiment != NULL && attribute(strstr(xml, "<fmiModelDescription"), "guid", d->guid, sizeof d->guid)
         && attribute(strstr(xml, "<CoSimulation"), "modelIdentifier", d->model, sizeof d->model)
         && attribute(experiment, "tolerance", d->tolerance, sizeof d->tolerance)
         && attribute(experiment, "stepSize", d->step, sizeof d->step);
    if (!ok)
        fprintf(stderr, "spin_up: %s is not a co-simulation model description\n", path);
    for (k = 0; ok && k < 5; k++) {
        long r = value_reference(xml, variables[k]);
        if (r < 0)
            fprintf(stderr, "spin_up: the model has no variable %s\n", variables[k]);
        ok = r >= 0;
        d->vr[k] = (fmi2ValueReference)r;
    }
    free(xml);
    return ok;
}

int main(int argc, char **argv)
{
    char dir[4096], path[4400], resources[4200];
    struct description d;
    struct fmi2 fmi;
    void *library;
    int ok;
    double torque = argc > 2 ? strtod(argv[2], NULL) : 100.0;
    long steps = argc > 3 ? strtol(argv[3], NULL, 10) : 1000;

    if (argc < 2 || realpath(argv[1], dir) == NULL) {
        fprintf(stderr, "usage: spin_up FMU_DIR [M_Z_NEWTON_METRES [STEPS]]\n");
        return 2;
    }
    if (!describe(dir, &d))
        return 1;
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, d.model);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "spin_up: %s\n", dlerror());
        return 1;
    }
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    ok = load(library, &fmi)
         && run(&fmi, d.guid, resources, strtod(d.tolerance, NULL), strtod(d.step, NULL), torque, steps, d.vr);
    dlclose(library);
    return ok ? 0 : 1;
}
