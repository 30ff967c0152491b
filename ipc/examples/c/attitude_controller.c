/*
 * attitude_controller.c: closes an attitude loop on a plant server from C, through
 * libattitude_ipc (attitude_plant.h). Quaternion-feedback PD control,
 *   M = -Kp J sign(q4e) q_e - Kd J omega,   Kp = 2 wn^2, Kd = 2 zeta wn,
 * with the body torque M [N.m] applied through the model's torque inputs, found by
 * name in the layout the server sends back (--torque, default M_x,M_y,M_z). The
 * controller knows its plant only by names: the rates omega_x..z [rad/s], the
 * quaternion q1..q4 (reference to body, scalar last) and the inertia entries J_xx..
 * J_yz [kg.m2] (read from the plant's start values; missing products count as 0).
 *
 * It slews from 3-1-3 Euler angles (--angles, default 40, 60, 30 deg) at rest to the
 * reference attitude and prints, as its last line,
 *   final attitude error: E rad, steps: N, rtt p50: A us, p99: B us
 * Options: --service S --prefix P --model M --torque A,B,C --torque-sign S
 *          --angles PSI,THETA,PHI --duration S --step S --wn W --zeta Z
 *          --wait busy|blocking|hybrid
 * On ReactionWheelSpacecraft: --torque u_1,u_2,u_3 --torque-sign -1 (a motor torque on
 * a wheel acts on the body with the opposite sign; the default wheels lie along the
 * body axes), with a small slew and a low bandwidth the wheels' momentum can hold.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "attitude_plant.h"

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Index of `name` in a step's outputs, or exits with a sentence. */
static int output_at(const attitude_plant *p, const char *name) {
    int i = attitude_plant_index(p, ATTITUDE_GROUP_OUTPUTS, name);
    if (i < 0) {
        fprintf(stderr, "attitude_controller: the plant has no output named %s.\n", name);
        exit(1);
    }
    return i;
}

/* A parameter's start value by name, or `fallback` if the model has none. */
static double parameter(const attitude_plant *p, const char *name, double fallback) {
    int i = attitude_plant_index(p, ATTITUDE_GROUP_PARAMETERS, name);
    return i < 0 ? fallback : attitude_plant_start_values(p)[i];
}

