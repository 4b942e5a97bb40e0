/**
 * @file
 * libnpgpe — Newton policy gradients with parameter exploration.
 *
 * A Gaussian search distribution N(theta | mu, Sigma), Sigma = diag(sigma^2),
 * over the d parameters of a (possibly deterministic) controller. The host
 * drives an ask/tell loop with its own environment:
 *
 *     npgpe_create(&h, NPGPE_NEWTON, d, mu0, sigma, batch, seed);
 *     for (;;) {
 *         for (size_t k = 0; k < batch; ++k) {
 *             npgpe_sample(h, theta, &id);            (ask)
 *             npgpe_report_return(h, id, R(theta));   (tell, any order)
 *         }
 *         npgpe_step(h);                              (update mu)
 *     }
 *
 * Conventions for every function below:
 *  - A function returning npgpe_status returns NPGPE_OK (0) on success and a
 *    negative code on failure. A failed call changes nothing: the handle, its
 *    pending samples and every output argument keep their previous contents.
 *  - Each handle keeps the message of its last failure, readable with
 *    npgpe_last_error(); a successful call clears it.
 *  - The library never prints, aborts, exits or lets an exception escape.
 *  - Distinct handles may be used from distinct threads at once; one handle
 *    must not be used from two threads without a lock.
 *
 * The header is C99 and C++; no Eigen, GSL or C++ type appears in it.
 */
#ifndef NPGPE_H
#define NPGPE_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) && defined(NPGPE_BUILDING)
#define NPGPE_API __declspec(dllexport)
#elif defined(__GNUC__)
#define NPGPE_API __attribute__((visibility("default")))
#else
#define NPGPE_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Version of this header. The library's own is npgpe_version(). */
#define NPGPE_VERSION_MAJOR 1
#define NPGPE_VERSION_MINOR 0
#define NPGPE_VERSION_PATCH 0

typedef struct npgpe npgpe; /**< opaque */

/** Enum values are part of the ABI: they are never renumbered. */
typedef enum { NPGPE_PGPE = 0, NPGPE_NATURAL = 1, NPGPE_NEWTON = 2 } npgpe_method;
typedef enum { NPGPE_BASELINE_NONE = 0, NPGPE_BASELINE_OPTIMAL = 1 } npgpe_baseline;
typedef enum {
    NPGPE_OK = 0,
    NPGPE_EINVAL = -1,      /**< an argument is out of its domain */
    NPGPE_ESTATE = -2,      /**< the call is not valid in the handle's current state */
    NPGPE_ENOMEM = -3,      /**< memory could not be allocated */
    NPGPE_ENUMERIC = -4,    /**< a non-finite value, or a degenerate estimate */
    NPGPE_EUNKNOWN_ID = -5, /**< a sample id that is not pending */
    NPGPE_ECORRUPT = -6,    /**< a checkpoint blob that is damaged or foreign */
    NPGPE_EINTERNAL = -99   /**< a defect in libnpgpe: please report it */
} npgpe_status;

/** How Newton PGPE estimates its gradient and Hessian. */
typedef enum {
    NPGPE_ESTIMATOR_SCORE = 0,     /**< Eq. (2) of the paper, with its baselines (default) */
    NPGPE_ESTIMATOR_REGRESSION = 1 /**< least-squares quadratic fit of the returns */
} npgpe_estimator;

/** How far Newton PGPE moves along its direction. */
typedef enum {
    NPGPE_STEP_UNIT = 0,        /**< the Newton step, step size 1 (default, the paper's) */
    NPGPE_STEP_LINE_SEARCH = 1, /**< Armijo backtracking / expansion on evaluated means */
    NPGPE_STEP_TRUST_REGION = 2 /**< ratio-tested, radius-limited step, for noisy returns */
} npgpe_step_control;

/** Bits of npgpe_get_step_flags, describing the last completed iteration. */
#define NPGPE_FLAG_HESSIAN_MODIFIED 1u /**< the Hessian estimate was not negative definite */
#define NPGPE_FLAG_SCORE_FALLBACK 2u   /**< the regression design was degenerate: Eq. (2) used instead */
#define NPGPE_FLAG_STEP_SHORTENED 4u   /**< less than the Newton step was taken */
#define NPGPE_FLAG_STEP_EXTENDED 8u    /**< more than the Newton step was taken */
#define NPGPE_FLAG_STEP_REJECTED 16u   /**< no step improved on the mean: it stayed */

