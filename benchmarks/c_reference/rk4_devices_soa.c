/*
 * Plain C SoA RK4 loops of the models with devices, for benchmarks/bench_batch_limit.py: the
 * shared limit's loop (../shared/bench/limit/rk4.c: blocks of 64 lanes, each lane's RK4 step
 * inlined in a `#pragma GCC ivdep` loop over the lanes, OpenMP over the blocks, built with its
 * flags -O3 -march=native -std=gnu11 -fopenmp) with the equations of polhode's models, principal
 * axes I = diag(I1, I2, I3) (kg m^2), SI units, q = q_NB scalar first. Like the limit, no
 * renormalisation of q; unlike it, each model's energy-budget accumulator is integrated too, as
 * polhode's model carries it (polhode.models.equations):
 *
 * MODEL_WHEEL (8 states q, w, W_motor): one wheel of axial inertia IR held at the relative speed
 *   Omega about body axis 3 (slides 31-38), h = IR Omega:
 *     I w' = -w x (I w + h e3),   W_motor' = Omega IR (e3 . w')        (motor torque IR e3 . w')
 * MODEL_FUEL (11 states q, w, sigma, E_diss): the viscous fuel ball (Rahn & Barba 1991, eq. 2):
 *     (I - J) w' = -w x (I w) + Delta sigma,   sigma' = -(Delta / J) sigma - w' - w x sigma,
 *     E_diss' = Delta |sigma|^2
 * MODEL_GG (8 states q, w, W_ext): gravity gradient on a circular orbit of mean motion n
 *   (slide 53), c = C_BN a3_N(t), a3_N(t) = (-sin nt, 0, cos nt) (the orbit frame A = N at t = 0
 *   turning about -a2), computed once a stage for all lanes:
 *     I w' = -w x (I w) + 3 n^2 c x (I c),   W_ext' = w . M
 *
 * MODEL_REDUCE (7 states q, w, then 8 rows of running reductions): the limit's torque-free rigid
 *   body, I w' = -w x (I w), with polhode.batch's default reductions folded in after every step
 *   in the same lane loop (polhode.integrators.batch._reduce_step; axis e, cos_tol = cos of the
 *   settle tolerance): H = I w, T = w . H / 2; the smallest cos^2 of the nutation, signed
 *   (d |d| / |H|^2, d = H . e: the largest nutation angle); the settle time (the earliest t
 *   since which d^2 >= cos_tol^2 |H|^2 has held, NaN while outside); the largest |T - T0|; the
 *   extremes of |H|^2; the sign of w . e and its flips. Rows 7-14: T0, cos^2 min, settle, |T -
 *   T0| max, |H|^2 max, |H|^2 min, sign, flips (the caller sets them from the state at t = 0).
 *
 * par: MODEL_WHEEL (I1, I2, I3, h, h) (the motor power Omega IR e3 . w' = h w3'); MODEL_FUEL (I1,
 * I2, I3, J, Delta); MODEL_GG (I1, I2, I3, n); MODEL_REDUCE (I1, I2, I3, e1, e2, e3, cos_tol).
 * y: SoA, row j = state j of every run (ny x N). Returns the wall time of the parallel loop
 * (omp_get_wtime).
 */
#include <math.h>
#include <omp.h>

#define BLK 64
#define MODEL_WHEEL 0
#define MODEL_FUEL 1
#define MODEL_GG 2
#define MODEL_REDUCE 3

typedef struct { double I1, I2, I3, a, b, c1, c2, c3; } Par;

static inline __attribute__((always_inline)) void quat_rate(const double *x, double *d)
{
    const double a = 0.5 * x[4], b = 0.5 * x[5], c = 0.5 * x[6];
    d[0] = -x[1] * a - x[2] * b - x[3] * c;
    d[1] =  x[0] * a + x[2] * c - x[3] * b;
    d[2] =  x[0] * b + x[3] * a - x[1] * c;
    d[3] =  x[0] * c + x[1] * b - x[2] * a;
}

static inline __attribute__((always_inline)) void rhs_wheel(const double *x, double *d,
                                                            const Par *p)
{
    const double w1 = x[4], w2 = x[5], w3 = x[6], h = p->a;
    const double H1 = p->I1 * w1, H2 = p->I2 * w2, H3 = p->I3 * w3 + h;
    d[4] = (H2 * w3 - H3 * w2) / p->I1;
    d[5] = (H3 * w1 - H1 * w3) / p->I2;
    d[6] = (H1 * w2 - H2 * w1) / p->I3;
    d[7] = p->b * d[6];             /* b = h */
    quat_rate(x, d);
}

