/*
 * Plain C reference for benchmarks/run.py: fixed-step classical RK4 of the torque-free rigid
 * body with a full 3x3 inertia tensor and the attitude quaternion (7 states).
 *
 * Same equations and the same operation order as polhode.integrators.rk4 + polhode.models.equations.rhs
 * for a rigid body (no wheels, damper or torques):
 *
 *   h  = I w                                  (angular momentum, B components, N m s)
 *   w' = I^-1 (-(w x h))                      (Euler's equations, full tensor, lecture slide 9)
 *   q' = 1/2 q (x) [0, w]                     (quaternion kinematics, q_NB scalar first)
 *
 * and after every step q <- q * unit_scale(q.q) (polhode.integrators.rk4.unit_scale: 1 - d/2 for
 * q.q = 1 + d with |d| < 1e-8, else 1/sqrt(q.q)), exactly as polhode does.
 * Sampling as polhode's rk4 kernel (a countdown, no integer division per step): out_y[0] = y0,
 * row k = state after step k*stride, the last row = final state; returns the number of rows
 * written.  The state size is a compile-time constant (7), as in polhode's specialised kernel.
 * No allocation in the loop.
 *
 * Build: cc -O3 -march=native -shared -fPIC rk4_rigid.c -o librk4_rigid.so -lm
 */
#include <math.h>
#include <time.h>

static inline double unit_scale(double s)
{
    const double d = s - 1.0;
    return fabs(d) < 1e-8 ? 1.0 - 0.5 * d : 1.0 / sqrt(s);
}

static inline void quat_rates(const double *y, double *dy)
{
    /* q' = 1/2 q (x) [0, w] */
    const double q0 = y[0], q1 = y[1], q2 = y[2], q3 = y[3];
    const double w1 = y[4], w2 = y[5], w3 = y[6];
    dy[0] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3);
    dy[1] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2);
    dy[2] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1);
    dy[3] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1);
}

static inline void rhs_principal(const double *y, const double *I, const double *Ai,
                                 double *dy)
{
    /* principal axes: I = diag(I[0], I[4], I[8]), A^-1 = diag(Ai[0], Ai[4], Ai[8]) */
    const double w1 = y[4], w2 = y[5], w3 = y[6];
    const double h1 = I[0] * w1, h2 = I[4] * w2, h3 = I[8] * w3;
    const double b1 = 0.0 - (w2 * h3 - w3 * h2);
    const double b2 = 0.0 - (w3 * h1 - w1 * h3);
    const double b3 = 0.0 - (w1 * h2 - w2 * h1);
    quat_rates(y, dy);
    dy[4] = Ai[0] * b1;
    dy[5] = Ai[4] * b2;
    dy[6] = Ai[8] * b3;
}

static inline void rhs(const double *y, const double *I, const double *Ai, double *dy)
{
    const double w1 = y[4], w2 = y[5], w3 = y[6];
    const double h1 = I[0] * w1 + I[1] * w2 + I[2] * w3;
    const double h2 = I[3] * w1 + I[4] * w2 + I[5] * w3;
    const double h3 = I[6] * w1 + I[7] * w2 + I[8] * w3;
    const double b1 = 0.0 - (w2 * h3 - w3 * h2);
    const double b2 = 0.0 - (w3 * h1 - w1 * h3);
    const double b3 = 0.0 - (w1 * h2 - w2 * h1);
    quat_rates(y, dy);
    dy[4] = Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3;
    dy[5] = Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3;
    dy[6] = Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3;
}

/* I, Ai: row-major 3x3 inertia tensor and its inverse (kg m^2, 1/(kg m^2)); with principal != 0
 * only their diagonals are read (a body in principal axes).
 * loop_seconds (may be NULL) receives the time spent in the stepping loop (CLOCK_MONOTONIC). */