/* ---- lifetime ----------------------------------------------------------- */

/**
 * Creates an optimizer over `dim` parameters.
 *  mean0:      dim finite doubles, the initial mean mu0.
 *  sigma:      dim finite doubles > 0, the standard deviations (Sigma = diag(sigma^2)).
 *  batch_size: returns consumed by one npgpe_step, >= 2. For NPGPE_NEWTON with
 *              double sampling (the default) half estimate the gradient and
 *              half the Hessian, so N samples per estimate means batch_size = 2N.
 *  seed:       seeds the handle's own generator (GSL mt19937, seeded with the
 *              32-bit fold (seed ^ (seed >> 32))); the same seed gives the same
 *              samples and trajectory on every platform.
 * Defaults: gradient and Hessian baselines optimal, double sampling on
 * (Newton), antithetic sampling off, step size 1e-3 (PGPE) or 1 (natural),
 * eigenvalue floor 1e-6, max pending = min(batch_size, 4096).
 * On success *out is a new handle to release with npgpe_destroy; on failure
 * *out is set to NULL (if out is not NULL). Returns NPGPE_EINVAL (bad
 * argument), NPGPE_ENOMEM.
 */
NPGPE_API npgpe_status npgpe_create(npgpe **out, npgpe_method method, size_t dim,
                                    const double *mean0, const double *sigma,
                                    size_t batch_size, uint64_t seed);

/** Releases a handle and everything it owns. NULL is a no-op. */
NPGPE_API void npgpe_destroy(npgpe *h);

/* ---- options: valid before the first sample of a batch, else NPGPE_ESTATE -- */

/** Step size alpha > 0, finite. PGPE and natural PGPE only (NPGPE_ESTATE for
 * Newton, whose step is 1). */
NPGPE_API npgpe_status npgpe_set_step_size(npgpe *h, double alpha);

/** Baseline of the gradient estimate. Default NPGPE_BASELINE_OPTIMAL:
 * b = sum R |g|^2 / sum |g|^2 with g = Sigma^-1 (theta - mu). Under antithetic
 * sampling the pair difference cancels any constant baseline, so it reads 0. */
NPGPE_API npgpe_status npgpe_set_gradient_baseline(npgpe *h, npgpe_baseline b);

/** Baseline of the Hessian estimate (Theorem IV.1 of the paper). Newton only.
 * Default NPGPE_BASELINE_OPTIMAL: b_H = sum R |vec G|^2 / sum |vec G|^2. */
NPGPE_API npgpe_status npgpe_set_hessian_baseline(npgpe *h, npgpe_baseline b);

/** Double sampling (Newton only, default on): the first half of a batch
 * estimates the gradient, the second half the Hessian, so the Newton direction
 * is built from independent estimates. Off: both from all samples. With
 * antithetic sampling on, each half needs at least one pair (batch_size >= 4). */
NPGPE_API npgpe_status npgpe_set_double_sampling(npgpe *h, int on);

/** Antithetic (mirrored) sampling, default off: samples come in pairs
 * mu + sigma.z, mu - sigma.z (consecutive asks). The gradient uses the pair
 * difference (R+ - R-)/2, the Hessian the pair mean (R+ + R-)/2, which removes
 * the odd terms that dominate their variance. Needs an even batch_size. */
NPGPE_API npgpe_status npgpe_set_antithetic(npgpe *h, int on);

/** Upper bound on samples asked and not yet fully told (a sample told under
 * antithetic sampling stays pending until its partner is told). Storage is
 * allocated here: max_pending * (dim + 3) doubles. 1 <= max_pending <= 2^24;
 * with antithetic sampling it must be even. Asking past it gives NPGPE_ESTATE. */
NPGPE_API npgpe_status npgpe_set_max_pending(npgpe *h, size_t max_pending);

/** Modified Newton step (Newton only): the symmetric Hessian estimate
 * H = V diag(lambda) V^T is replaced by V diag(-max(|lambda_i|, delta)) V^T with
 * delta = delta_rel * max_i |lambda_i|, so that the step is always an ascent
 * direction. 0 < delta_rel <= 1, default 1e-6. */
NPGPE_API npgpe_status npgpe_set_eigen_floor(npgpe *h, double delta_rel);

