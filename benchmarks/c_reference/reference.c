/*
 * A plain C99 reference of diffobs' simulation, the yardstick the benchmarks express their
 * speed targets against (as ratios). It integrates the same nine states as the project's
 * kernel and logs the same 31-column rows, in diffobs.core.COLUMNS order:
 *
 *   plant, eqs. (3)-(4):  x' = cos(th) v,  y' = sin(th) v,  th' = w,
 *                         v' = u1 - fv1 v - fv2 tanh(alpha1 v),
 *                         w' = u2 - fw1 w - fw2 tanh(alpha2 w);
 *   observer, Proposition 1 (eqs. 6-12, 22), fed only z_m = z + n, th_m = th + n_th:
 *     v_hat = v_I + a3 z_m'phi(th_hat),  w_hat = w_I + a1 th_m,
 *     th_bar = th_hat - th_m,  r_bar = r_v - 1,  k_a = lambda5 + 1/2 + 2 a3 r_bar r_v,
 *     th_hat' = w_hat - k_a th_bar,
 *     v_I' = -a3 (phi_perp(th_hat)'z_m) th_hat' - a3 phi(th_hat)'phi(th_m) v_hat + u1 - F_v(v_hat),
 *     w_I' = -a1 w_hat + u2 - F_w(w_hat),
 *     r_v' = -(a3/4) r_bar + 2 a3 r_v th_bar^2   (0 without dynamic scaling),
 *     with the observer's own friction belief F_v(v) = ofv1 v [+ ofv2 tanh(oalpha1 v)] (the
 *     bracket only with the coulomb switch), F_w likewise;
 *   finite-difference baseline: low-pass states q' = w_c (m - q) of x_m, y_m, th_m in the
 *     v_I, w_I, th_hat slots, v_hat = phi(th_m)' w_c (z_m - q_z), w_hat = w_c (th_m - q_th),
 *     r_v held at 1;
 *   controllers: position-feedback u1 = -kx phi(th_m)'z_m, u2 = -kc th_m; output-feedback
 *     (eq. 30, fed v_hat, w_hat) and state-feedback (eq. 29, fed the true v, w):
 *     u1 = -p_v phi(th_m)'(z_m - z_d) - d_v v_c [+ ofv1 v_c + ofv2 tanh(oalpha1 v_c)],
 *     u2 = -p_w (th_m - th_d) - d_w w_c + K_I f(t) phi_perp(th_m)'(z_m - z_d)
 *          [+ ofw1 w_c + ofw2 tanh(oalpha2 w_c)],   f(t) = A sin(w_e t + phi),
 *     the brackets with friction compensation;
 *   classic RK4 with the noise row held over each step: step k uses row k / steps_per_draw.
 *
 * The formulation is the straightforward one: every right-hand-side evaluation calls libm's
 * cos and sin of th, th_hat and th_m and libm's tanh wherever a tanh appears. The one piece
 * of work shared is the evaluation at a log tick: the row and the first RK4 stage of the
 * step that follows come from one evaluation (the same values either way).
 *
 * Time is kept in whole nanoseconds: t_k = (k dt_ns) / 1e9. A tick logs its row before the
 * step that leaves it; the run stops at its last step, and stops early (returning fewer rows)
 * when a state entry leaves [-1e9, 1e9] or a logged value is not finite.
 */

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define DOBS_N_STATE 9
#define DOBS_N_COLUMNS 31
#define DOBS_DIVERGENCE_BOUND 1e9

/* dobs_params.ctrl_kind */
#define DOBS_POSITION_FEEDBACK 0
#define DOBS_OUTPUT_FEEDBACK 1
#define DOBS_STATE_FEEDBACK 2
/* dobs_params.obs_kind */
#define DOBS_IMMERSION_INVARIANCE 0
#define DOBS_FINITE_DIFFERENCE 1