static inline __attribute__((always_inline)) void rhs_fuel(const double *x, double *d,
                                                           const Par *p)
{
    const double w1 = x[4], w2 = x[5], w3 = x[6], s1 = x[7], s2 = x[8], s3 = x[9];
    const double J = p->a, D = p->b;
    const double H1 = p->I1 * w1, H2 = p->I2 * w2, H3 = p->I3 * w3;
    const double a1 = (H2 * w3 - H3 * w2 + D * s1) / (p->I1 - J);
    const double a2 = (H3 * w1 - H1 * w3 + D * s2) / (p->I2 - J);
    const double a3 = (H1 * w2 - H2 * w1 + D * s3) / (p->I3 - J);
    const double k = D / J;
    d[4] = a1;
    d[5] = a2;
    d[6] = a3;
    d[7] = -k * s1 - a1 - (w2 * s3 - w3 * s2);
    d[8] = -k * s2 - a2 - (w3 * s1 - w1 * s3);
    d[9] = -k * s3 - a3 - (w1 * s2 - w2 * s1);
    d[10] = D * (s1 * s1 + s2 * s2 + s3 * s3);
    quat_rate(x, d);
}

static inline __attribute__((always_inline)) void rhs_gg(const double *x, double *d,
                                                         const Par *p, double an1, double an3)
{
    const double q0 = x[0], q1 = x[1], q2 = x[2], q3 = x[3], w1 = x[4], w2 = x[5], w3 = x[6];
    /* c = C_NB^T a, a = (an1, 0, an3) */
    const double c1 = (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * an1 + 2.0 * (q1 * q3 - q0 * q2) * an3;
    const double c2 = 2.0 * (q1 * q2 + q0 * q3) * an1 + 2.0 * (q2 * q3 + q0 * q1) * an3;
    const double c3 = 2.0 * (q1 * q3 + q0 * q2) * an1 + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * an3;
    const double g = 3.0 * p->a * p->a;
    const double M1 = g * (p->I3 - p->I2) * c2 * c3;
    const double M2 = g * (p->I1 - p->I3) * c3 * c1;
    const double M3 = g * (p->I2 - p->I1) * c1 * c2;
    d[4] = ((p->I2 - p->I3) * w2 * w3 + M1) / p->I1;
    d[5] = ((p->I3 - p->I1) * w3 * w1 + M2) / p->I2;
    d[6] = ((p->I1 - p->I2) * w1 * w2 + M3) / p->I3;
    d[7] = w1 * M1 + w2 * M2 + w3 * M3;
    quat_rate(x, d);
}

static inline __attribute__((always_inline)) void rhs_rigid(const double *x, double *d,
                                                            const Par *p)
{
    const double w1 = x[4], w2 = x[5], w3 = x[6];
    d[4] = p->c1 * w2 * w3;
    d[5] = p->c2 * w3 * w1;
    d[6] = p->c3 * w1 * w2;
    quat_rate(x, d);
}

/* one RK4 step of one lane; a[0..5] = the orbit direction (an1, an3) at t, t + h/2, t + h */
#define RK4_STEP(NY, RHS)                                                                   \
    do {                                                                                    \
        double k1[NY], k2[NY], k3[NY], k4[NY], t[NY];                                       \
        RHS(x, k1, a[0], a[1]);                                                             \
        for (int j = 0; j < NY; j++) t[j] = x[j] + hh * k1[j];                              \
        RHS(t, k2, a[2], a[3]);                                                             \
        for (int j = 0; j < NY; j++) t[j] = x[j] + hh * k2[j];                              \
        RHS(t, k3, a[2], a[3]);                                                             \
        for (int j = 0; j < NY; j++) t[j] = x[j] + h * k3[j];                               \
        RHS(t, k4, a[4], a[5]);                                                             \
        for (int j = 0; j < NY; j++) x[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);  \
    } while (0)

#define WHEEL(x, d, an1, an3) ((void)(an1), (void)(an3), rhs_wheel(x, d, &p))
#define FUEL(x, d, an1, an3) ((void)(an1), (void)(an3), rhs_fuel(x, d, &p))
#define GG(x, d, an1, an3) rhs_gg(x, d, &p, an1, an3)
#define RIGID(x, d, an1, an3) ((void)(an1), (void)(an3), rhs_rigid(x, d, &p))

/* the default reductions of one lane after its step (MODEL_REDUCE), at time tk */
#define REDUCE_LANE()                                                                       \
    do {                                                                                    \
        const double H1 = p.I1 * x[4], H2 = p.I2 * x[5], H3 = p.I3 * x[6];                  \
        const double T = 0.5 * (H1 * x[4] + H2 * x[5] + H3 * x[6]);                         \
        const double h2 = H1 * H1 + H2 * H2 + H3 * H3;                                      \
        const double dd = H1 * e1 + H2 * e2 + H3 * e3;                                      \
        const double c2 = dd * fabs(dd) / h2;                                               \
        s[8][i] = c2 < s[8][i] ? c2 : s[8][i];                                              \
        const double st = s[9][i] < tk ? s[9][i] : tk;     /* NaN: tk */                    \
        s[9][i] = dd * dd >= ct2 * h2 ? st : NAN;                                           \
        const double de = fabs(T - s[7][i]);                                                \
        s[10][i] = de > s[10][i] ? de : s[10][i];                                           \
        s[11][i] = h2 > s[11][i] ? h2 : s[11][i];                                           \
        s[12][i] = h2 < s[12][i] ? h2 : s[12][i];                                           \
        const double sw = x[4] * e1 + x[5] * e2 + x[6] * e3;                                \
        const double old = s[13][i];      /* -1, 0 (no sign yet) or 1 */                    \
        s[14][i] += sw * old < 0.0 ? 1.0 : 0.0;                                             \
        s[13][i] = sw > 0.0 ? 1.0 : (sw < 0.0 ? -1.0 : old);                                \
    } while (0)

#define BLOCK_LOOP(NY, RHS, NX, AFTER)                                                      \
    do {                                                                                    \
        double s[NY][BLK] __attribute__((aligned(64)));                                     \
        for (int j = 0; j < NY; j++)                                                        \
            for (int i = 0; i < BLK; i++) s[j][i] = y[j * n + start + i];                   \
        for (long k = 0; k < n_steps; k++) {                                                \
            const double tk = (k + 1) * h;                                                  \
            (void)tk;                                                                       \
            double a[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};                                   \
            if (model == MODEL_GG) {                                                        \
                const double t0 = k * h;                                                    \
                a[0] = -sin(nn * t0); a[1] = cos(nn * t0);                                  \
                a[2] = -sin(nn * (t0 + hh)); a[3] = cos(nn * (t0 + hh));                    \
                a[4] = -sin(nn * (t0 + h)); a[5] = cos(nn * (t0 + h));                      \
            }                                                                               \
            _Pragma("GCC ivdep")                                                            \
            for (int i = 0; i < BLK; i++) {                                                 \
                double x[NX];                                                               \
                for (int j = 0; j < NX; j++) x[j] = s[j][i];                                \
                RK4_STEP(NX, RHS);                                                          \
                for (int j = 0; j < NX; j++) s[j][i] = x[j];                                \
                AFTER;                                                                      \
            }                                                                               \
        }                                                                                   \
        for (int j = 0; j < NY; j++)                                                        \
            for (int i = 0; i < BLK; i++) y[j * n + start + i] = s[j][i];                   \
    } while (0)

double rk4_devices_soa(int model, long n, long n_steps, double h, double *y, const double *par,
                       int threads)
{
    if (threads > 0) omp_set_num_threads(threads);
    const Par p = {par[0], par[1], par[2], par[3], model == MODEL_GG ? 0.0 : par[4],
                   (par[1] - par[2]) / par[0], (par[2] - par[0]) / par[1],
                   (par[0] - par[1]) / par[2]};
    const double hh = 0.5 * h, h6 = h / 6.0, nn = model == MODEL_GG ? par[3] : 0.0;
    const double e1 = model == MODEL_REDUCE ? par[3] : 0.0, e2 = model == MODEL_REDUCE ? par[4] : 0.0;
    const double e3 = model == MODEL_REDUCE ? par[5] : 0.0;
    const double ct2 = model == MODEL_REDUCE ? par[6] * par[6] : 0.0;
    const long n_blocks = n / BLK;          /* n: a multiple of BLK (the caller's) */
    const double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long b = 0; b < n_blocks; b++) {
        const long start = b * BLK;
        if (model == MODEL_WHEEL) BLOCK_LOOP(8, WHEEL, 8, (void)0);
        else if (model == MODEL_FUEL) BLOCK_LOOP(11, FUEL, 11, (void)0);
        else if (model == MODEL_GG) BLOCK_LOOP(8, GG, 8, (void)0);
        else BLOCK_LOOP(15, RIGID, 7, REDUCE_LANE());
    }
    return omp_get_wtime() - t0;
}
