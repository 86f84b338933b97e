/* The law of the suite's test FMUs, shared by the FMI 2.0 (pd/pd.c) and FMI 3.0 (pd3/pd3.c)
 * wrappers so that both compute the same numbers: rust-ctrl's PD (rust-ctrl/src/pd.rs), term
 * by term in the same order,
 *
 *     w_d = k_ff*a_d - k_p*(x - x_d) - k_d*(v - v_d),    u = w_d / e_n,
 *
 * with two test parameters that make it misbehave on purpose, for the suite's bad-input cases:
 * fail_at >= 0 makes every doStep from that time on fail, and nan_at >= 0 makes the output NaN
 * from that time on. Both are -1 (never) by default. The variables are doubles indexed by
 * their value reference.
 */
#ifndef PD_LAW_H
#define PD_LAW_H

#include <math.h>
#include <string.h>

enum { X_D, V_D, A_D, X, V, U, K_P, K_D, K_FF, E_N, FAIL_AT, NAN_AT, N_VARS };

static void pd_defaults(double r[N_VARS]) {
    memset(r, 0, N_VARS * sizeof r[0]);
    r[K_P] = 1.0e4;
    r[K_D] = 200.0;
    r[K_FF] = 1.0;
    r[E_N] = 1.55;
    r[FAIL_AT] = -1.0;
    r[NAN_AT] = -1.0;
}

/* One doStep at time t: 0 on success, -1 when it fails on purpose (fail_at). */
static int pd_step(double r[N_VARS], double t) {
    if (r[FAIL_AT] >= 0.0 && t >= r[FAIL_AT]) return -1;
    double e = r[X] - r[X_D];
    double edot = r[V] - r[V_D];
    double w_d = r[K_FF] * r[A_D] - r[K_P] * e - r[K_D] * edot;
    r[U] = w_d / r[E_N];
    if (r[NAN_AT] >= 0.0 && t >= r[NAN_AT]) r[U] = NAN;
    return 0;
}

#endif