/* The parameters of one run. Switches and kinds are int32 (0 = off); everything else SI. */
typedef struct {
    /* robot */
    double mass, inertia, wheel_r, half_axle;
    /* plant friction */
    double fv1, fv2, alpha1, fw1, fw2, alpha2;
    /* observer gains and switches */
    double a1, a3, lambda5;
    int32_t coulomb, scaling;
    /* the observer's friction belief (also the controller's friction compensation) */
    double ofv1, ofv2, oalpha1, ofw1, ofw2, oalpha2;
    /* controller */
    int32_t ctrl_kind, fric_comp;
    double kx, kc;
    double x_d, y_d, theta_d;
    double p_v, d_v, p_w, d_w, k_i;
    double exc_a, exc_w, exc_phi;
    /* observer kind; finite-difference cut-off w_c = 2 pi cutoff_hz [rad/s] */
    int32_t obs_kind;
    double w_c;
} dobs_params;

/* What a log row takes from an evaluation besides the state. */
typedef struct {
    double x_m, y_m, th_m, v_hat, w_hat, u1, u2;
} dobs_seen;

/* The state derivative ds at time t, state s, held noise row n; also fills *seen. */
static void evaluate(const dobs_params *p, double t, const double *s, const double *n,
                     double *ds, dobs_seen *seen)
{
    const double x = s[0], y = s[1], th = s[2], v = s[3], w = s[4];
    const double v_i = s[5], w_i = s[6], th_h = s[7], r_v = s[8];
    const int fd = p->obs_kind == DOBS_FINITE_DIFFERENCE;

    /* measurements */
    const double x_m = x + n[0];
    const double y_m = y + n[1];
    const double th_m = th + n[2];
    const double c_th = cos(th), s_th = sin(th);
    const double c_m = cos(th_m), s_m = sin(th_m);
    double c_h = 0.0, s_h = 0.0;

    /* estimates, eqs. (6), (11); or the finite-difference derivative */
    double v_hat, w_hat;
    if (fd) {
        const double dx_m = p->w_c * (x_m - v_i);
        const double dy_m = p->w_c * (y_m - w_i);
        v_hat = c_m * dx_m + s_m * dy_m;
        w_hat = p->w_c * (th_m - th_h);
    } else {
        c_h = cos(th_h);
        s_h = sin(th_h);
        v_hat = v_i + p->a3 * (x_m * c_h + y_m * s_h);
        w_hat = w_i + p->a1 * th_m;
    }

    /* controller */
    double u1, u2;
    if (p->ctrl_kind == DOBS_POSITION_FEEDBACK) {
        u1 = -p->kx * (c_m * x_m + s_m * y_m);
        u2 = -p->kc * th_m;
    } else {
        const double v_c = p->ctrl_kind == DOBS_STATE_FEEDBACK ? v : v_hat;
        const double w_c = p->ctrl_kind == DOBS_STATE_FEEDBACK ? w : w_hat;
        const double ex = x_m - p->x_d;
        const double ey = y_m - p->y_d;
        const double f_t = p->exc_a * sin(p->exc_w * t + p->exc_phi);
        u1 = -p->p_v * (c_m * ex + s_m * ey) - p->d_v * v_c;
        u2 = -p->p_w * (th_m - p->theta_d) - p->d_w * w_c + p->k_i * f_t * (-s_m * ex + c_m * ey);
        if (p->fric_comp) {
            u1 += p->ofv1 * v_c + p->ofv2 * tanh(p->oalpha1 * v_c);
            u2 += p->ofw1 * w_c + p->ofw2 * tanh(p->oalpha2 * w_c);
        }
    }

    /* plant, eqs. (3)-(4) */
    ds[0] = c_th * v;
    ds[1] = s_th * v;
    ds[2] = w;
    ds[3] = u1 - p->fv1 * v - p->fv2 * tanh(p->alpha1 * v);
    ds[4] = u2 - p->fw1 * w - p->fw2 * tanh(p->alpha2 * w);

    if (fd) {
        /* the low-pass of each measured signal; r_v held at 1 */
        ds[5] = p->w_c * (x_m - v_i);
        ds[6] = p->w_c * (y_m - w_i);
        ds[7] = p->w_c * (th_m - th_h);
        ds[8] = 0.0;
    } else {
        /* observer, eqs. (8)-(10), (12), (22); phi_perp = d phi / d theta */
        const double th_bar = th_h - th_m;
        const double r_bar = r_v - 1.0;
        const double k_a = p->lambda5 + 0.5 + 2.0 * p->a3 * r_bar * r_v;
        const double th_hat_dot = w_hat - k_a * th_bar;
        double f_v = p->ofv1 * v_hat;
        double f_w = p->ofw1 * w_hat;
        if (p->coulomb) {
            f_v += p->ofv2 * tanh(p->oalpha1 * v_hat);
            f_w += p->ofw2 * tanh(p->oalpha2 * w_hat);
        }
        const double phi_dot_phi_m = c_h * c_m + s_h * s_m;
        double dv_i = -p->a3 * (-s_h * x_m + c_h * y_m) * th_hat_dot - p->a3 * phi_dot_phi_m * v_hat;
        dv_i += u1 - f_v;
        ds[5] = dv_i;
        ds[6] = -p->a1 * w_hat + u2 - f_w;
        ds[7] = th_hat_dot;
        ds[8] = p->scaling ? -(p->a3 / 4.0) * r_bar + 2.0 * p->a3 * r_v * th_bar * th_bar : 0.0;
    }

    if (seen) {
        seen->x_m = x_m;
        seen->y_m = y_m;
        seen->th_m = th_m;
        seen->v_hat = v_hat;
        seen->w_hat = w_hat;
        seen->u1 = u1;
        seen->u2 = u2;
    }
}

