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
 * libnpgpe MAXIMIZES: the return R(theta) the host reports is a reward, and
 * the mean moves towards larger returns. To minimize a cost C(theta), report
 * R = -C(theta) (the Python and Julia bindings take a `minimize` flag that
 * does this for you).
 *
 * A loop with stop criteria, or the whole loop in one call (see
 * npgpe_should_stop and npgpe_optimize):
 *
 *     npgpe_set_max_evaluations(h, 10000);
 *     while (npgpe_should_stop(h) == NPGPE_STOP_NONE) {
 *         if (npgpe_asks_left(h) > 0) {
 *             npgpe_sample(h, theta, &id);
 *             npgpe_report_return(h, id, R(theta));
 *         } else if (npgpe_step(h) != NPGPE_OK) {
 *             break;                                  (npgpe_last_error(h) says why)
 *         }
 *     }
 *     npgpe_get_best(h, best_theta, &best_return);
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

/** What guards the Newton step against the noise of its estimates. */
typedef enum {
    NPGPE_SAFEGUARD_NOISE = 0, /**< statistical: curvatures floored at their noise, steps bounded (default) */
    NPGPE_SAFEGUARD_PAPER = 1  /**< the paper's modified Newton step: eigenvalue floor only */
} npgpe_safeguard;

/** Bits of npgpe_get_step_flags, describing the last completed iteration. */
#define NPGPE_FLAG_HESSIAN_MODIFIED 1u /**< the Hessian estimate was not negative definite */
#define NPGPE_FLAG_SCORE_FALLBACK 2u   /**< the regression design was degenerate: Eq. (2) used instead */
#define NPGPE_FLAG_STEP_SHORTENED 4u   /**< less than the Newton step was taken */
#define NPGPE_FLAG_STEP_EXTENDED 8u    /**< more than the Newton step was taken */
#define NPGPE_FLAG_STEP_REJECTED 16u   /**< no step improved on the mean: it stayed (unless NPGPE_FLAG_MOVED_TO_BEST) */
#define NPGPE_FLAG_NOISE_LIMITED 32u   /**< the noise of the estimates limited the step */
#define NPGPE_FLAG_NO_INFORMATION 64u  /**< the batch carried no information: the mean stayed on purpose */
#define NPGPE_FLAG_MOVED_TO_BEST 128u  /**< after a stall restart, the mean moved to the best sample told (npgpe_set_sigma_adaptation) */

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
 * argument), NPGPE_ENOMEM. npgpe_validate_create tells why it refused.
 */
NPGPE_API npgpe_status npgpe_create(npgpe **out, npgpe_method method, size_t dim,
                                    const double *mean0, const double *sigma,
                                    size_t batch_size, uint64_t seed);

/**
 * Creates a Newton PGPE handle with the library's recommended configuration
 * and a batch size it chooses; drive it with the ordinary loop
 *     while (npgpe_asks_left(h) > 0) { ask; evaluate; tell; }  npgpe_step(h);
 * It sets: the regression estimator (NPGPE_ESTIMATOR_REGRESSION) fitted on
 * the samples of a ring of 6 (dim+1)(dim+2)/2 past evaluations
 * (npgpe_set_sample_reuse), antithetic sampling without double sampling (the
 * fit takes the batch whole), NPGPE_STEP_LINE_SEARCH with adaptive
 * candidate evaluations (npgpe_set_adaptive_sampling) and sigma adaptation
 * (npgpe_set_sigma_adaptation), bounded below by the noise and restarted
 * wide where a search of exact returns has stalled, max_pending 128
 * (a whole phase may be asked at once), and NPGPE_STOP_NO_PROGRESS after 100
 * iterations without a new best (npgpe_set_no_progress_iterations; 20 in
 * other handles), which leaves the restarted search its stages. The batch
 * is the smallest even number >= max(dim + 1, 4): each step asks for about
 * dim new returns, or one sample once repeated evaluations have shown the
 * returns exact (see npgpe_set_adaptive_sampling); a step that finds too
 * few samples near the mean to determine the model asks for another batch
 * without completing an iteration (npgpe_iteration does not advance).
 * Prefer it for black-box objectives, deterministic or noisy, up to dim ~ 20.
 * Prefer the paper's method (npgpe_create with NPGPE_NEWTON and its
 * defaults) to reproduce the paper, for dim > 30 (where the fit's
 * (dim+1)(dim+2)/2 coefficients are out of reach), or when every batch must
 * be an independent sample of the current distribution (the statistics of
 * Eq. (2) and Theorem IV.4 assume it; reused samples are not).
 *  dim:   1 <= dim <= 30.
 *  mean0, sigma, seed: as for npgpe_create (sigma is the initial step).
 * The options may still be changed with the setters before the first sample.
 * On success *out is a new handle to release with npgpe_destroy; on failure
 * *out is set to NULL (if out is not NULL) and nothing is allocated. Returns
 * NPGPE_EINVAL (bad argument, dim > 30), NPGPE_ENOMEM.
 */
NPGPE_API npgpe_status npgpe_create_recommended(npgpe **out, size_t dim, const double *mean0,
                                                const double *sigma, uint64_t seed);

/**
 * Checks the arguments of npgpe_create_recommended exactly as it does,
 * without creating a handle, and writes the reason of a refusal ("" when it
 * would succeed) to msg, truncated to msg_cap bytes with its NUL (msg may be
 * NULL, msg_cap 0). Returns what npgpe_create_recommended would (NPGPE_OK or
 * NPGPE_EINVAL; never NPGPE_ENOMEM).
 */
