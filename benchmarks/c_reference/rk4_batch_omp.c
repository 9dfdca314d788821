/*
 * Plain C reference for benchmarks/bench_batch_c.py: N independent torque-free rigid bodies
 * (full 3x3 inertia tensor shared by all, attitude quaternion, 7 states each), fixed-step
 * classical RK4, quaternion renormalised after every step, final state only.
 *
 * Same equations and the same operation order as rk4_rigid.c (itself a copy of
 * polhode.integrators.rk4 + polhode.models.equations.rhs for a rigid body):
 *
 *   h  = I w,   w' = I^-1 (-(w x h)),   q' = 1/2 q (x) [0, w],   q <- q * unit_scale(q.q) (polhode.integrators.rk4.unit_scale).
 *
 * Two layouts, both parallelised with OpenMP over trajectories:
 *
 * rk4_batch_soa  structure of arrays, y[7][n] (row j = state j of every trajectory). The
 *                trajectories are cut into blocks of BLOCK; each thread integrates whole blocks
 *                for all steps, with the stage arrays k1..k4, yt[7][BLOCK] on its stack (L1),
 *                and every stage loops over the trajectories of the block innermost
 *                (#pragma omp simd), so the compiler vectorises across trajectories.
 * rk4_batch_aos  array of structures, y[n][7]; one trajectory per loop iteration (what a
 *                numba prange over runs does), each with the scalar loop of rk4_rigid.c.
 *
 * Build: cc -O3 -march=native -fopenmp -ffp-contract=off -shared -fPIC rk4_batch_omp.c -lm
 * -ffp-contract=off: no a*b+c fusion, as numba (fastmath off), so results equal polhode's to
 * the last bit (vector and scalar IEEE operations round the same way).
 *
 * threads > 0 sets the OpenMP team size of the call; loop_seconds (may be NULL) receives the
 * wall time of the parallel loop (omp_get_wtime).
 */
#include <math.h>
#include <omp.h>

#define NY 7
#define BLOCK 64

static inline double unit_scale(double s)
{
    const double d = s - 1.0;
    return fabs(d) < 1e-8 ? 1.0 - 0.5 * d : 1.0 / sqrt(s);
}

static void rhs_soa(const double (*y)[BLOCK], const double *I, const double *Ai,
                    double (*dy)[BLOCK], long m)
{
    const double I0 = I[0], I1 = I[1], I2 = I[2], I3 = I[3], I4 = I[4], I5 = I[5],
                 I6 = I[6], I7 = I[7], I8 = I[8];
    const double A0 = Ai[0], A1 = Ai[1], A2 = Ai[2], A3 = Ai[3], A4 = Ai[4], A5 = Ai[5],
                 A6 = Ai[6], A7 = Ai[7], A8 = Ai[8];
#pragma omp simd
    for (long i = 0; i < m; i++) {
        const double q0 = y[0][i], q1 = y[1][i], q2 = y[2][i], q3 = y[3][i];
        const double w1 = y[4][i], w2 = y[5][i], w3 = y[6][i];
        const double h1 = I0 * w1 + I1 * w2 + I2 * w3;
        const double h2 = I3 * w1 + I4 * w2 + I5 * w3;
        const double h3 = I6 * w1 + I7 * w2 + I8 * w3;
        const double b1 = 0.0 - (w2 * h3 - w3 * h2);
        const double b2 = 0.0 - (w3 * h1 - w1 * h3);
        const double b3 = 0.0 - (w1 * h2 - w2 * h1);
        dy[0][i] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3);
        dy[1][i] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2);
        dy[2][i] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1);
        dy[3][i] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1);
        dy[4][i] = A0 * b1 + A1 * b2 + A2 * b3;
        dy[5][i] = A3 * b1 + A4 * b2 + A5 * b3;
        dy[6][i] = A6 * b1 + A7 * b2 + A8 * b3;
    }
}

