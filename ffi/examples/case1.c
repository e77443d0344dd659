/*
 * The paper's Case 1 closed loop through the FXT C ABI: FASMDOB-NFTSMC with Table 2 gains
 * on the paper's robot, nominal model H0 = 0.8 H, reference (44), disturbance (45),
 * e(0) = [-0.3, 0.3, 0.3], qd(0) = 0, classical RK4 at dt = 1e-4 s for 30 s
 * (verify/scenarios/case1.toml). Prints the mean |e_i| over [10 s, 30 s) with %.17g.
 *
 * It computes what `verify simulate verify/scenarios/case1.toml` computes, in the same
 * order, so the numbers agree to rounding-for-rounding:
 *  - the plant and the controller state are one ODE y = (q, qd, x), advanced by RK4; the
 *    controller is evaluated at every stage (continuous mode, no zero-order hold), and
 *    the observer gets the plant's qdd of that stage;
 *  - the plant's qdd = H^-1 (tau + d - C qd - g) is solved from the fused H and C by the
 *    same LDL^T as verify's shared stage cache (fxt_control::Shared);
 *  - sin/cos of the signals come from fxt_sincos (the Rust code's sincos);
 *  - a sample at t = k dt is weighted by the step h = (k+1) dt - k dt that follows it.
 *
 * Usage: case1 [duration_s]   (default 30; verify: --set duration=...)
 * -DCASE1_LIBC_TRIG or -DCASE1_GENERATED_FORWARD build the variants docs/c-api.md compares.
 * Build: see CMakeLists.txt next to this file.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxt_ffi.h"
#include "case1_gains.h" /* verify export-gains verify/gains/paper_table2.toml --c */

#define N FXT_PAPER_ROBOT_DOF
#define L FXT_PAPER_ROBOT_STATE_LEN

/* offset + a_sin sin(w t) + a_cos cos(w t) per coordinate (fxt_control::Harmonic). */
typedef struct harmonic {
    double offset[N], a_sin[N], a_cos[N], omega;
} harmonic;

static const harmonic REFERENCE_44 = {{0.0, -0.3, 0.0}, {0.1, 0.1, 0.1}, {0.3, 0.0, -0.3}, 1.0};
static const harmonic DISTURBANCE_45 = {{8.0, 8.0, 8.0}, {3.0, 0.0, 0.0}, {0.0, 3.0, 3.0}, 0.25};
static const double E0[N] = {-0.3, 0.3, 0.3};
static const double DT = 1e-4, NOMINAL_FACTOR = 0.8, WINDOW_START = 10.0, WINDOW_END = 30.0;

static void sincos_fxt(double x, double *s, double *c) {
#ifdef CASE1_LIBC_TRIG /* the C library's sin/cos instead (see docs/c-api.md) */
    *s = sin(x);
    *c = cos(x);
#else
    if (fxt_sincos(x, s, c) != FXT_OK) {
        abort(); /* only NULL outputs fail */
    }
#endif
}

static fxt_paper_robot_reference reference_at(double t) {
    const harmonic *h = &REFERENCE_44;
    fxt_paper_robot_reference r;
    double s, c, w = h->omega;
    int i;
    sincos_fxt(h->omega * t, &s, &c);
    for (i = 0; i < N; i++) {
        r.q[i] = h->offset[i] + h->a_sin[i] * s + h->a_cos[i] * c;
        r.qd[i] = w * (h->a_sin[i] * c - h->a_cos[i] * s);
        r.qdd[i] = -w * w * (h->a_sin[i] * s + h->a_cos[i] * c);
    }
    return r;
}

static void disturbance_at(double t, double d[N]) {
    const harmonic *h = &DISTURBANCE_45;
    double s, c;
    int i;
    sincos_fxt(h->omega * t, &s, &c);
    for (i = 0; i < N; i++) {
        d[i] = h->offset[i] + h->a_sin[i] * s + h->a_cos[i] * c;
    }
}