NPGPE_API npgpe_status npgpe_validate_create_recommended(size_t dim, const double *mean0,
                                                         const double *sigma, uint64_t seed,
                                                         char *msg, size_t msg_cap);

/** Releases a handle and everything it owns. NULL is a no-op. */
NPGPE_API void npgpe_destroy(npgpe *h);

/* ---- options: valid before the first sample of a batch, else NPGPE_ESTATE -- */

/**
 * The options, one number each (part of the ABI: never renumbered). Every
 * option can be set and read as a double with npgpe_set_option and
 * npgpe_get_option, and described with npgpe_option_info; the typed setters
 * below set the same options. A flag is 0 or 1, an enumeration its value.
 * docs/options.md lists them with their ranges and defaults.
 */
typedef enum {
    NPGPE_OPTION_STEP_SIZE = 0,              /**< npgpe_set_step_size; default 1e-3 (PGPE), 1 (natural) */
    NPGPE_OPTION_GRADIENT_BASELINE = 1,      /**< npgpe_set_gradient_baseline; default NPGPE_BASELINE_OPTIMAL */
    NPGPE_OPTION_HESSIAN_BASELINE = 2,       /**< npgpe_set_hessian_baseline; default NPGPE_BASELINE_OPTIMAL */
    NPGPE_OPTION_DOUBLE_SAMPLING = 3,        /**< npgpe_set_double_sampling; default 1 */
    NPGPE_OPTION_ANTITHETIC = 4,             /**< npgpe_set_antithetic; default 0 */
    NPGPE_OPTION_MAX_PENDING = 5,            /**< npgpe_set_max_pending; default min(batch_size, 4096) */
    NPGPE_OPTION_EIGEN_FLOOR = 6,            /**< npgpe_set_eigen_floor; default 1e-6 */
    NPGPE_OPTION_ESTIMATOR = 7,              /**< npgpe_set_estimator; default NPGPE_ESTIMATOR_SCORE */
    NPGPE_OPTION_STEP_CONTROL = 8,           /**< npgpe_set_step_control; default NPGPE_STEP_UNIT */
    NPGPE_OPTION_SIGMA_ADAPTATION = 9,       /**< npgpe_set_sigma_adaptation; default 0 */
    NPGPE_OPTION_CANDIDATE_EVALUATIONS = 10, /**< npgpe_set_candidate_evaluations; default 1 */
    NPGPE_OPTION_SAFEGUARD = 11,             /**< npgpe_set_safeguard; default NPGPE_SAFEGUARD_NOISE */
    NPGPE_OPTION_BASELINE_SPLIT = 12,        /**< npgpe_set_baseline_split; default 1 */
    NPGPE_OPTION_SAMPLE_REUSE = 13,          /**< npgpe_set_sample_reuse; default 0 */
    NPGPE_OPTION_ADAPTIVE_SAMPLING = 14,     /**< npgpe_set_adaptive_sampling; default 0 */
    NPGPE_OPTION_STEP_WORK = 15,             /**< npgpe_set_step_work; default 0 */
    NPGPE_OPTION_SIGMA_SHAPE = 16            /**< npgpe_set_sigma_shape; default 0 */
} npgpe_option;

/**
 * Sets option `o` to `value`, exactly as its typed setter does (a flag takes
 * 0 or 1, an enumeration or a count an integral value).
 * Returns NPGPE_OK; NPGPE_EINVAL for a NULL handle, an unknown option or a
 * value outside its range (npgpe_option_info) or refused by the setter's
 * rules; NPGPE_ESTATE for an option that does not apply to the handle's
 * method, or after the first sample of a batch; NPGPE_ENOMEM. On failure
 * nothing changes. A setter checks its value against the method, dim and
 * batch_size only; the rules that tie two options together (stated at their
 * setters) are checked when the batch starts, by its first npgpe_sample or
 * npgpe_sample_batch, so that the setters may be called in any order.
 */
NPGPE_API npgpe_status npgpe_set_option(npgpe *h, npgpe_option o, double value);

/**
 * Writes the current value of option `o` to *value (a flag 0 or 1, an
 * enumeration its value). An option that does not apply to the handle's
 * method reads its default. Returns NPGPE_OK; NPGPE_EINVAL for a NULL
 * handle or value, or an unknown option, writing nothing.
 */
NPGPE_API npgpe_status npgpe_get_option(const npgpe *h, npgpe_option o, double *value);

/**
 * Describes option `o` for handles of method `m`, without a handle: its name
 * (the lower-case enumerator after NPGPE_OPTION_, a static string), the
 * closed range [*lower, *upper] its values must lie in (an open bound is
 * given as the nearest double inside it; ranges that depend on dim or
 * batch_size are stated by the typed setter), its default for method m
 * (max_pending: 4096, the default for batch_size >= 4096), and whether it
 * applies to m (*applies 1, else 0: its setter gives NPGPE_ESTATE). Any
 * output may be NULL. Returns NPGPE_OK; NPGPE_EINVAL for an unknown option
 * or method, writing nothing.
 */
NPGPE_API npgpe_status npgpe_option_info(npgpe_option o, npgpe_method m, const char **name, double *lower,
                                         double *upper, double *default_value, int *applies);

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
 * antithetic sampling on, each half needs at least one pair (batch_size >= 4;
 * checked when the batch starts). */
