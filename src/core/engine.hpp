// The ask/tell engine: draws samples from the search distribution, routes each
// told return into the running estimators (one half of the batch to the
// gradient and one to the Hessian under double sampling), and turns them into
// a PGPE, natural PGPE or Newton step. It sequences the phases; the methods
// live elsewhere: the estimates in core/estimator.hpp, the step length in
// core/step_control.hpp, the options in core/options.def.
// Files: engine.cpp (create, ask, tell), engine_step.cpp (the step),
// engine_options.cpp (the options' behaviour).
#pragma once

#include <cstddef>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "core/box_transform.hpp"
#include "core/error.hpp"
#include "core/estimator.hpp"
#include "core/gaussian.hpp"
#include "core/last_step.hpp"
#include "core/generator.hpp"
#include "core/line_search.hpp"
#include "core/mean_average.hpp"
#include "core/newton_direction.hpp"
#include "core/noise_safeguard.hpp"
#include "core/noise_estimate.hpp"
#include "core/options.hpp"
#include "core/pending_samples.hpp"
#include "core/regression_estimator.hpp"
#include "core/sample_ring.hpp"
#include "core/score_estimator.hpp"
#include "core/stall_restart.hpp"
#include "core/step_control.hpp"
#include "core/stop_criteria.hpp"
#include "core/trust_region.hpp"

namespace libnpgpe {

struct EstimatorInputs; // core/estimator.hpp

class Engine {
public:
    // Checks the arguments of create; NPGPE_OK or a status with its message.
    static npgpe_status validate(npgpe_method method, std::size_t dim, const double *mean0,
                                 const double *sigma, std::size_t batch_size, Error &err) noexcept;

    // Needs validate() == NPGPE_OK; throws std::bad_alloc.
    Engine(npgpe_method method, std::size_t dim, const double *mean0, const double *sigma,
           std::size_t batch_size, uint64_t seed);

    // The options of core/options.def (core/engine_options.cpp): the row's
    // checks (method, range, before the first sample), then the option's
    // own against what create fixed; nothing changes on failure. May throw
    // std::bad_alloc.
    npgpe_status set_option(long o, double value, Error &err);
    npgpe_status get_option(long o, double &value, Error &err) const noexcept;
    // The checks that tie one option to another (antithetic sampling and
    // max_pending, double sampling and the pairs, the regression estimator
    // and sample reuse), made when a batch starts and before a save.
    npgpe_status check_configuration(Error &err) const noexcept;

    npgpe_status sample(double *theta, uint64_t *id, Error &err) noexcept;
    npgpe_status tell(uint64_t id, double ret, Error &err) noexcept;
    // All-or-nothing batch forms of sample and tell: either every element
    // succeeds or nothing changes.
    npgpe_status sample_batch(std::size_t k, double *thetas, uint64_t *ids, Error &err) noexcept;
    npgpe_status tell_batch(std::size_t k, const uint64_t *ids, const double *rets, Error &err) noexcept;
    npgpe_status step(Error &err) noexcept;
    void discard_batch() noexcept;

    // Stop criteria, best so far and bounds (core/stop_criteria.hpp,
    // core/box_transform.hpp): the engine feeds them, the C API reads them.
    StopCriteria &stop_criteria() noexcept { return stop_; }
    const StopCriteria &stop_criteria() const noexcept { return stop_; }
    const BoxTransform &box() const noexcept { return box_; }
    npgpe_stop_reason should_stop() const noexcept { return stop_.reason(told_ == phase_size()); }
    // Validates and sets the box; the mean keeps its image in the box.
    npgpe_status set_bounds(const double *lower, const double *upper, Error &err);
    // The mean as the host sees it: T(mu), dim doubles.
    void host_mean(double *out) const noexcept;
    // The id and theta of a pending sample not yet told, if there is one.
    bool first_untold(uint64_t *id, double *theta) const noexcept;