/**
 * Estimator of Newton PGPE (NPGPE_ESTATE for other methods). REGRESSION fits
 * R ~ c + b^T z + 1/2 z^T C z by least squares over the whole batch, z =
 * Sigma^-1/2 (theta - mu), and uses grad = Sigma^-1/2 b, H = Sigma^-1/2 C
 * Sigma^-1/2: exact on a quadratic J from p = (dim+1)(dim+2)/2 samples, and
 * far less noisy than Eq. (2) elsewhere. It needs batch_size >= p and
 * dim <= 30 (NPGPE_EINVAL otherwise; sensible up to dim ~ 20, where the Gram
 * matrix has 231^2 entries and each told return costs p^2/2 multiply-adds).
 * Double sampling does not apply to the fit (one fit uses the whole batch);
 * mirrored pairs enter it as two samples. If the batch's design is rank
 * deficient or its condition number exceeds 1e12 the step falls back to the
 * score estimator from the same samples and sets NPGPE_FLAG_SCORE_FALLBACK.
 * Allocates the O(p^2) accumulators here.
 */
NPGPE_API npgpe_status npgpe_set_estimator(npgpe *h, npgpe_estimator e);

/**
 * Step-length control of Newton PGPE (NPGPE_ESTATE for other methods). With
 * LINE_SEARCH or TRUST_REGION a step that has estimated the direction Delta
 * does not complete the iteration: it moves the handle to a phase that asks
 * for evaluations of candidate means mu + t Delta (npgpe_sample returns them
 * exactly, each npgpe_set_candidate_evaluations times; their returns are
 * averaged). The same loop serves every phase:
 *     while (npgpe_asks_left(h) > 0) { ask; evaluate; tell; }  npgpe_step(h);
 * LINE_SEARCH tries t = 1, then doubles t while f improves and satisfies
 * f(t) >= f(0) + 1e-4 t g^T Delta (up to t = 16), or halves it until that
 * holds (down to 1/64); no t that fails to improve on f(0) is accepted, so
 * on a deterministic objective the mean never gets worse. f(0) is the value
 * of the previous accepted mean (evaluated once at the start).
 * TRUST_REGION evaluates the current mean and the Newton step cut to a radius
 * (in |Delta ./ sigma|), accepts it if the observed increase is at least 0.1
 * of the quadratic model's, and adapts the radius (x1/4 below 0.25, x2 above
 * 0.75 at the boundary): meant for noisy returns.
 */
NPGPE_API npgpe_status npgpe_set_step_control(npgpe *h, npgpe_step_control c);

/** Returns averaged per candidate mean under LINE_SEARCH or TRUST_REGION,
 * 1 <= m <= 2^20, default 1. Newton only. */
NPGPE_API npgpe_status npgpe_set_candidate_evaluations(npgpe *h, size_t m);

/**
 * Adaptive exploration, default off, any method: after each iteration every
 * sigma_i is multiplied by clamp(L, 1/2, 2), L = |Delta mu ./ sigma| / sqrt(dim)
 * the length of the step just taken in units of sigma, and kept within
 * [1e-3, 1e3] times its initial value. Long steps (far from the optimum)
 * widen the search, short ones (near it) narrow it.
 */
NPGPE_API npgpe_status npgpe_set_sigma_adaptation(npgpe *h, int on);

/* ---- the ask/tell loop ------------------------------------------------- */

/** Asks the current phase still wants: what is left of the batch, or of a
 * line-search / trust-region evaluation. 0 for NULL. Once it is 0 and every
 * return is told, npgpe_step is due. */
NPGPE_API size_t npgpe_asks_left(const npgpe *h);

/**
 * Ask: draws theta ~ N(mu, Sigma), writes its dim doubles to theta and a
 * fresh id (never 0, never reused) to *id. NPGPE_ESTATE when the batch has
 * already been fully asked or max_pending samples are pending.
 */
NPGPE_API npgpe_status npgpe_sample(npgpe *h, double *theta, uint64_t *id);

/**
 * Tell: reports the return of sample `id`, in any order. NPGPE_EUNKNOWN_ID for
 * an id never issued, already told, or from an earlier batch; NPGPE_ENUMERIC
 * for a NaN or infinite return, after which the sample stays pending and may
 * still be told a finite value. Finite returns of any magnitude are accepted:
 * the running sums are rescaled by powers of two so that they cannot overflow.
 */
NPGPE_API npgpe_status npgpe_report_return(npgpe *h, uint64_t id, double ret);