NPGPE_API npgpe_status npgpe_set_double_sampling(npgpe *h, int on);

/** Antithetic (mirrored) sampling, default off: samples come in pairs
 * mu + sigma.z, mu - sigma.z (consecutive asks). The gradient uses the pair
 * difference (R+ - R-)/2, the Hessian the pair mean (R+ + R-)/2, which removes
 * the odd terms that dominate their variance. Needs an even batch_size
 * (NPGPE_EINVAL here) and an even max_pending (checked when the batch starts). */
NPGPE_API npgpe_status npgpe_set_antithetic(npgpe *h, int on);

/** Upper bound on samples asked and not yet fully told (a sample told under
 * antithetic sampling stays pending until its partner is told). Storage is
 * allocated here: max_pending * (dim + 3) doubles. 1 <= max_pending <= 2^24;
 * with antithetic sampling it must be even (checked when the batch starts).
 * Asking past it gives NPGPE_ESTATE. */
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
 * far less noisy than Eq. (2) elsewhere. It needs dim <= 30 (NPGPE_EINVAL
 * here; sensible up to dim ~ 20, where the Gram matrix has 231^2 entries and
 * each told return costs p^2/2 multiply-adds) and batch_size >= p or sample
 * reuse (npgpe_set_sample_reuse; checked when the batch starts).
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
 * f(t) >= f(0) + 1e-4 t g^T Delta (up to t = 16), or shortens it until that
 * holds (down to 1/64): by half, or, once repeated candidate evaluations
 * have shown the returns exact (npgpe_set_adaptive_sampling), to the peak
 * of the parabola through f(0), the slope g^T Delta and f(t), within
 * [t/10, t/2]; with sample reuse (npgpe_set_sample_reuse) it then rejects
 * the step once that shortened t fails too, and the next fit takes the
 * candidates from the ring. No t that fails to improve on f(0) is
 * accepted, so on a deterministic objective the mean never gets worse.
 * f(0) is the value of the previous accepted mean (evaluated once at the
 * start).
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
 * [1e-3, 1] times its initial value: long steps never widen it beyond the
 * initial sigma, where it would reach regions (unstable gains) the host did
 * not ask to explore (shaping, npgpe_set_sigma_shape, may widen a single
 * sigma_i beyond it while narrowing others). Short steps (near the optimum)
 * narrow the search, long ones widen it again. Under the regression estimator sigma_i also stays above
 * its noise floor min(sqrt(c s / max(|H_ii| - 2 SE(H_ii), 0)), sigma0_i), s the
 * noise estimate (npgpe_get_noise_estimate), H the last fit's Hessian and SE
 * its standard error from the residuals: below it the curvature signal
 * 1/2 |H_ii| sigma_i^2 of a sample drowns in the noise s (c = 2), or under
 * antithetic sampling the signal |H_ii| sigma_i^2 of a pair's sum
 * R(mu + sigma z) + R(mu - sigma z) in that sum's noise sqrt(2) s
 * (c = sqrt(2)). Taking |H_ii| at the low end of its confidence interval
 * keeps a noisy fit that overstates the curvature from lowering the floor.
 * Under every estimator sigma_i narrows
 * at most to the width at which its curvature estimate would still clear
 * twice its standard error (npgpe_get_hessian_stderr), taking that error to
 * grow as sigma_i^-2, and widens back towards sigma0 when it does not: far
 * from the optimum short steps come from noisy estimates, not from being
 * close, and narrowing would make the next estimates noisier. A step the
 * noise limited (NPGPE_FLAG_NOISE_LIMITED) leaves sigma as it is: it is
 * short for want of signal, and narrowing sigma would make the next
 * estimates noisier. Under the regression estimator with sample reuse
 * (npgpe_set_sample_reuse) and a positive noise estimate, a batch without
 * information (NPGPE_FLAG_NO_INFORMATION) doubles sigma instead, up to 10
 * times its initial value: the signal it lacked grows with sigma, the noise
 * does not; the next step that adapts sigma brings it back within its
 * initial value. (A handle loaded from a checkpoint of format version 5 or
 * before narrows sigma after such a batch, as the library that saved it
 * did.) Under sample reuse, once repeated evaluations have shown the
 * returns exact, a local search that has stalled restarts wide: when a
 * rejected step (NPGPE_FLAG_STEP_REJECTED) finds every sigma_i at its lower
 * bound, 1e-3 sigma0_i, and the best return (npgpe_get_best) has not
 * improved for 5 iterations, sigma is set back to sigma0, once per run;
 * from then on rejected steps leave sigma as it is, where they halved it,
 * long steps may widen it up to 100 sigma0_i, and accepted steps narrow it
 * as before. The restarted search goes in stages: a stage ends at a
 * rejected step once 20 iterations have passed since it began and 20
 * without a new best. Once a stage has found a new best, each stage that
 * ends begins the next at 4 times its sigma (4, 16, 64, then 100 sigma0_i);
 * until then a stage that found none halves sigma. After the restart, while
 * sigma adaptation stays on, a search that ends with a return told above the
 * mean's, at a sample or a candidate, moves the mean to that sample's theta
 * (npgpe_get_best; NPGPE_FLAG_MOVED_TO_BEST). A rough objective then goes
 * on descending from the optimum the narrowing had settled in
 * (docs/beyond-the-paper.md, "The quadrotor", "The stages of a restarted
 * search" and "The mean moved to the best sample"); the mean never moves to
 * a worse return, so at a smooth optimum the restart spends evaluations, not
 * the point found. The stages need more than the 20 iterations without a
 * new best at which NPGPE_STOP_NO_PROGRESS stops by default
 * (npgpe_set_no_progress_iterations); npgpe_create_recommended's patience of
 * 100 leaves them a pass from sigma0 to the widest stage.
 * (A handle loaded from a checkpoint of format version 8 or before does not
 * restart; of version 9 or 10, its restarted search has no stages; of
 * version 11, it does not move the mean to the best sample.)
 */
NPGPE_API npgpe_status npgpe_set_sigma_adaptation(npgpe *h, int on);

/**
 * Sigma shaped by the Hessian, default off, Newton only (NPGPE_ESTATE for
 * other methods); it acts where sigma adaptation does (npgpe_set_sigma_adaptation
 * on, and a step whose estimate has a Hessian). After each such step every
 * sigma_i whose curvature estimate clears twice its standard error,
 * |H_ii| > 2 SE(H_ii), is multiplied by clamp((g / (|H_ii| sigma_i^2))^(1/4),
 * 1/2, 2), g the geometric mean of |H_jj| sigma_j^2 over those coordinates
 * (nothing changes with fewer than two): sigma moves half way, in log,
 * towards the shape sigma_i proportional to |H_ii|^(-1/2), the diagonal of
 * (-H)^(-1) up to scale, at which every coordinate's curvature signal
 * 1/2 |H_ii| sigma_i^2 is the same. Use it when one initial sigma serves
 * parameters of different scales: the flat ones then get a curvature signal,
 * the steep ones a model that fits. It changes the ratios of sigma alone,
 * never its overall width: the geometric mean of sigma_i / sigma0_i stays at
 * most 1 (sigma scaled down to it), and each sigma_i within [its lower
 * bounds of npgpe_set_sigma_adaptation, 100 sigma0_i], so that sigma never
 * diverges; a single sigma_i may widen beyond its initial value. Measured
 * (docs/beyond-the-paper.md, "Sigma shaped by the Hessian"): on the
 * recommended handle it lowers the error on about as many rows of the peer
 * benchmark as it raises it on, and wins no more rows against CMA-ES and
 * BOBYQA, so npgpe_create_recommended leaves it off;
 * with the score estimator under noise it follows the noise of the
 * diagonal's estimates (the noisy 2x2 LQR converged in 4 of 20 runs against
 * 16 without). Checkpoints of format version 7 store it; older ones load
 * with it off.
 */
NPGPE_API npgpe_status npgpe_set_sigma_shape(npgpe *h, int on);

/**
 * Safeguard of the Newton step (Newton only; NPGPE_ESTATE for other methods).
 *
 * NPGPE_SAFEGUARD_NOISE (default) makes the step trust its estimates only as
 * far as their standard errors (npgpe_get_gradient_stderr,
 * npgpe_get_hessian_stderr) allow:
 *  - every eigenvalue lambda_i of the Hessian estimate is replaced by
 *    -max(|lambda_i|, delta_rel max|lambda|, k s_i), s_i its standard error
 *    (propagated from the entries' to first order) and k the two-sided
 *    quantile of Student's t with the estimate's degrees of freedom (n - 1
 *    for the score estimator, n - p for the regression fit) at the Sidak
 *    level 1 - 0.95^(1/dim), rounded to 24 bits (1.98 for one curvature from
 *    100 samples, 2.64 for six):
 *    a curvature of the wrong sign, or of the right sign but within its
 *    noise, no longer makes a step of 1/|lambda_i|;
 *  - the step is cut to |Delta ./ sigma| <= 20 sqrt(dim), a region the
 *    samples, drawn within a few sigma of mu, describe;
 *  - a batch whose gradient does not clear its noise,
 *    sum_i (g_i / se_i)^2 <= dim (the expected value for a zero gradient),
 *    or whose returns are all equal, leaves mu where it is.
 * Either limit sets NPGPE_FLAG_NOISE_LIMITED; a batch without information
 * sets NPGPE_FLAG_NO_INFORMATION and step length 0. With fewer than two
 * samples behind an estimate its noise is unknown and only the radius applies;
 * the same holds for returns whose deviations within a batch are below about
 * 2^-450 in magnitude, whose squares underflow (their errors read 0).
 * NPGPE_SAFEGUARD_PAPER is the modified Newton step of the paper as
 * npgpe_set_eigen_floor describes, with no statistical limit.
 * Returns NPGPE_EINVAL for an unknown value.
 */
NPGPE_API npgpe_status npgpe_set_safeguard(npgpe *h, npgpe_safeguard s);

/**
 * Split baselines (Newton with double sampling; default on): the gradient's
 * optimal baseline is estimated from the Hessian half of the batch and the
 * Hessian's from the gradient half, so that each baseline is independent of
 * the samples it corrects and both estimates are unbiased. Off: each from its
 * own samples, as the paper's estimator, which shrinks the estimates by
 * O(1/N) (about x0.97 for the gradient and x0.93 for the Hessian at N = 100
 * on the paper's LQR). Without double sampling, and for PGPE and natural
 * PGPE, baselines always come from the estimate's own samples. NPGPE_ESTATE
 * for other methods.
 */
NPGPE_API npgpe_status npgpe_set_baseline_split(npgpe *h, int on);
/* ---- sample reuse and noise -------------------------------------------- */

/**
 * Sample reuse for the regression estimator (Newton only; valid before the
 * first sample of a batch, else NPGPE_ESTATE). Every point evaluated from
 * now on, batch samples and candidate means alike, is kept in a ring of the
 * last m (a candidate evaluated k times once, with the mean of its k
 * returns, once all k are told); each step fits the quadratic model to the
 * samples of the ring that lie within 2 sqrt(dim) + 1 of the mean in units
 * of sigma, |(theta - mu) ./ sigma| (the interpolation-set rule of BOBYQA in
 * the metric of the search distribution), instead of the batch alone; once
 * repeated candidate evaluations have shown the returns exact, it takes at
 * least the 3 dim + 2 samples nearest to the mean, out to twice that radius
 * (exact returns need no new samples near the mean to stay exact). A mean
 * of k returns weighs (s^2 + e^2) / (s^2 / k + e^2) samples in that fit,
 * s the noise the repeats measured and e^2 the residual variance beyond it
 * (the model's misfit), so 1 while the returns are exact. The batch
 * may then be smaller than the (dim+1)(dim+2)/2 coefficients: a step whose
 * ring holds too few samples near the mean to determine the model keeps them
 * and asks for another batch from the same mean, without completing an
 * iteration. npgpe_discard_batch keeps the ring.
 *  m: 0 (off, the default: each fit uses its batch alone), or
 *     max(batch_size, (dim+1)(dim+2)/2) <= m <= 2^20.
 * Allocates about m * (dim + 3) doubles here; the loop allocates nothing.
 * Returns NPGPE_EINVAL (m out of range, dim > 30), NPGPE_ESTATE. m = 0
 * while the regression estimator needs reuse (batch_size < (dim+1)(dim+2)/2)
 * is refused when the batch starts.
 */
NPGPE_API npgpe_status npgpe_set_sample_reuse(npgpe *h, size_t m);

/**
 * Adaptive candidate evaluations (Newton with step control only matters;
 * default off; valid before the first sample of a batch, else NPGPE_ESTATE).
 * On: each line-search or trust-region phase averages
 *     m = clamp(ceil(2 (s / (kappa pred))^2), m0, 64)
 * returns per candidate mean, kappa = 1/2, s the noise estimate
 * (npgpe_get_noise_estimate), pred the increase the quadratic model predicts
 * for the step and m0 = npgpe_set_candidate_evaluations: the sd of the
 * difference of two candidate means is then at most kappa pred (adaptive
 * sampling after ASTRO-DF, Shashaani, Hashemi & Pasupathy 2018). While m > 1
 * the line search measures f(0) again instead of keeping the value of the
 * last accepted step, which a comparison under noise biases upwards.
 * While only the fits' residuals, which also hold the quadratic model's
 * misfit, have measured the noise (s > 0, no candidate repeated yet), m =
 * max(m0, 2) instead: the repeats tell noise from misfit.
 * With sample reuse (npgpe_set_sample_reuse) and double sampling off, once
 * the repeats have shown the returns exact (noise estimate 0 from repeated
 * evaluations), each batch asks only one sample, with antithetic sampling
 * or without: exact returns need no averaging and the ring holds the rest
 * of the fit. A batch under way keeps its size; npgpe_asks_left gives it.
 * (A handle loaded from a checkpoint of format version 4 or before asks
 * one antithetic pair instead under antithetic sampling, as the library
 * that saved it did.)
 * Returns NPGPE_ESTATE for other methods.
 */
NPGPE_API npgpe_status npgpe_set_adaptive_sampling(npgpe *h, int on);

/**
 * Divides the costly part of a step over several npgpe_step calls, for a
 * host whose control period cannot absorb it (Newton with the regression
 * estimator only matters; default 0: no limit; may change at any time).
 * That part is the regression fit's: the eigen-decomposition of its Gram
 * matrix, O(p^3) for p = (dim+1)(dim+2)/2 coefficients, and under sample
 * reuse the refit from the ring, O(p^2) per reused sample, or the fit from
 * fewer than p reused samples, O(n^3 / 6) for n of them. With a limit,
 * each npgpe_step call that ends a batch does at most about `madds`
 * multiply-adds of it, plus one piece of at most 4 p^2, and returns
 * NPGPE_OK with the batch still complete: npgpe_asks_left stays 0 and
 * npgpe_iteration unchanged until the call that finishes the step, so a
 * loop that steps whenever npgpe_asks_left is 0 needs no change. The result
 * is bit for bit that of the undivided step. What remains for the last call
 * is O(p^2 + m p + dim^3), m the reused samples. A checkpoint taken between
 * the calls resumes the step from its start.
 * Returns NPGPE_EINVAL (madds > 2^30), NPGPE_ESTATE for other methods.
 */
NPGPE_API npgpe_status npgpe_set_step_work(npgpe *h, size_t madds);

/**
 * The standard deviation of the return noise estimated so far: the residual
 * variance of the regression fits, s_k^2 = RSS_k / (n_k - p) with p =
 * (dim+1)(dim+2)/2, pooled over the fits with their degrees of freedom and
 * weight 1/2 per step of age. On a non-quadratic objective it also holds
 * the model's misfit, which shrinks with sigma; once candidates have been
 * evaluated repeatedly (adaptive sampling), the pooled variance of those
 * repeats, which is free of misfit, replaces it, and where it is at most
 * half a fit's residual sd (the misfit dominates) it also replaces that sd
 * in the fit's standard errors (npgpe_get_hessian_stderr). It sets the
 * noise floor of sigma adaptation (see npgpe_set_sigma_adaptation) and
 * adaptive sampling. Writes it to *sd. NPGPE_ESTATE (nothing written) before
 * a regression fit with more samples than coefficients, and for handles
 * without the regression estimator; NPGPE_EINVAL for NULL.
 */
NPGPE_API npgpe_status npgpe_get_noise_estimate(const npgpe *h, double *sd);

/* ---- the ask/tell loop ------------------------------------------------- */

/** Asks the current phase still wants: what is left of the batch, or of a
 * line-search / trust-region evaluation. 0 for NULL. Once it is 0 and every
 * return is told, npgpe_step is due. */
NPGPE_API size_t npgpe_asks_left(const npgpe *h);

/**
 * Ask: draws theta ~ N(mu, Sigma), writes its dim doubles to theta and a
 * fresh id (never 0, never reused) to *id. NPGPE_ESTATE when the batch has
 * already been fully asked, max_pending samples are pending, or the handle has
 * issued all its 2^40 - 1 ids (a new handle has them all again). The first
 * sample of a batch checks the rules that tie two options together (see
 * npgpe_set_option): NPGPE_EINVAL, naming both, if they do not hold; nothing
 * changes then.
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
 * samples remain in the batch, fewer than k pending slots are free or fewer
 * than k ids are left, and NPGPE_EINVAL from the options' check of a batch's
 * first sample (as for npgpe_sample); then nothing is drawn. k = 0 succeeds and does nothing.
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

/** dim doubles; with bounds the image T(mu) of the search mean (npgpe_set_bounds). */
NPGPE_API npgpe_status npgpe_get_mean(const npgpe *h, double *mean);
NPGPE_API npgpe_status npgpe_get_sigma(const npgpe *h, double *sigma); /**< dim doubles */
/** Last step's gradient estimate (dim doubles); zeros before the first step.
 * An entry beyond the double range (returns near it over a tiny sigma) is
 * +-INFINITY; the step itself works with finite scaled values. */
NPGPE_API npgpe_status npgpe_get_gradient(const npgpe *h, double *g);
/** Last step's raw Hessian estimate, before modification, dim*dim row-major;
 * zeros before the first step; +-INFINITY beyond the double range, as the
 * gradient. Newton only (NPGPE_ESTATE otherwise). */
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

/**
 * Standard errors of the last step's gradient estimate, dim doubles: for the
 * score estimator sqrt(s^2 / N) per entry, s^2 the sample variance of
 * g (R - b) over its N samples; +INFINITY where fewer than two samples made
 * it or the estimator does not estimate them. Zeros before the first step.
 */
NPGPE_API npgpe_status npgpe_get_gradient_stderr(const npgpe *h, double *se);
/**
 * Standard errors of the last step's raw Hessian estimate, dim*dim row-major,
 * as npgpe_get_gradient_stderr for G (R - b_H). Newton only (NPGPE_ESTATE
 * otherwise).
 */
NPGPE_API npgpe_status npgpe_get_hessian_stderr(const npgpe *h, double *se);

/** Iterations completed (mu updates, including rejected line searches); 0 for NULL. */
NPGPE_API size_t npgpe_iteration(const npgpe *h);
/** Parameter dimension; 0 for NULL. */
NPGPE_API size_t npgpe_dim(const npgpe *h);
/** Returns per step as created (a batch may ask fewer under adaptive
 * sampling, see npgpe_set_adaptive_sampling); 0 for NULL. */
NPGPE_API size_t npgpe_batch_size(const npgpe *h);
/** Samples asked and not yet fully told; 0 for NULL. */
NPGPE_API size_t npgpe_pending(const npgpe *h);

/* ---- stop criteria, best so far, bounds, whole loop ---------------------- */

/**
 * Why a create-like function refused its arguments. Every function that
 * makes a handle has a twin that takes the same arguments but `out`, followed
 * by a message buffer, makes nothing, and returns what the create function
 * would (but NPGPE_ENOMEM), writing the reason, naming the argument, to msg
 * ("" when the arguments are accepted), truncated to msg_cap bytes with its
 * terminating NUL (msg may be NULL, msg_cap 0):
 *     npgpe_create            ->  npgpe_validate_create
 *     npgpe_load              ->  npgpe_validate_checkpoint
 *     npgpe_lqr_create        ->  npgpe_lqr_validate_create
 *     npgpe_quadrotor_create  ->  npgpe_quadrotor_validate_create
 * The name inserts "validate_" before "create". Both run the same checks, so
 * they never disagree. Typical use, after a refusal:
 *     if (npgpe_create(&h, ...) != NPGPE_OK) {
 *         char why[256];
 *         npgpe_validate_create(..., why, sizeof why);
 *     }
 */
NPGPE_API npgpe_status npgpe_validate_create(npgpe_method method, size_t dim, const double *mean0,
                                             const double *sigma, size_t batch_size, uint64_t seed,
                                             char *msg, size_t msg_cap);

/** Why npgpe_should_stop says a run is over. Values are never renumbered. */
typedef enum {
    NPGPE_STOP_NONE = 0,            /**< no criterion holds: continue */
    NPGPE_STOP_MAX_EVALUATIONS = 1, /**< the returns told reached npgpe_set_max_evaluations */
    NPGPE_STOP_TARGET = 2,          /**< a told return reached npgpe_set_target_return */
    NPGPE_STOP_XTOL = 3,            /**< the last accepted step was below npgpe_set_xtol */
    NPGPE_STOP_NO_PROGRESS = 4      /**< no new best for npgpe_set_no_progress_iterations iterations */
} npgpe_stop_reason;

/*
 * The stop settings may change at any time, also mid-batch; they affect no
 * estimate, only what npgpe_should_stop, npgpe_asks_left and npgpe_optimize
 * do. An evaluation is one return told (npgpe_report_return, or one element
 * of npgpe_report_batch), of a batch sample or of a line-search or
 * trust-region candidate alike.
 */

/** Budget: at most n returns told over the handle's life, 0 = no limit
 * (default). With a budget npgpe_asks_left never exceeds what is left of it
 * (counting samples asked and not yet told) and asking past it is
 * NPGPE_ESTATE; once n returns are told npgpe_should_stop gives
 * NPGPE_STOP_MAX_EVALUATIONS unless a step is due (every return of the
 * current batch or phase told: that step costs no evaluation and is taken
 * first). Mid-batch the partial batch is not stepped. A budget below the
 * count already told stops at once. */
NPGPE_API npgpe_status npgpe_set_max_evaluations(npgpe *h, uint64_t n);
/** Writes the budget set (0: none); NPGPE_EINVAL for a NULL pointer. */
NPGPE_API npgpe_status npgpe_get_max_evaluations(const npgpe *h, uint64_t *n);

/** Stop once a told return is >= target (NPGPE_STOP_TARGET). Default +INFINITY
 * (off); NaN and -INFINITY are NPGPE_EINVAL. */
NPGPE_API npgpe_status npgpe_set_target_return(npgpe *h, double target);
/** Writes the target set (+INFINITY: none); NPGPE_EINVAL for a NULL pointer. */
NPGPE_API npgpe_status npgpe_get_target_return(const npgpe *h, double *target);

/** Stop once the last accepted step moved every coordinate of the search mean
 * by less than tol times its sigma (as sigma was before the step):
 * max_i |Delta mu_i| / sigma_i < tol (NPGPE_STOP_XTOL). A rejected line-search
 * or trust-region step (NPGPE_FLAG_STEP_REJECTED) and a batch without
 * information (NPGPE_FLAG_NO_INFORMATION) are not steps here; before
 * the first step the criterion does not hold. tol finite, >= 0; 0 = off
 * (default). */
NPGPE_API npgpe_status npgpe_set_xtol(npgpe *h, double tol);
/** Writes the xtol set (0: off); NPGPE_EINVAL for a NULL pointer. */
NPGPE_API npgpe_status npgpe_get_xtol(const npgpe *h, double *tol);

/** The NO_PROGRESS rule: stop once n completed iterations in a row (npgpe_step
 * calls that advanced npgpe_iteration) have told no return strictly greater
 * than the best told before them. Default 20, and 100 in
 * npgpe_create_recommended (its restarted search's stages, see
 * npgpe_set_sigma_adaptation); 0 = off. On a noisy objective
 * the best return is a maximum over noisy samples, so this ends a run whose
 * distribution has stopped moving to better returns. */
NPGPE_API npgpe_status npgpe_set_no_progress_iterations(npgpe *h, size_t n);
/** Writes the patience set (0: off); NPGPE_EINVAL for a NULL pointer. */
NPGPE_API npgpe_status npgpe_get_no_progress_iterations(const npgpe *h, size_t *n);

/**
 * Whether the run should end, and why; valid at any time: between asks as
 * well as between steps. A pure function of the state and the settings (it
 * changes nothing): after raising a limit the run may go on. When several
 * criteria hold it reports the first of TARGET, MAX_EVALUATIONS, XTOL,
 * NO_PROGRESS. NPGPE_STOP_NONE for NULL.
 */
NPGPE_API npgpe_stop_reason npgpe_should_stop(const npgpe *h);

/** A static English description of a stop reason; never NULL ("unknown stop
 * reason" outside the enum). */
NPGPE_API const char *npgpe_stop_reason_string(npgpe_stop_reason r);

/** Returns told over the handle's life (what the budget counts); 0 for NULL. */
NPGPE_API uint64_t npgpe_evaluations(const npgpe *h);

/**
 * The best return told so far and the theta it was told for (exactly as
 * npgpe_sample handed it out, so inside the bounds), over the handle's life,
 * candidates included; ties keep the earlier. Either pointer may be NULL
 * (theta: dim doubles). NPGPE_ESTATE before any return was told. On a noisy
 * objective this is the luckiest sample, not the best mean: compare
 * npgpe_get_mean.
 */
NPGPE_API npgpe_status npgpe_get_best(const npgpe *h, double *theta, double *ret);

/**
 * The average of the search means over the last fifth of the budget: of what
 * npgpe_get_mean wrote at the end of each iteration completed once the returns
 * told (npgpe_evaluations) reached n - n/5, n the budget of
 * npgpe_set_max_evaluations; a different budget restarts the average. Without
 * a budget, the run may end at any T returns told: the iterations completed
 * once the returns told reached g, the largest point at or below T - T/5 of
 * the grid 4, 5, 6, 7, 8, 10, 12, 15, ... (each point the one before plus a
 * quarter of it, rounded down), so that the window spans the last 20 to 36 %
 * of the returns, in fixed memory. It is written where it lies within one
 * sigma of the current mean m, |a - m ./ sigma| / sqrt(dim) <= 1; farther,
 * the means it averaged were still descending, and m is written. Before the
 * first iteration of the window, m (as npgpe_get_mean). A handle loaded from
 * a checkpoint of format version 9 or before begins the windows without a
 * budget at the first grid point after its returns told. mean: dim doubles,
 * inside the bounds (an average of points of the box).
 * On noisy returns this is the point to deploy: the mean ends a run wandering
 * about the optimum by steps the noise decides, and the average of its last
 * positions is nearer (iterate averaging). On the bundled benchmark
 * (tests/bench/bench_peers.py, 1 % noise, a budget of 1e4) it lowered the
 * median true error of npgpe_create_recommended on 13 of 15 instances over
 * 15 seeds (to 0.15 of the last mean's on the 5-d sphere) and on 12 over 45
 * seeds, and raised it on 1 and 3 of them, by at most 8 %
 * (docs/beyond-the-paper.md, "The average of the last means"). On exact
 * returns the last mean converges and is the better answer. NPGPE_EINVAL for
 * a NULL handle or mean.
 */
NPGPE_API npgpe_status npgpe_get_average_mean(const npgpe *h, double *mean);

/**
 * Box constraints lower_i <= theta_i <= upper_i, -INFINITY / +INFINITY
 * allowed; lower or upper NULL means no bound on that side; lower_i = upper_i
 * fixes theta_i. Valid before the first sample of a batch (else NPGPE_ESTATE);
 * NPGPE_EINVAL for NaN, lower_i > upper_i, lower_i = +INFINITY or
 * upper_i = -INFINITY, or a current mean (as npgpe_get_mean gives it) outside
 * the new box. Allocates 2 dim doubles the first time. A best so far
 * (npgpe_get_best) outside the new box is forgotten: the next return told
 * is the best.
 *
 * The search runs in unbounded coordinates u and every theta handed to the
 * host is T(u), which lies in the box. T acts on each coordinate alone, as
 * pycma's BoundTransform: with the margins a_l = min((upper - lower)/2,
 * (1 + |lower|)/20) and a_u = min((upper - lower)/2, (1 + |upper|)/20)
 * (0 at an infinite bound; never above DBL_MAX - |bound|, so that the
 * margins' outer edges are doubles),
 *     T(u) = lower + (u - lower + a_l)^2 / (4 a_l)   for lower - a_l <= u < lower + a_l,
 *     T(u) = upper - (u - upper - a_u)^2 / (4 a_u)   for upper - a_u < u <= upper + a_u,
 *     T(u) = u                                       in between,
 * and beyond [lower - a_l, upper + a_u] T is mirrored about its ends
 * (periodic, of period 2 (upper - lower + a_l + a_u), when both are finite).
 * T is continuously differentiable, so the gradient and Hessian estimates are
 * those of the smooth objective J(T(u)), unbiased as without bounds, and a
 * maximum on a face of the box is a maximum of J(T(u)) at the edge of a
 * margin, which Newton PGPE reaches. Setting the bounds keeps the mean's
 * image: mu becomes the u in [lower - a_l, upper + a_u] with T(u) the
 * current mean. With bounds, npgpe_get_mean gives T(mu); sigma, the gradient,
 * the Hessian and the step lengths describe the search in u (T is the
 * identity away from the bounds).
 */
NPGPE_API npgpe_status npgpe_set_bounds(npgpe *h, const double *lower, const double *upper);
/** The bounds (dim doubles each, +-INFINITY where unbounded); either pointer may be NULL. */
NPGPE_API npgpe_status npgpe_get_bounds(const npgpe *h, double *lower, double *upper);

/** The objective of npgpe_optimize: the return of theta (dim doubles), to be
 * maximized; NaN or an infinity stops the loop (see npgpe_optimize). */
typedef double (*npgpe_objective)(const double *theta, void *user);

/**
 * The whole loop, for hosts that need no ask/tell: asks, calls
 * objective(theta, user) for each sample (theta: dim doubles, valid during the
 * call; the return is maximized), tells and steps until npgpe_should_stop
 * gives a reason, which it writes to *reason, and returns NPGPE_OK. It
 * follows every phase (line search, trust region) and counts what the
 * ask/tell loop counts. Samples already pending and untold when it starts
 * (asked by the host, or left by an earlier failure) are evaluated first.
 * Needs a stop criterion (NPGPE_ESTATE if all are off).
 * A failure ends it with *reason = NPGPE_STOP_NONE and the failing call's
 * status and message: a NaN or infinite return is NPGPE_ENUMERIC and loses
 * nothing, the sample stays pending and every return told before is kept
 * (best so far included), so that calling npgpe_optimize again evaluates
 * that sample again first (and npgpe_discard_batch drops the batch instead);
 * returning NaN is how an objective stops the loop. A failed step (a
 * degenerate estimate, NPGPE_ENUMERIC) keeps its batch, as npgpe_step does.
 * objective and reason must not be NULL (NPGPE_EINVAL). Allocates dim doubles
 * once per call.
 */
NPGPE_API npgpe_status npgpe_optimize(npgpe *h, npgpe_objective objective, void *user,
                                      npgpe_stop_reason *reason);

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
 * safe inside the ask/tell loop. Returns NPGPE_OK, NPGPE_EINVAL (also for
 * options that do not fit together, which the next batch start would refuse:
 * such a blob could not be loaded; the size query still answers).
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