    const Options &options() const noexcept { return opt_; }
    const Gaussian &distribution() const noexcept { return dist_; }
    std::size_t dim() const noexcept { return static_cast<std::size_t>(dist_.dim()); }
    std::size_t batch_size() const noexcept { return batch_; }
    std::size_t iteration() const noexcept { return iteration_; }
    std::size_t pending() const noexcept { return pending_.in_use(); }
    const Eigen::VectorXd &last_gradient() const noexcept { return last_.gradient; }
    const Eigen::MatrixXd &last_hessian() const noexcept { return last_.hessian; }
    const Eigen::VectorXd &last_gradient_stderr() const noexcept { return last_.gradient_se; }
    const Eigen::MatrixXd &last_hessian_stderr() const noexcept { return last_.hessian_se; }
    double last_gradient_baseline() const noexcept { return last_.b_grad; }
    double last_hessian_baseline() const noexcept { return last_.b_hess; }
    unsigned last_flags() const noexcept { return last_.flags; }
    double last_step_length() const noexcept { return last_.t; }
    const NoiseEstimate &noise() const noexcept { return noise_; }
    // The average of the host's means over the last fifth of the budget, or
    // without one of the returns told (core/mean_average.hpp), dim doubles;
    // the mean (host_mean) while it has averaged none, or where the average
    // is beyond its reach.
    void average_mean(double *out) const noexcept;
    // Asks the current phase still wants: what is left of the batch, or of a
    // line-search or trust-region evaluation.
    // A budget (npgpe_set_max_evaluations) caps it.
    std::size_t asks_left() const noexcept;

    // The checkpoint (core/checkpoint.hpp) of the engine's state: its field
    // list, which calls each component's fields() (checkpoint.cpp), and after
    // a read the components' check() and what ties them together
    // (checkpoint_check.cpp): nullptr, or the reason, whose text may live in
    // `scratch`. reshape() sizes the pending table before a read;
    // recount_candidates() derives, after it, the returns told to each
    // candidate (told_to_candidate), which the format does not store.
    template <class Io> void fields(Io &io);
    const char *inconsistency(Error &scratch) const;
    void reshape(std::size_t max_pending, std::size_t batch_size);
    void recount_candidates() noexcept;
    std::size_t told_to_candidate(std::size_t k) const noexcept;
    std::size_t max_pending() const noexcept { return pending_.capacity(); }

    static constexpr std::size_t max_newton_dim = 4096;
    static constexpr double max_abs_mean = 1e300;
    static constexpr double min_sigma = 1e-50, max_sigma = 1e50;
    static constexpr std::size_t max_adaptive_evaluations = 64; // per candidate mean

private:
    bool newton() const noexcept { return opt_.method == NPGPE_NEWTON; }
    enum Phase : int { sampling = 0, candidates = 1 }; // candidates: step-length evaluations
    bool started() const noexcept { return asked_ > 0 || phase_ != sampling; }
    std::size_t phase_size() const noexcept;
    bool prepare_fit() noexcept;
    EstimatorInputs estimator_inputs() noexcept;
    npgpe_status step_sampling(Error &err) noexcept;
    npgpe_status step_candidates(Error &err) noexcept;
    npgpe_status move_mean(const Eigen::VectorXd &move, unsigned flags, const Eigen::MatrixXd &hess,
                           const Eigen::MatrixXd &hess_se, Error &err) noexcept;
    void finish_search(double t) noexcept;
    void move_to_best() noexcept;
    npgpe_status check_can_sample(std::size_t k, Error &err) const noexcept;
    npgpe_status check_tell(uint64_t id, double ret, std::int32_t slot, Error &err) const noexcept;
    void tell_slot(std::int32_t slot, double ret) noexcept;
    void keep_in_ring(std::int32_t slot, double ret, std::size_t evaluations) noexcept;
    npgpe_status refuse_if_started(const char *what, Error &err) const noexcept;
    npgpe_status apply_option(npgpe_option o, double value, Error &err);
    npgpe_status resize_pending(std::size_t max_pending);
    npgpe_status prepare_estimator(npgpe_estimator e, Error &err);
    npgpe_status resize_ring(std::size_t m, Error &err);
    npgpe_status check_antithetic_batch(bool antithetic, Error &err) const noexcept;
    std::size_t sampling_size() const noexcept;
    // Whether the batch under way is made of antithetic pairs: under
    // antithetic sampling, all but a batch of one sample.
    bool paired() const noexcept { return opt_.antithetic && sampling_size() % 2 == 0; }
    // Samples, or antithetic pairs, of the batch under way.
    std::size_t units() const noexcept { return paired() ? sampling_size() / 2 : sampling_size(); }
    void reset_phase() noexcept;
    std::size_t evaluations() const noexcept
    {
        return search_.evaluations ? search_.evaluations : opt_.candidate_evaluations;
    }
    bool reuse() const noexcept { return ring_.capacity() > 0; }
    // Repeated evaluations of candidates have shown the returns exact.
    bool returns_exact() const noexcept { return noise_.exact(); }
    // Where the stall restart, its stages and its moves to the best sample
    // act (core/stall_restart.hpp): sigma adapted, the fit built from the
    // ring, the returns exact.
    bool restarts() const noexcept { return opt_.sigma_adaptation && reuse() && returns_exact(); }
    // The shortened steps a line search may try for exact returns: the
    // candidates it evaluated enter the ring, so that a new fit uses them
    // in every direction, where shortening on would use them along one line.
    std::size_t exact_shortenings() const noexcept { return reuse() ? exact_shortenings_ : 0; }
    // Whether a batch without information widens sigma (SigmaAdaptation::widen):
    // under the regression estimator with sample reuse (whose residuals read
    // 0 at the rounding level of exact returns), while the noise estimate is
    // positive.
    bool widens_uninformed() const noexcept
    {
        return uninformed_widening_ && opt_.estimator == NPGPE_ESTIMATOR_REGRESSION && reuse() &&
               noise_.sd() > 0.0;
    }
    void choose_evaluations(double predicted) noexcept;
    const StepControl &control() const noexcept { return step_control(opt_.step_control); }
    // Past samples within this distance of the mean, in units of sigma, enter the fit.
    double reuse_radius() const noexcept { return 2.0 * std::sqrt(static_cast<double>(dim())) + 1.0; }
    void accumulate(std::size_t unit, const Eigen::Ref<const Eigen::VectorXd> &z, double r_grad,
                    double r_hess) noexcept;
    bool split_baselines() const noexcept { return newton() && opt_.double_sampling && opt_.baseline_split; }
    NewtonDirection::Outcome newton_step(int e_grad, int e_hess, bool regression, unsigned &flags) noexcept;
    template <class Io> void regression_fields(Io &io);
    template <class Io> void reuse_fields(Io &io); // version 2
    const char *check_options(Error &scratch) const;