static void block_soa(double *y_all, long n, long start, long m, long n_steps, double dt,
                      const double *I, const double *Ai)
{
    double y[NY][BLOCK], k1[NY][BLOCK], k2[NY][BLOCK], k3[NY][BLOCK], k4[NY][BLOCK],
           yt[NY][BLOCK];
    const double h = dt, hh = 0.5 * dt, h6 = dt / 6.0;
    for (int j = 0; j < NY; j++)
        for (long i = 0; i < m; i++) y[j][i] = y_all[j * n + start + i];
    for (long step = 0; step < n_steps; step++) {
        rhs_soa((const double (*)[BLOCK])y, I, Ai, k1, m);
        for (int j = 0; j < NY; j++) {
#pragma omp simd
            for (long i = 0; i < m; i++) yt[j][i] = y[j][i] + hh * k1[j][i];
        }
        rhs_soa((const double (*)[BLOCK])yt, I, Ai, k2, m);
        for (int j = 0; j < NY; j++) {
#pragma omp simd
            for (long i = 0; i < m; i++) yt[j][i] = y[j][i] + hh * k2[j][i];
        }
        rhs_soa((const double (*)[BLOCK])yt, I, Ai, k3, m);
        for (int j = 0; j < NY; j++) {
#pragma omp simd
            for (long i = 0; i < m; i++) yt[j][i] = y[j][i] + h * k3[j][i];
        }
        rhs_soa((const double (*)[BLOCK])yt, I, Ai, k4, m);
        for (int j = 0; j < NY; j++) {
#pragma omp simd
            for (long i = 0; i < m; i++)
                y[j][i] += h6 * (k1[j][i] + 2.0 * (k2[j][i] + k3[j][i]) + k4[j][i]);
        }
#pragma omp simd
        for (long i = 0; i < m; i++) {
            const double nq = unit_scale(y[0][i] * y[0][i] + y[1][i] * y[1][i]
                                         + y[2][i] * y[2][i] + y[3][i] * y[3][i]);
            y[0][i] *= nq;
            y[1][i] *= nq;
            y[2][i] *= nq;
            y[3][i] *= nq;
        }
    }
    for (int j = 0; j < NY; j++)
        for (long i = 0; i < m; i++) y_all[j * n + start + i] = y[j][i];
}

/* y: (7, n) row-major, initial states in, final states out. */
void rk4_batch_soa(double *y, long n, long n_steps, double dt, const double *I,
                   const double *Ai, int threads, double *loop_seconds)
{
    const long n_blocks = (n + BLOCK - 1) / BLOCK;
    if (threads > 0) omp_set_num_threads(threads);
    const double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long b = 0; b < n_blocks; b++) {
        const long start = b * BLOCK;
        const long m = n - start < BLOCK ? n - start : BLOCK;
        block_soa(y, n, start, m, n_steps, dt, I, Ai);
    }
    if (loop_seconds) *loop_seconds = omp_get_wtime() - t0;
}

static void rhs1(const double *y, const double *I, const double *Ai, double *dy)
{
    const double q0 = y[0], q1 = y[1], q2 = y[2], q3 = y[3];
    const double w1 = y[4], w2 = y[5], w3 = y[6];
    const double h1 = I[0] * w1 + I[1] * w2 + I[2] * w3;
    const double h2 = I[3] * w1 + I[4] * w2 + I[5] * w3;
    const double h3 = I[6] * w1 + I[7] * w2 + I[8] * w3;
    const double b1 = 0.0 - (w2 * h3 - w3 * h2);
    const double b2 = 0.0 - (w3 * h1 - w1 * h3);
    const double b3 = 0.0 - (w1 * h2 - w2 * h1);
    dy[0] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3);
    dy[1] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2);
    dy[2] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1);
    dy[3] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1);
    dy[4] = Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3;
    dy[5] = Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3;
    dy[6] = Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3;
}

/* y: (n, 7) row-major, initial states in, final states out. */
void rk4_batch_aos(double *y_all, long n, long n_steps, double dt, const double *I,
                   const double *Ai, int threads, double *loop_seconds)
{
    if (threads > 0) omp_set_num_threads(threads);
    const double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long r = 0; r < n; r++) {
        double y[NY], k1[NY], k2[NY], k3[NY], k4[NY], yt[NY];
        const double h = dt;
        int j;
        for (j = 0; j < NY; j++) y[j] = y_all[r * NY + j];
        for (long step = 0; step < n_steps; step++) {
            rhs1(y, I, Ai, k1);
            for (j = 0; j < NY; j++) yt[j] = y[j] + 0.5 * h * k1[j];
            rhs1(yt, I, Ai, k2);
            for (j = 0; j < NY; j++) yt[j] = y[j] + 0.5 * h * k2[j];
            rhs1(yt, I, Ai, k3);
            for (j = 0; j < NY; j++) yt[j] = y[j] + h * k3[j];
            rhs1(yt, I, Ai, k4);
            for (j = 0; j < NY; j++) y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
            const double nq = unit_scale(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]);
            y[0] *= nq;
            y[1] *= nq;
            y[2] *= nq;
            y[3] *= nq;
        }
        for (j = 0; j < NY; j++) y_all[r * NY + j] = y[j];
    }
    if (loop_seconds) *loop_seconds = omp_get_wtime() - t0;
}