static inline long run(const double *y0, double dt, long n_steps, double last_dt, long stride,
                       const double *I, const double *Ai, double *out_t, double *out_y,
                       double *loop_seconds, const int principal)
{
    enum { NY = 7 };
    double y[NY], k1[NY], k2[NY], k3[NY], k4[NY], yt[NY];
    struct timespec t_start, t_end;
    long row = 1;
    long countdown = stride;
    double t = 0.0;
    int j;

    clock_gettime(CLOCK_MONOTONIC, &t_start);
    for (j = 0; j < NY; j++) {
        y[j] = y0[j];
        out_y[j] = y[j];
    }
    out_t[0] = 0.0;
    for (long step = 0; step < n_steps; step++) {
        const double h = step < n_steps - 1 ? dt : last_dt;
        if (principal) rhs_principal(y, I, Ai, k1); else rhs(y, I, Ai, k1);
        for (j = 0; j < NY; j++) yt[j] = y[j] + 0.5 * h * k1[j];
        if (principal) rhs_principal(yt, I, Ai, k2); else rhs(yt, I, Ai, k2);
        for (j = 0; j < NY; j++) yt[j] = y[j] + 0.5 * h * k2[j];
        if (principal) rhs_principal(yt, I, Ai, k3); else rhs(yt, I, Ai, k3);
        for (j = 0; j < NY; j++) yt[j] = y[j] + h * k3[j];
        if (principal) rhs_principal(yt, I, Ai, k4); else rhs(yt, I, Ai, k4);
        for (j = 0; j < NY; j++) y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        const double nq = unit_scale(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]);
        y[0] *= nq;
        y[1] *= nq;
        y[2] *= nq;
        y[3] *= nq;
        t = step < n_steps - 1 ? (step + 1) * dt : (n_steps - 1) * dt + last_dt;
        if (--countdown == 0 || step == n_steps - 1) {
            out_t[row] = t;
            for (j = 0; j < NY; j++) out_y[row * NY + j] = y[j];
            row++;
            countdown = stride;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t_end);
    if (loop_seconds)
        *loop_seconds = (double)(t_end.tv_sec - t_start.tv_sec)
                        + 1e-9 * (double)(t_end.tv_nsec - t_start.tv_nsec);
    return row;
}

long rk4_rigid(const double *y0, double dt, long n_steps, double last_dt, long stride,
               const double *I, const double *Ai, double *out_t, double *out_y,
               double *loop_seconds)
{
    return run(y0, dt, n_steps, last_dt, stride, I, Ai, out_t, out_y, loop_seconds, 0);
}

/* The same body described in its principal axes (diagonal I and A^-1). */
long rk4_rigid_principal(const double *y0, double dt, long n_steps, double last_dt, long stride,
                         const double *I, const double *Ai, double *out_t, double *out_y,
                         double *loop_seconds)
{
    return run(y0, dt, n_steps, last_dt, stride, I, Ai, out_t, out_y, loop_seconds, 1);
}

/* The per-axis form of polhode.integrators.rk4_rigid (torque-free, no accumulators), operation for
 * operation: w_i' = s_i w_j w_k with s_i = (I_j - I_k) / I_i (par[0..2]; "unused" is not read),
 * the quaternion rate g = Omega(w) q = 2 q' with the stage weights halved, the fused
 * multiply-adds where polhode.core.fma writes them (C99 fma(), one rounding), the last step
 * peeled off the loop, and the renormalisation deferred: the first stage of a step evaluates
 * at the raw quaternion r and scales, g(nq r) = nq g(r), while the later stages start from
 * q = nq r. */
#define RATES(Q0, Q1, Q2, Q3, W1, W2, W3, GS, G0, G1, G2, G3, D1, D2, D3) \
    const double D1 = s1 * ((W2) * (W3)), D2 = s2 * ((W3) * (W1)), D3 = s3 * ((W1) * (W2)); \
    const double G0 = (GS) * fma(-(Q1), (W1), fma(-(Q2), (W2), -((Q3) * (W3)))); \
    const double G1 = (GS) * fma((Q0), (W1), fma((Q2), (W3), -((Q3) * (W2)))); \
    const double G2 = (GS) * fma((Q0), (W2), fma(-(Q1), (W3), (Q3) * (W1))); \
    const double G3 = (GS) * fma((Q0), (W3), fma((Q1), (W2), -((Q2) * (W1))));

