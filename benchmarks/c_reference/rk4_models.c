/*
 * Plain C references for the Basilisk scenarios of benchmarks/bench_basilisk.py: fixed-step
 * classical RK4, body axes, the full 3x3 inertia tensor, q renormalised after every step, final
 * state only. What a C programmer would write for each scenario, to say how fast "plain C" is
 * next to Basilisk on the same machine (the target is stated against both).
 *
 *   rigid:  h = I w,                 w' = I^-1 (-(w x h))                    (slide 9)
 *   wheel:  h = I w + Js Omega e,    A w' = -(w x h),  Omega' = -e . w'      (slides 33-36;
 *           A = I - Js e e^T, a free wheel: no motor torque; I the whole-vehicle inertia)
 *   gg:     w' = I^-1 (3 n^2 c x (I c) - w x (I w)),  c = C_BN [-sin nt, 0, cos nt]  (slide 53)
 *   all:    q' = 1/2 q (x) [0, w],  q <- q / |q| after each step
 *
 * Build: cc -O3 -march=native -ffp-contract=off -shared -fPIC rk4_models.c -o librk4_models.so -lm
 */
#include <math.h>

enum { RIGID = 0, WHEEL = 1, GG = 2 };

static inline void rhs(const int model, double t, const double *y, const double *I,
                       const double *Ai, const double *e, double Js, double n, double *dy)
{
    const double q0 = y[0], q1 = y[1], q2 = y[2], q3 = y[3];
    const double w1 = y[4], w2 = y[5], w3 = y[6];
    double h1 = I[0] * w1 + I[1] * w2 + I[2] * w3;
    double h2 = I[3] * w1 + I[4] * w2 + I[5] * w3;
    double h3 = I[6] * w1 + I[7] * w2 + I[8] * w3;
    double m1 = 0.0, m2 = 0.0, m3 = 0.0;
    if (model == WHEEL) {
        const double hw = Js * y[7];
        h1 += e[0] * hw;
        h2 += e[1] * hw;
        h3 += e[2] * hw;
    }
    if (model == GG) {
        const double a1 = -sin(n * t), a3 = cos(n * t);
        /* c_B = C_BN a_N, C_BN = R(q)^T */
        const double c1 = (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * a1 + 2.0 * (q1 * q3 - q0 * q2) * a3;
        const double c2 = 2.0 * (q1 * q2 - q0 * q3) * a1 + 2.0 * (q2 * q3 + q0 * q1) * a3;
        const double c3 = 2.0 * (q1 * q3 + q0 * q2) * a1 + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * a3;
        const double i1 = I[0] * c1 + I[1] * c2 + I[2] * c3;
        const double i2 = I[3] * c1 + I[4] * c2 + I[5] * c3;
        const double i3 = I[6] * c1 + I[7] * c2 + I[8] * c3;
        const double k = 3.0 * n * n;
        m1 = k * (c2 * i3 - c3 * i2);
        m2 = k * (c3 * i1 - c1 * i3);
        m3 = k * (c1 * i2 - c2 * i1);
    }
    const double b1 = m1 - (w2 * h3 - w3 * h2);
    const double b2 = m2 - (w3 * h1 - w1 * h3);
    const double b3 = m3 - (w1 * h2 - w2 * h1);
    dy[0] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3);
    dy[1] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2);
    dy[2] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1);
    dy[3] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1);
    dy[4] = Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3;
    dy[5] = Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3;
    dy[6] = Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3;
    if (model == WHEEL)
        dy[7] = -(e[0] * dy[4] + e[1] * dy[5] + e[2] * dy[6]);
}

static inline void run(const int model, double *y, double dt, long n_steps, const double *I,
                       const double *Ai, const double *e, double Js, double n)
{
    enum { NY = 8 };
    const int ny = model == WHEEL ? 8 : 7;
    double k1[NY], k2[NY], k3[NY], k4[NY], yt[NY];
    for (long step = 0; step < n_steps; step++) {
        const double t = step * dt, h = dt;
        rhs(model, t, y, I, Ai, e, Js, n, k1);
        for (int j = 0; j < ny; j++) yt[j] = y[j] + 0.5 * h * k1[j];
        rhs(model, t + 0.5 * h, yt, I, Ai, e, Js, n, k2);
        for (int j = 0; j < ny; j++) yt[j] = y[j] + 0.5 * h * k2[j];
        rhs(model, t + 0.5 * h, yt, I, Ai, e, Js, n, k3);
        for (int j = 0; j < ny; j++) yt[j] = y[j] + h * k3[j];
        rhs(model, t + h, yt, I, Ai, e, Js, n, k4);
        for (int j = 0; j < ny; j++) y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        const double nq = 1.0 / sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]);
        for (int j = 0; j < 4; j++) y[j] *= nq;
    }
}

/* y: the state (7 or 8 values: q, w[, Omega]) in, the final state out. I, Ai: row-major tensor
 * and the inverse of the model's mass matrix (I, or I - Js e e^T with the wheel). */
void rk4_rigid_plain(double *y, double dt, long n_steps, const double *I, const double *Ai)
{
    run(RIGID, y, dt, n_steps, I, Ai, 0, 0.0, 0.0);
}

void rk4_wheel_plain(double *y, double dt, long n_steps, const double *I, const double *Ai,
                     const double *e, double Js)
{
    run(WHEEL, y, dt, n_steps, I, Ai, e, Js, 0.0);
}

void rk4_gg_plain(double *y, double dt, long n_steps, const double *I, const double *Ai,
                  double n)
{
    run(GG, y, dt, n_steps, I, Ai, 0, 0.0, n);
}