/* Log row `row` (31 columns) at time t from the state s, noise row n and *seen there. */
static void write_row(const dobs_params *p, double t, const double *s, const double *n,
                      const dobs_seen *seen, double *row)
{
    const double v_bar = seen->v_hat - s[3];
    const double w_bar = seen->w_hat - s[4];
    const double th_bar = s[7] - s[2];
    const double r_bar = s[8] - 1.0;
    const double z_v = v_bar / s[8];
    /* tau = B^-1 M u with B = (1/r) [[1, 1], [2R, -2R]] (eq. 2) */
    const double half_m_u1 = 0.5 * p->mass * seen->u1;
    const double i_u2 = p->inertia * seen->u2 / (4.0 * p->half_axle);
    row[0] = t;
    row[1] = s[0];
    row[2] = s[1];
    row[3] = s[2];
    row[4] = s[3];
    row[5] = s[4];
    row[6] = seen->x_m;
    row[7] = seen->y_m;
    row[8] = seen->th_m;
    row[9] = n[0];
    row[10] = n[1];
    row[11] = n[2];
    row[12] = seen->v_hat;
    row[13] = seen->w_hat;
    row[14] = s[7];
    row[15] = s[8];
    row[16] = s[5];
    row[17] = s[6];
    row[18] = v_bar;
    row[19] = w_bar;
    row[20] = th_bar;
    row[21] = r_bar;
    row[22] = z_v;
    /* eq. (25), with the plant's alpha1, alpha2 */
    row[23] = 0.5 * (p->alpha2 * (w_bar * w_bar) + p->alpha1 * (z_v * z_v) + th_bar * th_bar
                     + r_bar * r_bar);
    row[24] = seen->u1;
    row[25] = seen->u2;
    row[26] = p->wheel_r * (half_m_u1 + i_u2);
    row[27] = p->wheel_r * (half_m_u1 - i_u2);
    row[28] = s[0] - p->x_d;
    row[29] = s[1] - p->y_d;
    row[30] = s[2] - p->theta_d;
}