/**
 * Batch ask: k samples at once, as k calls of npgpe_sample would draw them
 * (the same numbers, in order). Writes k * dim doubles to thetas (sample n at
 * thetas + n * dim) and k ids. All or nothing: NPGPE_ESTATE if fewer than k
 * samples remain in the batch or fewer than k pending slots are free, and
 * then nothing is drawn. k = 0 succeeds and does nothing.
 */
NPGPE_API npgpe_status npgpe_sample_batch(npgpe *h, size_t k, double *thetas, uint64_t *ids);

/**
 * Batch tell: the returns of k samples, in any order. All or nothing: every
 * id must be pending and appear once, and every return must be finite, else
 * the first offending element's status (NPGPE_EUNKNOWN_ID, NPGPE_ENUMERIC) is
 * returned and no return is taken.
 */
NPGPE_API npgpe_status npgpe_report_batch(npgpe *h, size_t k, const uint64_t *ids, const double *returns);

/**
 * Step: consumes the batch and moves mu. Needs all batch_size returns told
 * (NPGPE_ESTATE otherwise). Under step control (npgpe_set_step_control) a step
 * may instead move the handle to its next phase; see npgpe_asks_left.
 *  PGPE:    mu += alpha * grad
 *  natural: mu += alpha * F^-1 grad, F = Sigma^-1 the Fisher information in mu
 *  Newton:  mu -= H'^-1 grad, H' the modified (negative definite) Hessian.
 * NPGPE_ENUMERIC when the estimate is degenerate (a Hessian estimate that is
 * exactly zero, as when every return is identical) or the new mean would not
 * be finite; the batch is then kept (nothing changes) and may be dropped with
 * npgpe_discard_batch. A zero gradient with a zero Hessian is a valid step of
 * length zero.
 */
NPGPE_API npgpe_status npgpe_step(npgpe *h);

/** Drops the current batch: pending samples, told returns and running sums.
 * mu and the iteration count are unchanged; the generator is not rewound. In
 * a line-search or trust-region phase it abandons the search: the iteration
 * starts again from a new batch. Always succeeds on a valid handle. */
NPGPE_API npgpe_status npgpe_discard_batch(npgpe *h);

/* ---- getters ------------------------------------------------------------ */

NPGPE_API npgpe_status npgpe_get_mean(const npgpe *h, double *mean);   /**< dim doubles */
NPGPE_API npgpe_status npgpe_get_sigma(const npgpe *h, double *sigma); /**< dim doubles */
/** Last step's gradient estimate (dim doubles); zeros before the first step. */
NPGPE_API npgpe_status npgpe_get_gradient(const npgpe *h, double *g);
/** Last step's raw Hessian estimate, before modification, dim*dim row-major;
 * zeros before the first step. Newton only (NPGPE_ESTATE otherwise). */
NPGPE_API npgpe_status npgpe_get_hessian(const npgpe *h, double *H);
/** Baselines used by the last step (0 before the first step, and for a
 * baseline set to NONE). b_hess is 0 for methods without a Hessian. Either
 * pointer may be NULL. */
NPGPE_API npgpe_status npgpe_get_baselines(const npgpe *h, double *b_grad, double *b_hess);
/** Whether the last Newton step had to modify the Hessian estimate (1) or used
 * it as estimated (0). 0 for other methods and before the first step. */
NPGPE_API npgpe_status npgpe_get_hessian_modified(const npgpe *h, int *modified);

/** NPGPE_FLAG_* bits of the last completed iteration (0 before the first). */
NPGPE_API npgpe_status npgpe_get_step_flags(const npgpe *h, unsigned *flags);
/** The multiple t of the estimated step that the last iteration took: 1 under
 * NPGPE_STEP_UNIT, the accepted t (0 if rejected) under step control. */
NPGPE_API npgpe_status npgpe_get_step_length(const npgpe *h, double *t);

/** Iterations completed (mu updates, including rejected line searches); 0 for NULL. */
NPGPE_API size_t npgpe_iteration(const npgpe *h);
/** Parameter dimension; 0 for NULL. */
NPGPE_API size_t npgpe_dim(const npgpe *h);
/** Returns per step; 0 for NULL. */
NPGPE_API size_t npgpe_batch_size(const npgpe *h);
/** Samples asked and not yet fully told; 0 for NULL. */
NPGPE_API size_t npgpe_pending(const npgpe *h);

