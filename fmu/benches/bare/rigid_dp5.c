/* The yardstick of the step benchmark: the least an engine can do for one 10 ms
 * communication step of RigidSpacecraft's default (Ex. 13.2: principal inertia
 * 4000, 7500, 8500 kg m^2, torque-free), at the same tolerance and with the same
 * algorithm as the library: Dormand-Prince 5(4) with first-same-as-last, the step
 * size carried from one communication step to the next, steps that end exactly on
 * the communication point, and the error norm sqrt(mean((e_i / (rtol (1 + max|y|)))^2)).
 * No guards, no backup, no generic code: plain C for gcc -O2, loaded by
 * benches/step.rs. State: omega_x, omega_y, omega_z [rad/s], q1..q4 (q4 scalar). */
#include <math.h>

enum { N = 7 };

typedef struct {
    double x[N];     /* state */
    double f0[N];    /* f(t, x): the first stage, reused (FSAL) */
    double h;        /* step size to try next [s] */
} Plant;

static Plant plant;

static void rhs(const double *s, double *ds) {
    const double jx = 4000.0, jy = 7500.0, jz = 8500.0;
    const double wx = s[0], wy = s[1], wz = s[2];
    ds[0] = (jy - jz) / jx * wy * wz;
    ds[1] = (jz - jx) / jy * wz * wx;
    ds[2] = (jx - jy) / jz * wx * wy;
    ds[3] = 0.5 * (wz * s[4] - wy * s[5] + wx * s[6]);
    ds[4] = 0.5 * (-wz * s[3] + wx * s[5] + wy * s[6]);
    ds[5] = 0.5 * (wy * s[3] - wx * s[4] + wz * s[6]);
    ds[6] = -0.5 * (wx * s[3] + wy * s[4] + wz * s[5]);
}

void bare_init(void) {
    const double r = sqrt(0.5);
    const double x0[N] = {0.1, -0.2, 0.5, r, 0.0, 0.0, r};
    for (int i = 0; i < N; i++) plant.x[i] = x0[i];
    rhs(plant.x, plant.f0);
    plant.h = 1e-3;
}

/* Advances from t to exactly t_end. */
void bare_advance(double t, double t_end) {
    const double rtol = 1e-10;
    double k2[N], k3[N], k4[N], k5[N], k6[N], k7[N], s[N], xn[N];
    const double *k1 = plant.f0;
    while (t < t_end) {
        int last = t + plant.h >= t_end;
        double h = last ? t_end - t : plant.h;
        for (int i = 0; i < N; i++) s[i] = plant.x[i] + h * (1.0 / 5) * k1[i];
        rhs(s, k2);
        for (int i = 0; i < N; i++) s[i] = plant.x[i] + h * ((3.0 / 40) * k1[i] + (9.0 / 40) * k2[i]);
        rhs(s, k3);
        for (int i = 0; i < N; i++) s[i] = plant.x[i] + h * ((44.0 / 45) * k1[i] - (56.0 / 15) * k2[i] + (32.0 / 9) * k3[i]);
        rhs(s, k4);
        for (int i = 0; i < N; i++)
            s[i] = plant.x[i] + h * ((19372.0 / 6561) * k1[i] - (25360.0 / 2187) * k2[i] + (64448.0 / 6561) * k3[i] - (212.0 / 729) * k4[i]);
        rhs(s, k5);
        for (int i = 0; i < N; i++)
            s[i] = plant.x[i] + h * ((9017.0 / 3168) * k1[i] - (355.0 / 33) * k2[i] + (46732.0 / 5247) * k3[i] + (49.0 / 176) * k4[i] - (5103.0 / 18656) * k5[i]);
        rhs(s, k6);
        for (int i = 0; i < N; i++)
            xn[i] = plant.x[i] + h * ((35.0 / 384) * k1[i] + (500.0 / 1113) * k3[i] + (125.0 / 192) * k4[i] - (2187.0 / 6784) * k5[i] + (11.0 / 84) * k6[i]);
        rhs(xn, k7);
        double sum = 0.0;
        for (int i = 0; i < N; i++) {
            double e = h * ((71.0 / 57600) * k1[i] - (71.0 / 16695) * k3[i] + (71.0 / 1920) * k4[i] - (17253.0 / 339200) * k5[i] + (22.0 / 525) * k6[i] - (1.0 / 40) * k7[i]);
            double scale = rtol * (1.0 + fmax(fabs(plant.x[i]), fabs(xn[i])));
            sum += (e / scale) * (e / scale);
        }
        double err = sqrt(sum / N);
        double factor = err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0;
        factor = fmin(5.0, fmax(0.2, factor));
        if (err <= 1.0) {
            for (int i = 0; i < N; i++) { plant.x[i] = xn[i]; plant.f0[i] = k7[i]; }
            t = last ? t_end : t + h;
            /* A step cut short to land on t_end keeps the longer step for next time. */
            if (!last || factor < 1.0) plant.h = h * factor;
        } else {
            plant.h = h * factor;
        }
    }
}

/* omega_x after the run, for a sanity check against the library. */
double bare_omega_x(void) { return plant.x[0]; }