int main(int argc, char **argv) {
    const char *service = "attitude/plant", *prefix = NULL, *model = "RigidSpacecraft";
    char torque_names[256] = "M_x,M_y,M_z";
    double torque_sign = 1.0, duration = 20.0, h = 0.01, wn = 0.6, zeta = 0.9;
    double angles_deg[3] = {40, 60, 30};
    int wait = ATTITUDE_WAIT_BUSY_POLL;
    for (int i = 1; i + 1 < argc; i += 2) {
        const char *k = argv[i], *v = argv[i + 1];
        if (!strcmp(k, "--service")) service = v;
        else if (!strcmp(k, "--prefix")) prefix = v;
        else if (!strcmp(k, "--model")) model = v;
        else if (!strcmp(k, "--torque")) snprintf(torque_names, sizeof torque_names, "%s", v);
        else if (!strcmp(k, "--torque-sign")) torque_sign = atof(v);
        else if (!strcmp(k, "--duration")) duration = atof(v);
        else if (!strcmp(k, "--step")) h = atof(v);
        else if (!strcmp(k, "--wn")) wn = atof(v);
        else if (!strcmp(k, "--zeta")) zeta = atof(v);
        else if (!strcmp(k, "--angles")) sscanf(v, "%lf,%lf,%lf", &angles_deg[0], &angles_deg[1], &angles_deg[2]);
        else if (!strcmp(k, "--wait")) wait = !strcmp(v, "blocking") ? ATTITUDE_WAIT_BLOCKING : !strcmp(v, "hybrid") ? ATTITUDE_WAIT_HYBRID : ATTITUDE_WAIT_BUSY_POLL;
        else {
            fprintf(stderr, "attitude_controller: unknown option %s.\n", k);
            return 2;
        }
    }
    if (!(h > 0.0) || !(duration >= 0.0)) {
        fprintf(stderr, "attitude_controller: --step must be positive and --duration not negative.\n");
        return 2;
    }

    attitude_client_options o;
    attitude_client_options_default(&o);
    o.service = service;
    o.iox2_prefix = prefix;
    o.wait_mode = wait;
    attitude_error e;
    attitude_client *c = NULL;
    if (attitude_client_connect(&o, &c, &e)) {
        fprintf(stderr, "attitude_controller: %s\n", e.message);
        return 1;
    }

    /* Start at rest at 3-1-3 Euler angles (--angles, default 40, 60, 30 deg). */
    const double d2r = M_PI / 180.0, psi = angles_deg[0] * d2r, theta = angles_deg[1] * d2r, phi = angles_deg[2] * d2r;
    double q0[4] = {sin(theta / 2) * cos((psi - phi) / 2), sin(theta / 2) * sin((psi - phi) / 2),
                    cos(theta / 2) * sin((psi + phi) / 2), cos(theta / 2) * cos((psi + phi) / 2)};
    attitude_named_value init[7] = {{"omega_x", 0}, {"omega_y", 0}, {"omega_z", 0}, {"q1", q0[0]},
                                    {"q2", q0[1]},  {"q3", q0[2]},  {"q4", q0[3]}};
    attitude_plant *p = NULL;
    if (attitude_plant_create(c, model, init, 7, 0.0, &p, &e)) {
        fprintf(stderr, "attitude_controller: creating the plant failed: %s\n", e.message);
        attitude_client_free(c);
        return 1;
    }
    int w_at[3] = {output_at(p, "omega_x"), output_at(p, "omega_y"), output_at(p, "omega_z")};
    int q_at[4] = {output_at(p, "q1"), output_at(p, "q2"), output_at(p, "q3"), output_at(p, "q4")};
    int m_at[3];
    char *save = NULL, *name = strtok_r(torque_names, ",", &save);
    for (int a = 0; a < 3; ++a, name = strtok_r(NULL, ",", &save)) {
        m_at[a] = name ? attitude_plant_index(p, ATTITUDE_GROUP_INPUTS, name) : -1;
        if (m_at[a] < 0) {
            fprintf(stderr, "attitude_controller: the plant has no torque input number %d (--torque).\n", a + 1);
            return 1;
        }
    }
    double J[3][3] = {{parameter(p, "J_xx", 1), parameter(p, "J_xy", 0), parameter(p, "J_xz", 0)},
                      {parameter(p, "J_xy", 0), parameter(p, "J_yy", 1), parameter(p, "J_yz", 0)},
                      {parameter(p, "J_xz", 0), parameter(p, "J_yz", 0), parameter(p, "J_zz", 1)}};
    const double kp = 2 * wn * wn, kd = 2 * zeta * wn;

    size_t n_in = attitude_plant_count(p, ATTITUDE_GROUP_INPUTS);
    double *u = calloc(n_in ? n_in : 1, sizeof(double));
    long steps = lround(duration / h);
    double *rtt = malloc((size_t)(steps > 0 ? steps : 1) * sizeof(double));
    const double *y = attitude_plant_outputs(p);
    for (long k = 0; k < steps; ++k) {
        /* The reference is the identity, so the error quaternion is the attitude. */
        double sign = y[q_at[3]] < 0 ? -1.0 : 1.0;
        for (int a = 0; a < 3; ++a) {
            double jq = 0, jw = 0;
            for (int b = 0; b < 3; ++b) {
                jq += J[a][b] * y[q_at[b]];
                jw += J[a][b] * y[w_at[b]];
            }
            u[m_at[a]] = torque_sign * (-kp * sign * jq - kd * jw);
        }
        double t0 = now_ns();
        if (attitude_plant_step(c, p, u, n_in, h, &e)) {
            fprintf(stderr, "attitude_controller: the step failed: %s\n", e.message);
            return 1;
        }
        rtt[k] = now_ns() - t0;
        y = attitude_plant_outputs(p);
    }
    double qv = sqrt(y[q_at[0]] * y[q_at[0]] + y[q_at[1]] * y[q_at[1]] + y[q_at[2]] * y[q_at[2]]);
    double error = 2 * atan2(qv, fabs(y[q_at[3]]));
    if (steps > 0) {
        qsort(rtt, (size_t)steps, sizeof(double), cmp_double);
        long i50 = (long)ceil(0.50 * steps) - 1, i99 = (long)ceil(0.99 * steps) - 1;
        printf("final attitude error: %.3e rad, steps: %ld, rtt p50: %.2f us, p99: %.2f us\n", error, steps,
               rtt[i50 < 0 ? 0 : i50] / 1e3, rtt[i99 < 0 ? 0 : i99] / 1e3);
    } else {
        printf("final attitude error: %.3e rad, steps: 0 (no round trips to time)\n", error);
    }
    free(rtt);
    free(u);
    attitude_plant_destroy(c, p, NULL);
    attitude_plant_free(p);
    attitude_client_free(c);
    return 0;
}