/* ---- checkpoint ----------------------------------------------------------- */

/**
 * Saves the handle's whole state, so that a handle loaded from it (in this or
 * another process, on any platform) continues bit-identically: the same ids,
 * the same theta sequence and the same mu trajectory as this one. The blob
 * holds the method, the options, mu, sigma, the batch size, max_pending, the
 * pending samples (ids, perturbations, returns told of unfinished antithetic
 * pairs), the running sums, the iteration and asked/told counts, the last
 * step's estimates and the generator state. It may be taken at any point,
 * mid-batch with samples pending included. It is versioned, little-endian
 * whatever the host, and ends with a CRC-32 of its bytes.
 *  buf == NULL: only reports the size in *needed (needed must not be NULL).
 *  Otherwise writes the blob to buf if cap is large enough; *needed (if not
 *  NULL) receives its size in both cases, and is the one output written by a
 *  failed call: NPGPE_EINVAL when cap is too small, buf left untouched.
 * The size depends on dim, on the method (Newton adds 3 dim^2 doubles) and on
 * the samples pending; ask again after the state changes. Allocates nothing:
 * safe inside the ask/tell loop. Returns NPGPE_OK, NPGPE_EINVAL.
 */
NPGPE_API npgpe_status npgpe_save(const npgpe *h, void *buf, size_t cap, size_t *needed);

/**
 * Creates a handle from a blob written by npgpe_save. On success *out is a
 * new handle to release with npgpe_destroy; on failure *out is set to NULL
 * (if out is not NULL) and nothing is allocated.
 * Returns NPGPE_ECORRUPT for a blob that is truncated or extended, damaged
 * (checksum), of an unknown format version, foreign (no magic), or whose
 * fields are individually valid but inconsistent with each other (a state no
 * sequence of calls produces); NPGPE_EINVAL for a NULL out or buf;
 * NPGPE_ENOMEM. A load failure has no handle to carry its message:
 * npgpe_validate_checkpoint gives it.
 */
NPGPE_API npgpe_status npgpe_load(npgpe **out, const void *buf, size_t len);

/**
 * Checks a blob exactly as npgpe_load does, without keeping a handle, and
 * writes the reason of a failure ("" for a valid blob) to msg, truncated to
 * msg_cap bytes with its terminating NUL (msg may be NULL, msg_cap 0).
 * Returns what npgpe_load would.
 */
NPGPE_API npgpe_status npgpe_validate_checkpoint(const void *buf, size_t len, char *msg,
                                                 size_t msg_cap);

/* ---- errors and version -------------------------------------------------- */

/** A static English description of a status; never NULL ("unknown status" for
 * values outside the enum). */
NPGPE_API const char *npgpe_status_string(npgpe_status s);
/** The message of the handle's last failure, "" after a success, a fixed text
 * for NULL; never NULL. Valid until the next call on the handle. */
NPGPE_API const char *npgpe_last_error(const npgpe *h);
/** "MAJOR.MINOR.PATCH" of the linked library. */
NPGPE_API const char *npgpe_version_string(void);
/** Version of the linked library; any pointer may be NULL. Compare with the
 * NPGPE_VERSION_* macros to detect a header/library mismatch. */
NPGPE_API void npgpe_version(int *major, int *minor, int *patch);

/* ---- theory -------------------------------------------------------------- */

/**
 * Theorem IV.4 of the paper: the number of samples for which the Hessian
 * estimate with the optimal baseline is eps-accurate with probability 1-delta,
 *   N = (1-gamma^T)^2 / (eps^2 delta (1-gamma)^2) (r_max^2 - r_min^2)
 *       * sum_{i<=j} 1 / (sigma_i^2 sigma_j^2),
 * with r_min, r_max bounds of the immediate reward (0 < r_min < r_max,
 * Assumption IV.1). gamma in [0, 1] (gamma = 1 uses (1-gamma^T)/(1-gamma) = T),
 * horizon >= 1, eps > 0, delta in (0, 1), sigma dim positive doubles.
 * Returns the (real-valued) N, or NaN when an argument is outside its domain.
 */
NPGPE_API double npgpe_hessian_sample_bound(size_t dim, const double *sigma, double gamma,
                                            size_t horizon, double r_min, double r_max,
                                            double eps, double delta);

#ifdef __cplusplus
}
#endif

#include "npgpe_models.h"

#endif /**< NPGPE_H */