/* One step of h from q = nq r (state: q, r, nq, w; all updated). */
static inline void step_axes(double s1, double s2, double s3, double *q, double *r, double *nq,
                             double *w, double h, double hh, double hq, double h6, double h12)
{
    const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
    const double w1 = w[0], w2 = w[1], w3 = w[2];
    RATES(r[0], r[1], r[2], r[3], w1, w2, w3, *nq, g10, g11, g12, g13, k11, k12, k13)
    RATES(fma(hq, g10, q0), fma(hq, g11, q1), fma(hq, g12, q2), fma(hq, g13, q3),
          fma(hh, k11, w1), fma(hh, k12, w2), fma(hh, k13, w3), 1.0,
          g20, g21, g22, g23, k21, k22, k23)
    RATES(fma(hq, g20, q0), fma(hq, g21, q1), fma(hq, g22, q2), fma(hq, g23, q3),
          fma(hh, k21, w1), fma(hh, k22, w2), fma(hh, k23, w3), 1.0,
          g30, g31, g32, g33, k31, k32, k33)
    RATES(fma(hh, g30, q0), fma(hh, g31, q1), fma(hh, g32, q2), fma(hh, g33, q3),
          fma(h, k31, w1), fma(h, k32, w2), fma(h, k33, w3), 1.0,
          g40, g41, g42, g43, k41, k42, k43)
    const double r0 = fma(h12, fma(2.0, g20 + g30, g10) + g40, q0);
    const double r1 = fma(h12, fma(2.0, g21 + g31, g11) + g41, q1);
    const double r2 = fma(h12, fma(2.0, g22 + g32, g12) + g42, q2);
    const double r3 = fma(h12, fma(2.0, g23 + g33, g13) + g43, q3);
    w[0] = fma(h6, fma(2.0, k21 + k31, k11) + k41, w1);
    w[1] = fma(h6, fma(2.0, k22 + k32, k12) + k42, w2);
    w[2] = fma(h6, fma(2.0, k23 + k33, k13) + k43, w3);
    const double n = unit_scale(fma(r0, r0, r1 * r1) + fma(r2, r2, r3 * r3));
    r[0] = r0; r[1] = r1; r[2] = r2; r[3] = r3;
    q[0] = r0 * n; q[1] = r1 * n; q[2] = r2 * n; q[3] = r3 * n;
    *nq = n;
}
#undef RATES

static inline long sample_axes(double *out_t, double *out_y, long row, double t, const double *q,
                               const double *w)
{
    double *o = out_y + row * 7;
    out_t[row] = t;
    o[0] = q[0]; o[1] = q[1]; o[2] = q[2]; o[3] = q[3]; o[4] = w[0]; o[5] = w[1]; o[6] = w[2];
    return row + 1;
}

long rk4_rigid_axes(const double *y0, double dt, long n_steps, double last_dt, long stride,
                    const double *par, const double *unused, double *out_t, double *out_y,
                    double *loop_seconds)
{
    const double s1 = par[0], s2 = par[1], s3 = par[2];
    double q[4] = {y0[0], y0[1], y0[2], y0[3]}, r[4] = {y0[0], y0[1], y0[2], y0[3]};
    double w[3] = {y0[4], y0[5], y0[6]}, nq = 1.0;
    const double dt_2 = 0.5 * dt, dt_4 = 0.25 * dt, dt_6 = dt / 6.0, dt_12 = dt / 12.0;
    struct timespec t_start, t_end;
    long row = 1, countdown = stride;
    (void)unused;

    clock_gettime(CLOCK_MONOTONIC, &t_start);
    for (int j = 0; j < 7; j++) out_y[j] = y0[j];
    out_t[0] = 0.0;
    if (n_steps >= 1) {
        for (long step = 0; step < n_steps - 1; step++) {
            step_axes(s1, s2, s3, q, r, &nq, w, dt, dt_2, dt_4, dt_6, dt_12);
            if (--countdown == 0) {
                row = sample_axes(out_t, out_y, row, (step + 1) * dt, q, w);
                countdown = stride;
            }
        }
        const double h = last_dt;
        step_axes(s1, s2, s3, q, r, &nq, w, h, 0.5 * h, 0.25 * h, h / 6.0, h / 12.0);
        row = sample_axes(out_t, out_y, row, (n_steps - 1) * dt + last_dt, q, w);
    }
    clock_gettime(CLOCK_MONOTONIC, &t_end);
    if (loop_seconds)
        *loop_seconds = (double)(t_end.tv_sec - t_start.tv_sec)
                        + 1e-9 * (double)(t_end.tv_nsec - t_start.tv_nsec);
    return row;
}
