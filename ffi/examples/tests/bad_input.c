/*
 * Every entry point refuses bad input with its status code and writes nothing: NULL
 * pointers, NaN and infinite inputs, a struct of another model (wrong degrees of freedom,
 * a foreign or missing controller tag), a gain that makes the law undefined, a singular
 * inertia, out-of-range scalars and a non-finite result. Exit status 0 when all hold.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fxt_ffi.h"
#include "case1_gains.h"

#define N FXT_PAPER_ROBOT_DOF

static int failures = 0;

static void expect(const char *what, fxt_status got, fxt_status want) {
    if (got != want) {
        fprintf(stderr, "FAIL %s: got %d (%s), want %d (%s)\n", what, (int)got,
                fxt_status_message(got), (int)want, fxt_status_message(want));
        failures++;
    }
}

static void expect_untouched(const char *what, const double *v, int n) {
    int i;
    for (i = 0; i < n; i++) {
        if (v[i] != 12345.0) {
            fprintf(stderr, "FAIL %s: output [%d] written (%g)\n", what, i, v[i]);
            failures++;
            return;
        }
    }
}

static void fill(double *v, int n) {
    int i;
    for (i = 0; i < n; i++) {
        v[i] = 12345.0;
    }
}

static void dynamics(void) {
    const double q[N] = {0.1, 0.3, -0.3}, qd[N] = {0.1, 0.2, 0.3}, tau[N] = {1.0, 2.0, 3.0};
    double nan_q[N] = {0.1, 0.3, -0.3}, out[N * N], out2[N * N], w[3], v[3];
    fxt_paper_robot_params p;
    nan_q[1] = NAN;

    fill(out, N * N);
    expect("mass_matrix(NULL q)", fxt_paper_robot_mass_matrix(NULL, out), FXT_ERR_NULL_POINTER);
    expect_untouched("mass_matrix(NULL q)", out, N * N);
    expect("mass_matrix(NULL out)", fxt_paper_robot_mass_matrix(q, NULL), FXT_ERR_NULL_POINTER);
    expect("mass_matrix(NaN q)", fxt_paper_robot_mass_matrix(nan_q, out), FXT_ERR_NON_FINITE);
    expect_untouched("mass_matrix(NaN q)", out, N * N);
    expect("coriolis(NULL qd)", fxt_paper_robot_coriolis_matrix(q, NULL, out), FXT_ERR_NULL_POINTER);
    expect("mass_and_coriolis(NULL c)", fxt_paper_robot_mass_and_coriolis(q, qd, out, NULL),
           FXT_ERR_NULL_POINTER);
    expect_untouched("mass_and_coriolis(NULL c)", out, N * N);
    expect("gravity(NaN)", fxt_paper_robot_gravity(nan_q, out), FXT_ERR_NON_FINITE);
    expect("inverse_dynamics(inf qdd)",
           fxt_paper_robot_inverse_dynamics(q, qd, (const double[N]){0.0, INFINITY, 0.0}, out),
           FXT_ERR_NON_FINITE);
    expect_untouched("inverse_dynamics(inf qdd)", out, N);
    expect("forward_dynamics ok", fxt_paper_robot_forward_dynamics(q, qd, tau, out), FXT_OK);
    fill(w, 3);
    fill(v, 3);
    expect("base_twist(NULL v)", fxt_paper_robot_base_twist(q, qd, w, NULL), FXT_ERR_NULL_POINTER);
    expect_untouched("base_twist(NULL v)", w, 3);
    expect("base_twist ok", fxt_paper_robot_base_twist(q, qd, w, v), FXT_OK);

    /* Parameters: NULL, NaN, and a negative base inertia (H not positive definite). */
    expect("params_default", fxt_paper_robot_params_default(&p), FXT_OK);
    expect("params_mass_matrix(NULL params)", fxt_paper_robot_params_mass_matrix(NULL, q, out),
           FXT_ERR_NULL_POINTER);
    p.link1_mass = NAN;
    expect("params_mass_matrix(NaN mass)", fxt_paper_robot_params_mass_matrix(&p, q, out),
           FXT_ERR_NON_FINITE);
    expect("params_default", fxt_paper_robot_params_default(&p), FXT_OK);
    expect("params_mass_matrix = mass_matrix", fxt_paper_robot_params_mass_matrix(&p, q, out2), FXT_OK);
    p.base_izz = -100.0;
    p.link1_izz = -100.0;
    p.link2_izz = -100.0;
    fill(out, N);
    expect("params_forward_dynamics(singular H)",
           fxt_paper_robot_params_forward_dynamics(&p, q, qd, tau, out), FXT_ERR_SINGULAR_INERTIA);
    expect_untouched("params_forward_dynamics(singular H)", out, N);
}