    Options opt_;
    Gaussian dist_;
    Eigen::VectorXd sigma0_; // sigma at create: sigma adaptation's bounds are relative to it
    Generator rng_;
    PendingSamples pending_;
    GradientEstimator grad_;
    HessianEstimator hess_;
    RegressionEstimator regr_;
    NewtonDirection newton_;
    NoiseSafeguard::Multiple noise_multiple_; // derived, not state
    StopCriteria stop_;
    BoxTransform box_;
    SampleRing ring_;
    NoiseEstimate noise_;
    MeanAverage average_;
    std::size_t batch_;
    // Samples in a batch once the returns are known exact (sampling_size):
    // one; an antithetic pair in handles loaded from checkpoints of
    // version 1 to 4, whose libraries asked pairs.
    std::size_t exact_batch_ = 1;
    // Shortened steps a line search tries for exact returns under sample
    // reuse before it rejects the step (exact_shortenings): one; 0, no
    // limit, in handles loaded from checkpoints of version 1 to 5.
    std::size_t exact_shortenings_ = 1;
    // Whether batches without information widen sigma (widens_uninformed):
    // false in handles loaded from checkpoints of version 1 to 5.
    bool uninformed_widening_ = true;
    // A stalled local search restarted wide (core/stall_restart.hpp).
    StallRestart restart_;
    std::size_t asked_ = 0, told_ = 0; // samples of the current batch
    std::uint64_t seq_ = 1;            // sequence number of the next id
    std::int32_t open_pair_ = PendingSamples::none; // antithetic: slot of the last even sample
    std::size_t iteration_ = 0;

    // Workspace, allocated once.
    EstimateBuffers est_;
    Eigen::VectorXd g_, delta_, mu_next_;
    Eigen::MatrixXd G_;
    Eigen::VectorXd theta_ws_, floor_;  // a told theta or the host's mean; the noise floor of sigma
    Eigen::VectorXd narrowest_;         // the smallest factor each sigma_i may take
    Eigen::VectorXd floor_factor_;      // 2 / |H_ii| of the last fit (0: no fit yet)

    // Step-length control: the phase, the search it runs (core/step_control.hpp).
    int phase_ = sampling;
    SearchState search_;

    LastStep last_; // what the last step used
};

} // namespace libnpgpe
