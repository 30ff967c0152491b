/*
 * campaign_rate_damper.c: a campaign's external controller written in C, through
 * libattitude_ipc (attitude_plant.h). An `attitude campaign` whose [controller] is
 * `command = "..."` starts it once per run; it finds the run's plant in its
 * environment (ATTITUDE_SERVICE, ATTITUDE_IOX2_PREFIX, ATTITUDE_PLANT,
 * ATTITUDE_MODEL, ATTITUDE_STEP, ATTITUDE_STOP), attaches to it, and steps it from
 * t = 0 to the stop time by the campaign's step with rate damping on each body axis,
 *   M_i = -k J_ii omega_i   [N.m],
 * J_ii [kg.m2] the nominal principal moments given as --inertia JXX,JYY,JZZ (the
 * campaign passes {nominal:J_xx} and so on: an attached plant's start values are
 * the model's, not the run's dispersed ones) and k [1/s] the --gain. It exits 0
 * after the last step; on any error it writes one sentence to stderr and exits 1,
 * and the campaign records the run as failed with that sentence.
 *
 *   command = "ipc/examples/c/campaign_rate_damper --gain 0.5
 *              --inertia {nominal:J_xx},{nominal:J_yy},{nominal:J_zz}"
 * Build: gcc -O2 -I ipc/include campaign_rate_damper.c -L target/release -lattitude_ipc
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "attitude_plant.h"

/* The environment variable `name`, or exits with a sentence. */
static const char *required(const char *name) {
    const char *v = getenv(name);
    if (v == NULL || *v == '\0') {
        fprintf(stderr, "campaign_rate_damper: %s is not set: start me from an attitude campaign.\n", name);
        exit(1);
    }
    return v;
}

/* Index of state or output `name`, or exits with a sentence. */
static int output_at(const attitude_plant *p, const char *name) {
    int i = attitude_plant_index(p, ATTITUDE_GROUP_OUTPUTS, name);
    if (i < 0) {
        fprintf(stderr, "campaign_rate_damper: the plant has no output named %s.\n", name);
        exit(1);
    }
    return i;
}

/* Index of input `name`, or exits with a sentence. */
static int input_at(const attitude_plant *p, const char *name) {
    int i = attitude_plant_index(p, ATTITUDE_GROUP_INPUTS, name);
    if (i < 0) {
        fprintf(stderr, "campaign_rate_damper: the plant has no input named %s.\n", name);
        exit(1);
    }
    return i;
}

static int fail(const char *what, const attitude_error *e) {
    fprintf(stderr, "campaign_rate_damper: %s: %s\n", what, e->message);
    return 1;
}

int main(int argc, char **argv) {
    double gain = 0.5, inertia[3] = {0, 0, 0};
    for (int a = 1; a + 1 < argc; a += 2) {
        if (strcmp(argv[a], "--gain") == 0) {
            gain = strtod(argv[a + 1], NULL);
        } else if (strcmp(argv[a], "--inertia") == 0) {
            if (sscanf(argv[a + 1], "%lf,%lf,%lf", &inertia[0], &inertia[1], &inertia[2]) != 3) {
                fprintf(stderr, "campaign_rate_damper: --inertia takes JXX,JYY,JZZ.\n");
                return 1;
            }
        } else {
            fprintf(stderr, "campaign_rate_damper: unknown option %s.\n", argv[a]);
            return 1;
        }
    }
    const char *service = required("ATTITUDE_SERVICE"), *prefix = required("ATTITUDE_IOX2_PREFIX");
    uint64_t handle = strtoull(required("ATTITUDE_PLANT"), NULL, 10);
    const char *model = required("ATTITUDE_MODEL");
    /* The campaign writes both so that they read back as the same double. */
    double h = strtod(required("ATTITUDE_STEP"), NULL), stop = strtod(required("ATTITUDE_STOP"), NULL);

    attitude_client_options o;
    attitude_client_options_default(&o);
    o.service = service;
    o.iox2_prefix = prefix;
    attitude_client *c;
    attitude_plant *p;
    attitude_error e;
    if (attitude_client_connect(&o, &c, &e)) return fail("cannot connect", &e);
    if (attitude_plant_attach(c, handle, model, &p, &e)) return fail("cannot attach to the run's plant", &e);

    const char *rates[3] = {"omega_x", "omega_y", "omega_z"}, *torques[3] = {"M_x", "M_y", "M_z"};
    int w[3], m[3];
    for (int i = 0; i < 3; i++) {
        w[i] = output_at(p, rates[i]);
        m[i] = input_at(p, torques[i]);
    }
    size_t n_inputs = attitude_plant_count(p, ATTITUDE_GROUP_INPUTS);
    double u[ATTITUDE_MAX_INPUTS] = {0};
    long steps = (long)(stop / h + 0.5);
    for (long k = 0; k < steps; k++) {
        const double *y = attitude_plant_outputs(p);
        for (int i = 0; i < 3; i++) u[m[i]] = -gain * inertia[i] * y[w[i]];
        if (attitude_plant_step(c, p, u, n_inputs, h, &e)) return fail("a step failed", &e);
    }
    attitude_plant_free(p);
    attitude_client_free(c);
    return 0;
}