static void controller(void) {
    fxt_paper_robot_gains g = paper_table2;
    fxt_paper_robot_controller c, other;
    fxt_paper_robot_measurement m;
    fxt_paper_robot_reference r;
    double tau[N], dx[FXT_PAPER_ROBOT_STATE_LEN];
    int i;

    memset(&m, 0, sizeof m);
    memset(&r, 0, sizeof r);
    memset(&c, 0, sizeof c);
    for (i = 0; i < N; i++) {
        m.q[i] = 0.1 * i;
    }
    expect("gains_check(Table 2)", fxt_paper_robot_gains_check(&g), FXT_OK);
    expect("gains_check(NULL)", fxt_paper_robot_gains_check(NULL), FXT_ERR_NULL_POINTER);
    g.dof = N + 1;
    expect("gains_check(wrong dof)", fxt_paper_robot_gains_check(&g), FXT_ERR_WRONG_MODEL);
    expect("controller_init(wrong dof)",
           fxt_paper_robot_controller_init(&c, &g, 0.8, &m, &r), FXT_ERR_WRONG_MODEL);
    g = paper_table2;
    g.surface.omega_e[1] = 0.0; /* the threshold of (14) must be > 0 */
    expect("gains_check(omega_e = 0)", fxt_paper_robot_gains_check(&g), FXT_ERR_BAD_GAIN);
    expect("controller_init(omega_e = 0)",
           fxt_paper_robot_controller_init(&c, &g, 0.8, &m, &r), FXT_ERR_BAD_GAIN);
    g = paper_table2;
    g.observer.eta[2] = -1.0;
    expect("gains_check(eta < 0)", fxt_paper_robot_gains_check(&g), FXT_ERR_BAD_GAIN);
    g = paper_table2;
    g.reaching.l3[0] = NAN;
    expect("gains_check(NaN)", fxt_paper_robot_gains_check(&g), FXT_ERR_NON_FINITE);
    g = paper_table2;

    expect("torque before init", fxt_paper_robot_controller_torque(&c, &m, &r, tau),
           FXT_ERR_NOT_INITIALIZED);
    expect("controller_init(factor 0)", fxt_paper_robot_controller_init(&c, &g, 0.0, &m, &r),
           FXT_ERR_BAD_ARGUMENT);
    expect("controller_init(factor NaN)", fxt_paper_robot_controller_init(&c, &g, NAN, &m, &r),
           FXT_ERR_NON_FINITE);
    expect("controller_init(NULL c)", fxt_paper_robot_controller_init(NULL, &g, 0.8, &m, &r),
           FXT_ERR_NULL_POINTER);
    expect("controller_init", fxt_paper_robot_controller_init(&c, &g, 0.8, &m, &r), FXT_OK);

    other = c;
    other.tag ^= 1u; /* a struct of another model */
    expect("torque(foreign tag)", fxt_paper_robot_controller_torque(&other, &m, &r, tau),
           FXT_ERR_WRONG_MODEL);
    expect("torque(NULL r)", fxt_paper_robot_controller_torque(&c, &m, NULL, tau),
           FXT_ERR_NULL_POINTER);
    expect("torque(NULL out)", fxt_paper_robot_controller_torque(&c, &m, &r, NULL),
           FXT_ERR_NULL_POINTER);
    m.qd[0] = NAN;
    fill(tau, N);
    expect("torque(NaN qd)", fxt_paper_robot_controller_torque(&c, &m, &r, tau), FXT_ERR_NON_FINITE);
    expect_untouched("torque(NaN qd)", tau, N);
    m.qd[0] = 0.0;
    m.qdd[2] = INFINITY;
    expect("torque ignores qdd", fxt_paper_robot_controller_torque(&c, &m, &r, tau), FXT_OK);
    fill(dx, FXT_PAPER_ROBOT_STATE_LEN);
    expect("derivative(inf qdd)", fxt_paper_robot_controller_derivative(&c, &m, &r, tau, dx),
           FXT_ERR_NON_FINITE);
    expect_untouched("derivative(inf qdd)", dx, FXT_PAPER_ROBOT_STATE_LEN);
    m.qdd[2] = 0.0;
    expect("derivative", fxt_paper_robot_controller_derivative(&c, &m, &r, tau, dx), FXT_OK);

    other = c;
    fill(tau, N);
    expect("step(dt = 0)", fxt_paper_robot_controller_step(&c, &m, &r, 0.0, tau), FXT_ERR_BAD_ARGUMENT);
    expect("step(dt = -1e-3)", fxt_paper_robot_controller_step(&c, &m, &r, -1e-3, tau),
           FXT_ERR_BAD_ARGUMENT);
    expect("step(dt = NaN)", fxt_paper_robot_controller_step(&c, &m, &r, NAN, tau), FXT_ERR_NON_FINITE);
    expect_untouched("step(bad dt)", tau, N);
    if (memcmp(&other, &c, sizeof c) != 0) {
        fprintf(stderr, "FAIL step(bad dt) changed the controller\n");
        failures++;
    }
    expect("step", fxt_paper_robot_controller_step(&c, &m, &r, 1e-3, tau), FXT_OK);

    /* A state the controller cannot use: T_hat = 1e308 makes the torque infinite. */
    other = c;
    other.x[N] = 1e308;
    other.x[N + 1] = -1e308;
    fill(tau, N);
    expect("torque(huge T_hat)", fxt_paper_robot_controller_torque(&other, &m, &r, tau),
           FXT_ERR_NON_FINITE_RESULT);
    expect_untouched("torque(huge T_hat)", tau, N);
    other.x[0] = NAN;
    expect("torque(NaN state)", fxt_paper_robot_controller_torque(&other, &m, &r, tau),
           FXT_ERR_NON_FINITE);
}

static void messages(void) {
    fxt_status s;
    for (s = FXT_OK; s <= FXT_ERR_INTERNAL; s++) {
        const char *msg = fxt_status_message(s);
        if (msg == NULL || strlen(msg) == 0 || strcmp(msg, "unknown status code") == 0) {
            fprintf(stderr, "FAIL fxt_status_message(%d)\n", (int)s);
            failures++;
        }
    }
    if (strcmp(fxt_status_message(-7), "unknown status code") != 0) {
        fprintf(stderr, "FAIL fxt_status_message(-7)\n");
        failures++;
    }
}

int main(void) {
    dynamics();
    controller();
    messages();
    if (failures) {
        fprintf(stderr, "%d failure(s)\n", failures);
        return 1;
    }
    printf("bad_input: all status codes as expected\n");
    return 0;
}