/* One classic RK4 step of length dt from time t, in place, given its first stage k1. */
static void rk4_from(const dobs_params *p, double t, double dt, double *s, const double *k1,
                     const double *n)
{
    double k2[DOBS_N_STATE], k3[DOBS_N_STATE], k4[DOBS_N_STATE], a[DOBS_N_STATE];
    const double h = 0.5 * dt;
    int i;
    for (i = 0; i < DOBS_N_STATE; i++) a[i] = s[i] + h * k1[i];
    evaluate(p, t + h, a, n, k2, NULL);
    for (i = 0; i < DOBS_N_STATE; i++) a[i] = s[i] + h * k2[i];
    evaluate(p, t + h, a, n, k3, NULL);
    for (i = 0; i < DOBS_N_STATE; i++) a[i] = s[i] + dt * k3[i];
    evaluate(p, t + dt, a, n, k4, NULL);
    const double sixth = dt / 6.0;
    for (i = 0; i < DOBS_N_STATE; i++)
        s[i] = s[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static void rk4_step(const dobs_params *p, double t, double dt, double *s, const double *n)
{
    double k1[DOBS_N_STATE];
    evaluate(p, t, s, n, k1, NULL);
    rk4_from(p, t, dt, s, k1, n);
}

static int healthy(const double *s, const double *row)
{
    int i;
    for (i = 0; i < DOBS_N_STATE; i++)
        if (!(fabs(s[i]) <= DOBS_DIVERGENCE_BOUND)) return 0; /* also NaN */
    for (i = 0; i < DOBS_N_COLUMNS; i++)
        if (!isfinite(row[i])) return 0;
    return 1;
}

/*
 * Record n_ticks log rows into out (n_ticks x 31, row-major), integrating steps_per_tick
 * steps after each. k0 is the global step index of the first tick, last_step the run's final
 * step (no step past it). Step k holds noise row noise[k / steps_per_draw - j0] (rows of 3:
 * n_x, n_y, n_theta). s (9 states) is read and left holding the state reached. Returns the
 * rows recorded: fewer than n_ticks when the state diverged.
 */
int64_t dobs_run_ticks(const dobs_params *p, double *s, int64_t k0, int64_t n_ticks,
                       int64_t steps_per_tick, int64_t last_step, int64_t dt_ns,
                       const double *noise, int64_t steps_per_draw, int64_t j0, double *out)
{
    const double dt = (double)dt_ns / 1e9;
    double state[DOBS_N_STATE], k1[DOBS_N_STATE];
    dobs_seen seen;
    int64_t i;
    memcpy(state, s, sizeof state);
    for (i = 0; i < n_ticks; i++) {
        const int64_t k = k0 + i * steps_per_tick;
        const double *n = noise + 3 * (k / steps_per_draw - j0);
        const double t_k = (double)(k * dt_ns) / 1e9;
        double *row = out + DOBS_N_COLUMNS * i;
        int64_t step;
        evaluate(p, t_k, state, n, k1, &seen); /* the row and the first RK4 stage */
        write_row(p, t_k, state, n, &seen, row);
        if (!healthy(state, row)) {
            memcpy(s, state, sizeof state);
            return i;
        }
        if (k >= last_step) {
            memcpy(s, state, sizeof state);
            return i + 1;
        }
        rk4_from(p, t_k, dt, state, k1, n);
        for (step = k + 1; step < k + steps_per_tick; step++)
            rk4_step(p, (double)(step * dt_ns) / 1e9, dt, state,
                     noise + 3 * (step / steps_per_draw - j0));
    }
    memcpy(s, state, sizeof state);
    return n_ticks;
}

/* One trajectory of dobs_run_many. */
typedef struct {
    const dobs_params *params;
    double *state;         /* 9 states: s(0) in, the state reached out */
    const double *noise;   /* its draws, rows of 3; step k holds row k / steps_per_draw */
    int64_t steps_per_draw;
    int64_t n_ticks, steps_per_tick, last_step, dt_ns;
    double *out;           /* n_ticks x 31 rows, or NULL: rows go to the thread's buffer */
    int64_t done;          /* out: rows recorded (fewer than n_ticks: diverged) */
} dobs_job;

typedef struct {
    dobs_job *jobs;
    int64_t n_jobs, block_ticks;
    int64_t next; /* the next job to take, under lock */
    pthread_mutex_t lock;
} dobs_pool;

/* A job without its own output: blocks of block_ticks rows, each overwriting the last in
 * buffer (the reference computes no statistics: it integrates and logs what a Monte Carlo's
 * runs do, then drops the rows). */
static void run_job(dobs_job *job, double *buffer, int64_t block_ticks)
{
    if (job->out) {
        job->done = dobs_run_ticks(job->params, job->state, 0, job->n_ticks, job->steps_per_tick,
                                   job->last_step, job->dt_ns, job->noise, job->steps_per_draw,
                                   0, job->out);
        return;
    }
    job->done = 0;
    while (job->done < job->n_ticks) {
        int64_t n = job->n_ticks - job->done;
        if (n > block_ticks) n = block_ticks;
        const int64_t got = dobs_run_ticks(
            job->params, job->state, job->done * job->steps_per_tick, n, job->steps_per_tick,
            job->last_step, job->dt_ns, job->noise, job->steps_per_draw, 0, buffer);
        job->done += got;
        if (got < n) return;
    }
}

static void *worker(void *arg)
{
    dobs_pool *pool = (dobs_pool *)arg;
    double *buffer = malloc(sizeof(double) * DOBS_N_COLUMNS * (size_t)pool->block_ticks);
    if (!buffer) return NULL; /* its share falls to the other threads */
    for (;;) {
        int64_t i;
        pthread_mutex_lock(&pool->lock);
        i = pool->next++;
        pthread_mutex_unlock(&pool->lock);
        if (i >= pool->n_jobs) break;
        run_job(&pool->jobs[i], buffer, pool->block_ticks);
    }
    free(buffer);
    return NULL;
}

/*
 * Run n_jobs independent trajectories on `threads` threads, each thread taking the next job
 * from a shared counter. A job with out == NULL logs into its thread's reusable buffer of
 * block_ticks rows. Returns 0 when every job ran, else -1 (no thread could be started or
 * allocate its buffer; the jobs not run keep done = -1).
 */
int dobs_run_many(dobs_job *jobs, int64_t n_jobs, int threads, int64_t block_ticks)
{
    dobs_pool pool;
    pthread_t *ids;
    int started = 0, t;
    int64_t i;
    if (threads < 1) threads = 1;
    if (block_ticks < 1) block_ticks = 1;
    for (i = 0; i < n_jobs; i++) jobs[i].done = -1;
    pool.jobs = jobs;
    pool.n_jobs = n_jobs;
    pool.block_ticks = block_ticks;
    pool.next = 0;
    if (pthread_mutex_init(&pool.lock, NULL) != 0) return -1;
    ids = malloc(sizeof(pthread_t) * (size_t)threads);
    if (!ids) {
        pthread_mutex_destroy(&pool.lock);
        return -1;
    }
    for (t = 0; t < threads; t++) {
        if (pthread_create(&ids[t], NULL, worker, &pool) != 0) break;
        started++;
    }
    for (t = 0; t < started; t++) pthread_join(ids[t], NULL);
    free(ids);
    pthread_mutex_destroy(&pool.lock);
    for (i = 0; i < n_jobs; i++)
        if (jobs[i].done < 0) return -1;
    return 0;
}

/* sizeof(dobs_params), sizeof(dobs_job): the loader checks its layout against them. */
int64_t dobs_sizeof_params(void) { return (int64_t)sizeof(dobs_params); }
int64_t dobs_sizeof_job(void) { return (int64_t)sizeof(dobs_job); }
