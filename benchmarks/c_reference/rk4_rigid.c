/*
 * Plain C reference for benchmarks/run.py: fixed-step classical RK4 of the torque-free rigid
 * body with a full 3x3 inertia tensor and the attitude quaternion (7 states).
 *
 * Same equations and the same operation order as polhode.core.rk4 + polhode.core.dynamics.rhs
 * for a rigid body (no wheels, damper or torques):
 *
 *   h  = I w                                  (angular momentum, B components, N m s)
 *   w' = I^-1 (-(w x h))                      (Euler's equations, full tensor, lecture slide 9)
 *   q' = 1/2 q (x) [0, w]                     (quaternion kinematics, q_NB scalar first)
 *
 * and after every step q <- q * unit_scale(q.q) (polhode.core.rk4.unit_scale: 1 - d/2 for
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

/* The per-axis form of polhode.core.rk4_rigid (torque-free, no accumulators), operation for
 * operation: w_i' = s_i w_j w_k with s_i = (I_j - I_k) / I_i (par[0..2]; "unused" is not read),
 * the quaternion rate g = Omega(w) q = 2 q' with the stage weights halved. */
long rk4_rigid_axes(const double *y0, double dt, long n_steps, double last_dt, long stride,
                    const double *par, const double *unused, double *out_t, double *out_y,
                    double *loop_seconds)
{
    const double s1 = par[0], s2 = par[1], s3 = par[2];
    double q0 = y0[0], q1 = y0[1], q2 = y0[2], q3 = y0[3], w1 = y0[4], w2 = y0[5], w3 = y0[6];
    const double dt_2 = 0.5 * dt, dt_4 = 0.25 * dt, dt_6 = dt / 6.0, dt_12 = dt / 12.0;
    struct timespec t_start, t_end;
    long row = 1, countdown = stride;
    double t = 0.0;
    (void)unused;

#define RATES(Q0, Q1, Q2, Q3, W1, W2, W3, G0, G1, G2, G3, D1, D2, D3) \
    const double D1 = s1 * ((W2) * (W3)), D2 = s2 * ((W3) * (W1)), D3 = s3 * ((W1) * (W2)); \
    const double G0 = (-(Q1) * (W1) - (Q2) * (W2)) - (Q3) * (W3); \
    const double G1 = ((Q0) * (W1) + (Q2) * (W3)) - (Q3) * (W2); \
    const double G2 = ((Q0) * (W2) - (Q1) * (W3)) + (Q3) * (W1); \
    const double G3 = ((Q0) * (W3) + (Q1) * (W2)) - (Q2) * (W1);

    clock_gettime(CLOCK_MONOTONIC, &t_start);
    for (int j = 0; j < 7; j++) out_y[j] = y0[j];
    out_t[0] = 0.0;
    for (long step = 0; step < n_steps; step++) {
        double h = dt, hh = dt_2, hq = dt_4, h6 = dt_6, h12 = dt_12;
        if (step == n_steps - 1) {
            h = last_dt; hh = 0.5 * h; hq = 0.25 * h; h6 = h / 6.0; h12 = h / 12.0;
        }
        RATES(q0, q1, q2, q3, w1, w2, w3, g10, g11, g12, g13, k11, k12, k13)
        RATES(q0 + hq * g10, q1 + hq * g11, q2 + hq * g12, q3 + hq * g13,
              w1 + hh * k11, w2 + hh * k12, w3 + hh * k13, g20, g21, g22, g23, k21, k22, k23)
        RATES(q0 + hq * g20, q1 + hq * g21, q2 + hq * g22, q3 + hq * g23,
              w1 + hh * k21, w2 + hh * k22, w3 + hh * k23, g30, g31, g32, g33, k31, k32, k33)
        RATES(q0 + hh * g30, q1 + hh * g31, q2 + hh * g32, q3 + hh * g33,
              w1 + h * k31, w2 + h * k32, w3 + h * k33, g40, g41, g42, g43, k41, k42, k43)
        q0 += h12 * (g10 + 2.0 * (g20 + g30) + g40);
        q1 += h12 * (g11 + 2.0 * (g21 + g31) + g41);
        q2 += h12 * (g12 + 2.0 * (g22 + g32) + g42);
        q3 += h12 * (g13 + 2.0 * (g23 + g33) + g43);
        w1 += h6 * (k11 + 2.0 * (k21 + k31) + k41);
        w2 += h6 * (k12 + 2.0 * (k22 + k32) + k42);
        w3 += h6 * (k13 + 2.0 * (k23 + k33) + k43);
        const double nq = unit_scale(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        q0 *= nq; q1 *= nq; q2 *= nq; q3 *= nq;
        t = step < n_steps - 1 ? (step + 1) * dt : (n_steps - 1) * dt + last_dt;
        if (--countdown == 0 || step == n_steps - 1) {
            double *o = out_y + row * 7;
            out_t[row] = t;
            o[0] = q0; o[1] = q1; o[2] = q2; o[3] = q3; o[4] = w1; o[5] = w2; o[6] = w3;
            row++;
            countdown = stride;
        }
    }
#undef RATES
    clock_gettime(CLOCK_MONOTONIC, &t_end);
    if (loop_seconds)
        *loop_seconds = (double)(t_end.tv_sec - t_start.tv_sec)
                        + 1e-9 * (double)(t_end.tv_nsec - t_start.tv_nsec);
    return row;
}