/* qdd = H^-1 (u - C qd - g) by LDL^T of the fused H, as fxt_control::Shared does. */
static fxt_status plant_acceleration(const double q[N], const double qd[N], const double u[N],
                                     double qdd[N]) {
    double h[N * N], cm[N * N], bias[N], l[N][N], d[N], x[N];
    int i, j, k;
    fxt_status st;
#ifdef CASE1_GENERATED_FORWARD /* the generated fused solve instead (see docs/c-api.md) */
    return fxt_paper_robot_forward_dynamics(q, qd, u, qdd);
#endif
    st = fxt_paper_robot_mass_and_coriolis(q, qd, h, cm);
    if (st == FXT_OK) {
        st = fxt_paper_robot_gravity(q, bias);
    }
    if (st != FXT_OK) {
        return st;
    }
    for (i = 0; i < N; i++) {
        for (j = 0; j < N; j++) {
            bias[i] = bias[i] + cm[i * N + j] * qd[j];
        }
    }
    for (j = 0; j < N; j++) {
        double dj = h[j * N + j];
        for (k = 0; k < j; k++) {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        if (!(dj > 0.0 && isfinite(dj))) {
            return FXT_ERR_SINGULAR_INERTIA;
        }
        d[j] = dj;
        for (i = j + 1; i < N; i++) {
            double v = h[i * N + j];
            for (k = 0; k < j; k++) {
                v -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = v / dj;
        }
    }
    for (i = 0; i < N; i++) {
        double v = u[i] - bias[i];
        for (k = 0; k < i; k++) {
            v = v - l[i][k] * x[k];
        }
        x[i] = v;
    }
    for (i = 0; i < N; i++) {
        x[i] /= d[i];
    }
    for (i = N - 1; i >= 0; i--) {
        for (k = i + 1; k < N; k++) {
            x[i] -= l[k][i] * x[k];
        }
    }
    memcpy(qdd, x, sizeof x);
    return FXT_OK;
}

/* The closed-loop ODE state y = (q, qd, x) as one vector. */
#define Y (2 * N + L)

/* dy/dt at (t, y): controller torque, plant acceleration under tau + d, dx/dt. */
static fxt_status rhs(fxt_paper_robot_controller *c, double t, const double y[Y], double dy[Y],
                      double e_out[N]) {
    fxt_paper_robot_reference r = reference_at(t);
    fxt_paper_robot_measurement m;
    double d[N], tau[N], u[N];
    int i;
    fxt_status st;
    disturbance_at(t, d);
    m.t = t;
    memcpy(m.q, y, sizeof m.q);
    memcpy(m.qd, y + N, sizeof m.qd);
    memcpy(c->x, y + 2 * N, sizeof c->x);
    st = fxt_paper_robot_controller_torque(c, &m, &r, tau);
    if (st != FXT_OK) {
        return st;
    }
    for (i = 0; i < N; i++) {
        u[i] = tau[i] + d[i];
    }
    st = plant_acceleration(m.q, m.qd, u, m.qdd);
    if (st != FXT_OK) {
        return st;
    }
    st = fxt_paper_robot_controller_derivative(c, &m, &r, tau, dy + 2 * N);
    if (st != FXT_OK) {
        return st;
    }
    memcpy(dy, m.qd, sizeof m.qd);
    memcpy(dy + N, m.qdd, sizeof m.qdd);
    if (e_out) {
        for (i = 0; i < N; i++) {
            e_out[i] = m.q[i] - r.q[i];
        }
    }
    return FXT_OK;
}

/* out = y + a k (skipped for a = 0, as verify's RK4 does). */
static void lin(double out[Y], const double y[Y], double a, const double k[Y]) {
    int i;
    for (i = 0; i < Y; i++) {
        out[i] = y[i];
        if (a != 0.0) {
            out[i] += a * k[i];
        }
    }
}

static int fail(const char *what, fxt_status st) {
    fprintf(stderr, "case1: %s: %s\n", what, fxt_status_message(st));
    return 1;
}

int main(int argc, char **argv) {
    double duration = argc > 1 ? strtod(argv[1], NULL) : 30.0;
    long fine_steps, k;
    double y[Y], k1[Y], k2[Y], k3[Y], k4[Y], tmp[Y], e[N], sum_e[N] = {0}, w_e = 0.0;
    fxt_paper_robot_controller c;
    fxt_paper_robot_measurement m0;
    fxt_paper_robot_reference r0 = reference_at(0.0);
    fxt_status st;
    int i;

    if (!(duration > 0.0 && isfinite(duration))) {
        fprintf(stderr, "usage: case1 [duration_s > 0]\n");
        return 2;
    }
    memset(&m0, 0, sizeof m0);
    for (i = 0; i < N; i++) {
        m0.q[i] = r0.q[i] + E0[i];
        m0.qd[i] = 0.0;
    }
    st = fxt_paper_robot_controller_init(&c, &paper_table2, NOMINAL_FACTOR, &m0, &r0);
    if (st != FXT_OK) {
        return fail("controller_init", st);
    }
    memcpy(y, m0.q, sizeof m0.q);
    memcpy(y + N, m0.qd, sizeof m0.qd);
    memcpy(y + 2 * N, c.x, sizeof c.x);

    fine_steps = (long)round(duration / DT);
    if (fine_steps < 1) {
        fine_steps = 1;
    }
    for (k = 0; k < fine_steps; k++) {
        double t = (double)k * DT, h = (double)(k + 1) * DT - t;
        if ((st = rhs(&c, t, y, k1, e)) != FXT_OK) {
            return fail("stage 1", st);
        }
        if (t >= WINDOW_START && t < WINDOW_END) {
            for (i = 0; i < N; i++) {
                sum_e[i] += h * fabs(e[i]);
            }
            w_e += h;
        }
        lin(tmp, y, 0.5 * h, k1);
        if ((st = rhs(&c, t + 0.5 * h, tmp, k2, NULL)) != FXT_OK) {
            return fail("stage 2", st);
        }
        lin(tmp, y, 0.5 * h, k2);
        if ((st = rhs(&c, t + 0.5 * h, tmp, k3, NULL)) != FXT_OK) {
            return fail("stage 3", st);
        }
        lin(tmp, y, h, k3);
        if ((st = rhs(&c, t + h, tmp, k4, NULL)) != FXT_OK) {
            return fail("stage 4", st);
        }
        for (i = 0; i < Y; i++) {
            y[i] += h / 6.0 * k1[i];
            y[i] += h / 3.0 * k2[i];
            y[i] += h / 3.0 * k3[i];
            y[i] += h / 6.0 * k4[i];
        }
    }
    if (!(w_e > 0.0)) {
        fprintf(stderr, "case1: duration %g s ends before the error window [10, 30) s\n", duration);
        return 2;
    }
    printf("mean_abs_error");
    for (i = 0; i < N; i++) {
        printf(" %.17g", sum_e[i] / w_e);
    }
    printf("\n");
    return 0;
}
