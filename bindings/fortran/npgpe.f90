! Fortran binding of libnpgpe (include/npgpe.h) through iso_c_binding.
!
! Two layers, both public:
!  - c_npgpe_<name>: bind(c) interfaces of every function of npgpe.h, with the
!    C types (type(c_ptr) handles, integer(c_size_t) sizes, ...). They are
!    checked against the header by check_interfaces.py (meson test).
!  - npgpe_<name>: the same calls in Fortran terms: assumed-shape arrays whose
!    size gives the dimension, default integers, logicals for on/off, and
!    deferred-length character results for the C strings. Functions return
!    the npgpe_status code (NPGPE_OK = 0); npgpe_last_error(h) has the message.
!
! The handle is a type(c_ptr), c_null_ptr when there is none:
!     type(c_ptr) :: h
!     status = npgpe_create(h, NPGPE_NEWTON, mean0, sigma, 200)
!     ... npgpe_sample(h, theta, id) / npgpe_report_return(h, id, ret) / npgpe_step(h)
!     call npgpe_destroy(h)
module npgpe
    use, intrinsic :: iso_c_binding
    implicit none
    private

    ! ---- constants of npgpe.h (part of the ABI: never renumbered) -----------
    integer, parameter, public :: NPGPE_VERSION_MAJOR = 1, NPGPE_VERSION_MINOR = 0, &
                                  NPGPE_VERSION_PATCH = 0

    integer(c_int), parameter, public :: NPGPE_OK = 0, NPGPE_EINVAL = -1, NPGPE_ESTATE = -2, &
        NPGPE_ENOMEM = -3, NPGPE_ENUMERIC = -4, NPGPE_EUNKNOWN_ID = -5, NPGPE_ECORRUPT = -6, &
        NPGPE_EINTERNAL = -99
    integer(c_int), parameter, public :: NPGPE_PGPE = 0, NPGPE_NATURAL = 1, NPGPE_NEWTON = 2
    integer(c_int), parameter, public :: NPGPE_BASELINE_NONE = 0, NPGPE_BASELINE_OPTIMAL = 1
    integer(c_int), parameter, public :: NPGPE_ESTIMATOR_SCORE = 0, NPGPE_ESTIMATOR_REGRESSION = 1
    integer(c_int), parameter, public :: NPGPE_STEP_UNIT = 0, NPGPE_STEP_LINE_SEARCH = 1, &
        NPGPE_STEP_TRUST_REGION = 2
    integer(c_int), parameter, public :: NPGPE_STOP_NONE = 0, NPGPE_STOP_MAX_EVALUATIONS = 1, &
        NPGPE_STOP_TARGET = 2, NPGPE_STOP_XTOL = 3, NPGPE_STOP_NO_PROGRESS = 4
    integer(c_int), parameter, public :: NPGPE_FLAG_HESSIAN_MODIFIED = 1, &
        NPGPE_FLAG_SCORE_FALLBACK = 2, NPGPE_FLAG_STEP_SHORTENED = 4, &
        NPGPE_FLAG_STEP_EXTENDED = 8, NPGPE_FLAG_STEP_REJECTED = 16, &
        NPGPE_FLAG_NOISE_LIMITED = 32, NPGPE_FLAG_NO_INFORMATION = 64
    integer(c_int), parameter, public :: NPGPE_SAFEGUARD_NOISE = 0, NPGPE_SAFEGUARD_PAPER = 1
    integer(c_int), parameter, public :: NPGPE_OPTION_STEP_SIZE = 0, &
        NPGPE_OPTION_GRADIENT_BASELINE = 1, NPGPE_OPTION_HESSIAN_BASELINE = 2, &
        NPGPE_OPTION_DOUBLE_SAMPLING = 3, NPGPE_OPTION_ANTITHETIC = 4, &
        NPGPE_OPTION_MAX_PENDING = 5, NPGPE_OPTION_EIGEN_FLOOR = 6, NPGPE_OPTION_ESTIMATOR = 7, &
        NPGPE_OPTION_STEP_CONTROL = 8, NPGPE_OPTION_SIGMA_ADAPTATION = 9, &
        NPGPE_OPTION_CANDIDATE_EVALUATIONS = 10, NPGPE_OPTION_SAFEGUARD = 11, &
        NPGPE_OPTION_BASELINE_SPLIT = 12, NPGPE_OPTION_SAMPLE_REUSE = 13, &
        NPGPE_OPTION_ADAPTIVE_SAMPLING = 14

    ! ---- the C functions, as declared in npgpe.h ------------------------------
    interface
        function c_npgpe_create(out, method, dim, mean0, sigma, batch_size, seed) &
                bind(c, name='npgpe_create')
            import
            type(c_ptr), intent(out) :: out
            integer(c_int), value :: method
            integer(c_size_t), value :: dim
            real(c_double), intent(in) :: mean0(*), sigma(*)
            integer(c_size_t), value :: batch_size
            integer(c_int64_t), value :: seed
            integer(c_int) :: c_npgpe_create
        end function

        subroutine c_npgpe_destroy(h) bind(c, name='npgpe_destroy')
            import
            type(c_ptr), value :: h
        end subroutine

        function c_npgpe_set_step_size(h, alpha) bind(c, name='npgpe_set_step_size')
            import
            type(c_ptr), value :: h
            real(c_double), value :: alpha
            integer(c_int) :: c_npgpe_set_step_size
        end function

        function c_npgpe_set_gradient_baseline(h, b) bind(c, name='npgpe_set_gradient_baseline')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: b
            integer(c_int) :: c_npgpe_set_gradient_baseline
        end function

        function c_npgpe_set_hessian_baseline(h, b) bind(c, name='npgpe_set_hessian_baseline')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: b
            integer(c_int) :: c_npgpe_set_hessian_baseline
        end function

        function c_npgpe_set_double_sampling(h, on) bind(c, name='npgpe_set_double_sampling')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: on
            integer(c_int) :: c_npgpe_set_double_sampling
        end function

        function c_npgpe_set_antithetic(h, on) bind(c, name='npgpe_set_antithetic')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: on
            integer(c_int) :: c_npgpe_set_antithetic
        end function

        function c_npgpe_set_max_pending(h, max_pending) bind(c, name='npgpe_set_max_pending')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: max_pending
            integer(c_int) :: c_npgpe_set_max_pending
        end function

        function c_npgpe_set_eigen_floor(h, delta_rel) bind(c, name='npgpe_set_eigen_floor')
            import
            type(c_ptr), value :: h
            real(c_double), value :: delta_rel
            integer(c_int) :: c_npgpe_set_eigen_floor
        end function

        function c_npgpe_set_estimator(h, e) bind(c, name='npgpe_set_estimator')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: e
            integer(c_int) :: c_npgpe_set_estimator
        end function

        function c_npgpe_set_step_control(h, c) bind(c, name='npgpe_set_step_control')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: c
            integer(c_int) :: c_npgpe_set_step_control
        end function

        function c_npgpe_set_candidate_evaluations(h, m) &
                bind(c, name='npgpe_set_candidate_evaluations')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: m
            integer(c_int) :: c_npgpe_set_candidate_evaluations
        end function

        function c_npgpe_set_sigma_adaptation(h, on) bind(c, name='npgpe_set_sigma_adaptation')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: on
            integer(c_int) :: c_npgpe_set_sigma_adaptation
        end function

        function c_npgpe_set_safeguard(h, s) bind(c, name='npgpe_set_safeguard')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: s
            integer(c_int) :: c_npgpe_set_safeguard
        end function

        function c_npgpe_set_baseline_split(h, on) bind(c, name='npgpe_set_baseline_split')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: on
            integer(c_int) :: c_npgpe_set_baseline_split
        end function

        function c_npgpe_asks_left(h) bind(c, name='npgpe_asks_left')
            import
            type(c_ptr), value :: h
            integer(c_size_t) :: c_npgpe_asks_left
        end function

        function c_npgpe_sample(h, theta, id) bind(c, name='npgpe_sample')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: theta(*)
            integer(c_int64_t), intent(out) :: id
            integer(c_int) :: c_npgpe_sample
        end function

        function c_npgpe_report_return(h, id, ret) bind(c, name='npgpe_report_return')
            import
            type(c_ptr), value :: h
            integer(c_int64_t), value :: id
            real(c_double), value :: ret
            integer(c_int) :: c_npgpe_report_return
        end function

        function c_npgpe_sample_batch(h, k, thetas, ids) bind(c, name='npgpe_sample_batch')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: k
            real(c_double), intent(out) :: thetas(*)
            integer(c_int64_t), intent(out) :: ids(*)
            integer(c_int) :: c_npgpe_sample_batch
        end function

        function c_npgpe_report_batch(h, k, ids, returns) bind(c, name='npgpe_report_batch')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: k
            integer(c_int64_t), intent(in) :: ids(*)
            real(c_double), intent(in) :: returns(*)
            integer(c_int) :: c_npgpe_report_batch
        end function

        function c_npgpe_step(h) bind(c, name='npgpe_step')
            import
            type(c_ptr), value :: h
            integer(c_int) :: c_npgpe_step
        end function

        function c_npgpe_discard_batch(h) bind(c, name='npgpe_discard_batch')
            import
            type(c_ptr), value :: h
            integer(c_int) :: c_npgpe_discard_batch
        end function

        function c_npgpe_get_mean(h, mean) bind(c, name='npgpe_get_mean')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: mean(*)
            integer(c_int) :: c_npgpe_get_mean
        end function

        function c_npgpe_get_sigma(h, sigma) bind(c, name='npgpe_get_sigma')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: sigma(*)
            integer(c_int) :: c_npgpe_get_sigma
        end function

        function c_npgpe_get_gradient(h, g) bind(c, name='npgpe_get_gradient')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: g(*)
            integer(c_int) :: c_npgpe_get_gradient
        end function

        function c_npgpe_get_hessian(h, hess) bind(c, name='npgpe_get_hessian')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: hess(*)
            integer(c_int) :: c_npgpe_get_hessian
        end function

        function c_npgpe_get_gradient_stderr(h, se) bind(c, name='npgpe_get_gradient_stderr')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: se(*)
            integer(c_int) :: c_npgpe_get_gradient_stderr
        end function

        function c_npgpe_get_hessian_stderr(h, se) bind(c, name='npgpe_get_hessian_stderr')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: se(*)
            integer(c_int) :: c_npgpe_get_hessian_stderr
        end function

        function c_npgpe_get_baselines(h, b_grad, b_hess) bind(c, name='npgpe_get_baselines')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: b_grad, b_hess
            integer(c_int) :: c_npgpe_get_baselines
        end function

        function c_npgpe_get_hessian_modified(h, modified) &
                bind(c, name='npgpe_get_hessian_modified')
            import
            type(c_ptr), value :: h
            integer(c_int), intent(out) :: modified
            integer(c_int) :: c_npgpe_get_hessian_modified
        end function

        function c_npgpe_get_step_flags(h, flags) bind(c, name='npgpe_get_step_flags')
            import
            type(c_ptr), value :: h
            integer(c_int), intent(out) :: flags
            integer(c_int) :: c_npgpe_get_step_flags
        end function

        function c_npgpe_get_step_length(h, t) bind(c, name='npgpe_get_step_length')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: t
            integer(c_int) :: c_npgpe_get_step_length
        end function

        function c_npgpe_iteration(h) bind(c, name='npgpe_iteration')
            import
            type(c_ptr), value :: h
            integer(c_size_t) :: c_npgpe_iteration
        end function

        function c_npgpe_dim(h) bind(c, name='npgpe_dim')
            import
            type(c_ptr), value :: h
            integer(c_size_t) :: c_npgpe_dim
        end function

        function c_npgpe_batch_size(h) bind(c, name='npgpe_batch_size')
            import
            type(c_ptr), value :: h
            integer(c_size_t) :: c_npgpe_batch_size
        end function

        function c_npgpe_pending(h) bind(c, name='npgpe_pending')
            import
            type(c_ptr), value :: h
            integer(c_size_t) :: c_npgpe_pending
        end function

        function c_npgpe_save(h, buf, cap, needed) bind(c, name='npgpe_save')
            import
            type(c_ptr), value :: h
            type(c_ptr), value :: buf
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: needed
            integer(c_int) :: c_npgpe_save
        end function

        function c_npgpe_load(out, buf, len) bind(c, name='npgpe_load')
            import
            type(c_ptr), intent(out) :: out
            integer(c_int8_t), intent(in) :: buf(*)
            integer(c_size_t), value :: len
            integer(c_int) :: c_npgpe_load
        end function

        function c_npgpe_validate_checkpoint(buf, len, msg, msg_cap) &
                bind(c, name='npgpe_validate_checkpoint')
            import
            integer(c_int8_t), intent(in) :: buf(*)
            integer(c_size_t), value :: len
            character(kind=c_char), intent(out) :: msg(*)
            integer(c_size_t), value :: msg_cap
            integer(c_int) :: c_npgpe_validate_checkpoint
        end function

        function c_npgpe_status_string(s) bind(c, name='npgpe_status_string')
            import
            integer(c_int), value :: s
            type(c_ptr) :: c_npgpe_status_string
        end function

        function c_npgpe_last_error(h) bind(c, name='npgpe_last_error')
            import
            type(c_ptr), value :: h
            type(c_ptr) :: c_npgpe_last_error
        end function

        function c_npgpe_version_string() bind(c, name='npgpe_version_string')
            import
            type(c_ptr) :: c_npgpe_version_string
        end function

        subroutine c_npgpe_version(major, minor, patch) bind(c, name='npgpe_version')
            import
            integer(c_int), intent(out) :: major, minor, patch
        end subroutine

        function c_npgpe_hessian_sample_bound(dim, sigma, gamma, horizon, r_min, r_max, eps, &
                delta) bind(c, name='npgpe_hessian_sample_bound')
            import
            integer(c_size_t), value :: dim
            real(c_double), intent(in) :: sigma(*)
            real(c_double), value :: gamma
            integer(c_size_t), value :: horizon
            real(c_double), value :: r_min, r_max, eps, delta
            real(c_double) :: c_npgpe_hessian_sample_bound
        end function

        ! stop criteria, best so far, bounds, whole loop
        function c_npgpe_validate_create(method, dim, mean0, sigma, batch_size, seed, msg, &
                msg_cap) bind(c, name='npgpe_validate_create')
            import
            integer(c_int), value :: method
            integer(c_size_t), value :: dim
            real(c_double), intent(in) :: mean0(*), sigma(*)
            integer(c_size_t), value :: batch_size
            integer(c_int64_t), value :: seed
            character(kind=c_char), intent(out) :: msg(*)
            integer(c_size_t), value :: msg_cap
            integer(c_int) :: c_npgpe_validate_create
        end function

        function c_npgpe_create_recommended(out, dim, mean0, sigma, seed) &
                bind(c, name='npgpe_create_recommended')
            import
            type(c_ptr), intent(out) :: out
            integer(c_size_t), value :: dim
            real(c_double), intent(in) :: mean0(*), sigma(*)
            integer(c_int64_t), value :: seed
            integer(c_int) :: c_npgpe_create_recommended
        end function

        function c_npgpe_validate_create_recommended(dim, mean0, sigma, seed, msg, msg_cap) &
                bind(c, name='npgpe_validate_create_recommended')
            import
            integer(c_size_t), value :: dim
            real(c_double), intent(in) :: mean0(*), sigma(*)
            integer(c_int64_t), value :: seed
            character(kind=c_char), intent(out) :: msg(*)
            integer(c_size_t), value :: msg_cap
            integer(c_int) :: c_npgpe_validate_create_recommended
        end function

        function c_npgpe_set_sample_reuse(h, m) bind(c, name='npgpe_set_sample_reuse')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: m
            integer(c_int) :: c_npgpe_set_sample_reuse
        end function

        function c_npgpe_set_adaptive_sampling(h, on) bind(c, name='npgpe_set_adaptive_sampling')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: on
            integer(c_int) :: c_npgpe_set_adaptive_sampling
        end function

        function c_npgpe_set_option(h, o, value) bind(c, name='npgpe_set_option')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: o
            real(c_double), value :: value
            integer(c_int) :: c_npgpe_set_option
        end function

        function c_npgpe_get_option(h, o, value) bind(c, name='npgpe_get_option')
            import
            type(c_ptr), value :: h
            integer(c_int), value :: o
            real(c_double), intent(out) :: value
            integer(c_int) :: c_npgpe_get_option
        end function

        function c_npgpe_option_info(o, m, name, lower, upper, default_value, applies) &
            bind(c, name='npgpe_option_info')
            import
            integer(c_int), value :: o, m
            type(c_ptr) :: name ! const char **: written, though the checker reads const
            real(c_double), intent(out) :: lower, upper, default_value
            integer(c_int), intent(out) :: applies
            integer(c_int) :: c_npgpe_option_info
        end function

        function c_npgpe_get_noise_estimate(h, sd) bind(c, name='npgpe_get_noise_estimate')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: sd
            integer(c_int) :: c_npgpe_get_noise_estimate
        end function

        function c_npgpe_set_max_evaluations(h, n) bind(c, name='npgpe_set_max_evaluations')
            import
            type(c_ptr), value :: h
            integer(c_int64_t), value :: n
            integer(c_int) :: c_npgpe_set_max_evaluations
        end function

        function c_npgpe_get_max_evaluations(h, n) bind(c, name='npgpe_get_max_evaluations')
            import
            type(c_ptr), value :: h
            integer(c_int64_t), intent(out) :: n
            integer(c_int) :: c_npgpe_get_max_evaluations
        end function

        function c_npgpe_set_target_return(h, target) bind(c, name='npgpe_set_target_return')
            import
            type(c_ptr), value :: h
            real(c_double), value :: target
            integer(c_int) :: c_npgpe_set_target_return
        end function

        function c_npgpe_get_target_return(h, target) bind(c, name='npgpe_get_target_return')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: target
            integer(c_int) :: c_npgpe_get_target_return
        end function

        function c_npgpe_set_xtol(h, tol) bind(c, name='npgpe_set_xtol')
            import
            type(c_ptr), value :: h
            real(c_double), value :: tol
            integer(c_int) :: c_npgpe_set_xtol
        end function

        function c_npgpe_get_xtol(h, tol) bind(c, name='npgpe_get_xtol')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: tol
            integer(c_int) :: c_npgpe_get_xtol
        end function

        function c_npgpe_set_no_progress_iterations(h, n) &
                bind(c, name='npgpe_set_no_progress_iterations')
            import
            type(c_ptr), value :: h
            integer(c_size_t), value :: n
            integer(c_int) :: c_npgpe_set_no_progress_iterations
        end function

        function c_npgpe_get_no_progress_iterations(h, n) &
                bind(c, name='npgpe_get_no_progress_iterations')
            import
            type(c_ptr), value :: h
            integer(c_size_t), intent(out) :: n
            integer(c_int) :: c_npgpe_get_no_progress_iterations
        end function

        function c_npgpe_should_stop(h) bind(c, name='npgpe_should_stop')
            import
            type(c_ptr), value :: h
            integer(c_int) :: c_npgpe_should_stop
        end function

        function c_npgpe_stop_reason_string(r) bind(c, name='npgpe_stop_reason_string')
            import
            integer(c_int), value :: r
            type(c_ptr) :: c_npgpe_stop_reason_string
        end function

        function c_npgpe_evaluations(h) bind(c, name='npgpe_evaluations')
            import
            type(c_ptr), value :: h
            integer(c_int64_t) :: c_npgpe_evaluations
        end function

        function c_npgpe_get_best(h, theta, ret) bind(c, name='npgpe_get_best')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: theta(*), ret
            integer(c_int) :: c_npgpe_get_best
        end function

        function c_npgpe_set_bounds(h, lower, upper) bind(c, name='npgpe_set_bounds')
            import
            type(c_ptr), value :: h
            real(c_double), intent(in) :: lower(*), upper(*)
            integer(c_int) :: c_npgpe_set_bounds
        end function

        function c_npgpe_get_bounds(h, lower, upper) bind(c, name='npgpe_get_bounds')
            import
            type(c_ptr), value :: h
            real(c_double), intent(out) :: lower(*), upper(*)
            integer(c_int) :: c_npgpe_get_bounds
        end function

        function c_npgpe_optimize(h, objective, user, reason) bind(c, name='npgpe_optimize')
            import
            type(c_ptr), value :: h
            type(c_funptr), value :: objective
            type(c_ptr), value :: user
            integer(c_int), intent(out) :: reason
            integer(c_int) :: c_npgpe_optimize
        end function

        ! from the C library, to measure the strings above
        function c_strlen(s) bind(c, name='strlen')
            import
            type(c_ptr), value :: s
            integer(c_size_t) :: c_strlen
        end function
    end interface

    public :: c_npgpe_create, c_npgpe_destroy, c_npgpe_set_step_size, &
        c_npgpe_set_gradient_baseline, c_npgpe_set_hessian_baseline, &
        c_npgpe_set_double_sampling, c_npgpe_set_antithetic, c_npgpe_set_max_pending, &
        c_npgpe_set_eigen_floor, c_npgpe_set_estimator, c_npgpe_set_step_control, &
        c_npgpe_set_candidate_evaluations, c_npgpe_set_sigma_adaptation, c_npgpe_asks_left, &
        c_npgpe_sample, c_npgpe_report_return, c_npgpe_sample_batch, c_npgpe_report_batch, &
        c_npgpe_step, c_npgpe_discard_batch, c_npgpe_get_mean, c_npgpe_get_sigma, &
        c_npgpe_get_gradient, c_npgpe_get_hessian, c_npgpe_get_baselines, &
        c_npgpe_get_hessian_modified, c_npgpe_get_step_flags, c_npgpe_get_step_length, &
        c_npgpe_iteration, c_npgpe_dim, c_npgpe_batch_size, c_npgpe_pending, c_npgpe_save, &
        c_npgpe_load, c_npgpe_validate_checkpoint, c_npgpe_status_string, c_npgpe_last_error, &
        c_npgpe_version_string, c_npgpe_version, c_npgpe_hessian_sample_bound, &
        c_npgpe_set_safeguard, c_npgpe_set_baseline_split, c_npgpe_get_gradient_stderr, &
        c_npgpe_get_hessian_stderr, &
        c_npgpe_create_recommended, c_npgpe_validate_create_recommended, c_npgpe_set_sample_reuse, &
        c_npgpe_set_adaptive_sampling, c_npgpe_get_noise_estimate, &
        c_npgpe_set_option, c_npgpe_get_option, c_npgpe_option_info, &
        c_npgpe_validate_create, c_npgpe_set_max_evaluations, c_npgpe_get_max_evaluations, &
        c_npgpe_set_target_return, c_npgpe_get_target_return, c_npgpe_set_xtol, &
        c_npgpe_get_xtol, c_npgpe_set_no_progress_iterations, &
        c_npgpe_get_no_progress_iterations, c_npgpe_should_stop, c_npgpe_stop_reason_string, &
        c_npgpe_evaluations, c_npgpe_get_best, c_npgpe_set_bounds, c_npgpe_get_bounds, &
        c_npgpe_optimize

    public :: npgpe_create, npgpe_destroy, npgpe_set_step_size, npgpe_set_gradient_baseline, &
        npgpe_set_hessian_baseline, npgpe_set_double_sampling, npgpe_set_antithetic, &
        npgpe_set_max_pending, npgpe_set_eigen_floor, npgpe_set_estimator, &
        npgpe_set_step_control, npgpe_set_candidate_evaluations, npgpe_set_sigma_adaptation, &
        npgpe_asks_left, npgpe_sample, npgpe_report_return, npgpe_sample_batch, &
        npgpe_report_batch, npgpe_step, npgpe_discard_batch, npgpe_get_mean, npgpe_get_sigma, &
        npgpe_get_gradient, npgpe_get_hessian, npgpe_get_baselines, npgpe_get_hessian_modified, &
        npgpe_get_step_flags, npgpe_get_step_length, npgpe_iteration, npgpe_dim, &
        npgpe_batch_size, npgpe_pending, npgpe_save, npgpe_load, npgpe_validate_checkpoint, &
        npgpe_status_string, npgpe_last_error, npgpe_version_string, npgpe_version, &
        npgpe_hessian_sample_bound, npgpe_set_safeguard, npgpe_set_baseline_split, &
        npgpe_get_gradient_stderr, npgpe_get_hessian_stderr, npgpe_create_recommended, &
        npgpe_set_sample_reuse, npgpe_set_adaptive_sampling, npgpe_get_noise_estimate, &
        npgpe_set_option, npgpe_get_option, npgpe_option_info, &
        npgpe_set_max_evaluations, npgpe_set_target_return, &
        npgpe_set_xtol, npgpe_set_no_progress_iterations, npgpe_should_stop, &
        npgpe_stop_reason_string, npgpe_evaluations, npgpe_get_best, npgpe_set_bounds, &
        npgpe_get_bounds, npgpe_optimize

contains

    ! A NUL-terminated C string as a Fortran character (deferred length).
    function c_to_f_string(p) result(s)
        type(c_ptr), intent(in) :: p
        character(len=:), allocatable :: s
        character(kind=c_char), pointer :: chars(:)
        integer :: i, n
        if (.not. c_associated(p)) then
            s = ''
            return
        end if
        n = int(c_strlen(p))
        call c_f_pointer(p, chars, [n])
        allocate (character(len=n) :: s)
        do i = 1, n
            s(i:i) = chars(i)
        end do
    end function

    pure function c_bool_int(on) result(i)
        logical, intent(in) :: on
        integer(c_int) :: i
        i = merge(1_c_int, 0_c_int, on)
    end function

    ! ---- lifetime -------------------------------------------------------------

    ! The text of a NUL-terminated character buffer.
    function buffer_to_f_string(buf) result(s)
        character(kind=c_char), intent(in) :: buf(:)
        character(len=:), allocatable :: s
        integer :: i, n
        n = 0
        do while (n < size(buf))
            if (buf(n + 1) == c_null_char) exit
            n = n + 1
        end do
        allocate (character(len=n) :: s)
        do i = 1, n
            s(i:i) = buf(i)
        end do
    end function

    !> Creates an optimizer over size(mean0) parameters; h is c_null_ptr on
    !> failure, and then msg (if present) says why, naming the argument
    !> (npgpe_validate_create); "" on success.
    integer function npgpe_create(h, method, mean0, sigma, batch_size, seed, msg) result(status)
        type(c_ptr), intent(out) :: h
        integer, intent(in) :: method, batch_size
        real(c_double), intent(in) :: mean0(:), sigma(:)
        integer(c_int64_t), intent(in), optional :: seed
        character(len=:), allocatable, intent(out), optional :: msg
        integer(c_int64_t) :: s
        character(kind=c_char) :: buf(512)
        character(len=64) :: sizes
        h = c_null_ptr
        if (present(msg)) msg = ''
        if (size(sigma) /= size(mean0) .or. batch_size < 0) then
            status = NPGPE_EINVAL
            if (size(sigma) /= size(mean0)) then
                write (sizes, '(a, i0, a, i0)') 'sigma has ', size(sigma), ' values, mean0 ', &
                    size(mean0)
            else
                write (sizes, '(a, i0)') 'batch_size must not be negative, got ', batch_size
            end if
            if (present(msg)) msg = trim(sizes)
            return
        end if
        s = 0
        if (present(seed)) s = seed
        status = c_npgpe_create(h, int(method, c_int), int(size(mean0), c_size_t), mean0, &
                                sigma, int(batch_size, c_size_t), s)
        if (status /= NPGPE_OK .and. present(msg)) then
            buf = c_null_char
            status = c_npgpe_validate_create(int(method, c_int), int(size(mean0), c_size_t), &
                                             mean0, sigma, int(batch_size, c_size_t), s, buf, &
                                             int(size(buf), c_size_t))
            msg = buffer_to_f_string(buf)
        end if
    end function

    !> Newton PGPE with the recommended options and a batch size of its own
    !> (npgpe_create_recommended); msg, if present, receives the reason of a refusal.
    integer function npgpe_create_recommended(h, mean0, sigma, seed, msg) result(status)
        type(c_ptr), intent(out) :: h
        real(c_double), intent(in) :: mean0(:), sigma(:)
        integer(c_int64_t), intent(in), optional :: seed
        character(len=:), allocatable, intent(out), optional :: msg
        integer(c_int64_t) :: s
        character(kind=c_char) :: buf(512)
        h = c_null_ptr
        if (present(msg)) msg = ''
        if (size(sigma) /= size(mean0)) then
            status = NPGPE_EINVAL
            if (present(msg)) msg = 'sigma and mean0 differ in size'
            return
        end if
        s = 0
        if (present(seed)) s = seed
        status = c_npgpe_create_recommended(h, int(size(mean0), c_size_t), mean0, sigma, s)
        if (status /= NPGPE_OK .and. present(msg)) then
            buf = c_null_char
            status = c_npgpe_validate_create_recommended(int(size(mean0), c_size_t), mean0, sigma, &
                                                         s, buf, int(size(buf), c_size_t))
            msg = buffer_to_f_string(buf)
        end if
    end function

    !> Releases the handle and sets it to c_null_ptr (a null handle is a no-op).
    subroutine npgpe_destroy(h)
        type(c_ptr), intent(inout) :: h
        call c_npgpe_destroy(h)
        h = c_null_ptr
    end subroutine

    ! ---- options --------------------------------------------------------------

    integer function npgpe_set_step_size(h, alpha) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(in) :: alpha
        status = c_npgpe_set_step_size(h, alpha)
    end function

    integer function npgpe_set_gradient_baseline(h, b) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: b
        status = c_npgpe_set_gradient_baseline(h, int(b, c_int))
    end function

    integer function npgpe_set_hessian_baseline(h, b) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: b
        status = c_npgpe_set_hessian_baseline(h, int(b, c_int))
    end function

    integer function npgpe_set_double_sampling(h, on) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(in) :: on
        status = c_npgpe_set_double_sampling(h, c_bool_int(on))
    end function

    integer function npgpe_set_antithetic(h, on) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(in) :: on
        status = c_npgpe_set_antithetic(h, c_bool_int(on))
    end function

    integer function npgpe_set_max_pending(h, max_pending) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: max_pending
        if (max_pending < 0) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_set_max_pending(h, int(max_pending, c_size_t))
    end function

    integer function npgpe_set_eigen_floor(h, delta_rel) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(in) :: delta_rel
        status = c_npgpe_set_eigen_floor(h, delta_rel)
    end function

    integer function npgpe_set_estimator(h, e) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: e
        status = c_npgpe_set_estimator(h, int(e, c_int))
    end function

    integer function npgpe_set_step_control(h, c) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: c
        status = c_npgpe_set_step_control(h, int(c, c_int))
    end function

    integer function npgpe_set_candidate_evaluations(h, m) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: m
        if (m < 0) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_set_candidate_evaluations(h, int(m, c_size_t))
    end function

    integer function npgpe_set_sigma_adaptation(h, on) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(in) :: on
        status = c_npgpe_set_sigma_adaptation(h, c_bool_int(on))
    end function

    integer function npgpe_set_safeguard(h, s) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: s
        status = c_npgpe_set_safeguard(h, int(s, c_int))
    end function

    integer function npgpe_set_baseline_split(h, on) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(in) :: on
        status = c_npgpe_set_baseline_split(h, c_bool_int(on))
    end function

    integer function npgpe_set_sample_reuse(h, m) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: m
        if (m < 0) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_set_sample_reuse(h, int(m, c_size_t))
    end function

    integer function npgpe_set_adaptive_sampling(h, on) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(in) :: on
        status = c_npgpe_set_adaptive_sampling(h, c_bool_int(on))
    end function

    !> Sets option o (NPGPE_OPTION_*) to value: a flag 0 or 1, an enumeration its value.
    integer function npgpe_set_option(h, o, value) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: o
        real(c_double), intent(in) :: value
        status = c_npgpe_set_option(h, int(o, c_int), value)
    end function

    !> The current value of option o.
    integer function npgpe_get_option(h, o, value) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: o
        real(c_double), intent(out) :: value
        status = c_npgpe_get_option(h, int(o, c_int), value)
    end function

    !> Name, closed range, default for method m, and whether option o applies to m.
    integer function npgpe_option_info(o, m, name, lower, upper, default_value, applies) result(status)
        integer, intent(in) :: o, m
        character(len=:), allocatable, intent(out) :: name
        real(c_double), intent(out) :: lower, upper, default_value
        logical, intent(out) :: applies
        type(c_ptr) :: p
        integer(c_int) :: a
        p = c_null_ptr
        a = 0
        lower = 0
        upper = 0
        default_value = 0
        status = c_npgpe_option_info(int(o, c_int), int(m, c_int), p, lower, upper, default_value, a)
        name = c_to_f_string(p)
        applies = a /= 0
    end function

    integer function npgpe_get_noise_estimate(h, sd) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: sd
        status = c_npgpe_get_noise_estimate(h, sd)
    end function

    ! ---- ask / tell -----------------------------------------------------------

    integer function npgpe_asks_left(h) result(n)
        type(c_ptr), intent(in) :: h
        n = int(c_npgpe_asks_left(h))
    end function

    !> Ask: theta (at least npgpe_dim(h) values) receives a sample, id its id.
    integer function npgpe_sample(h, theta, id) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(inout) :: theta(:)
        integer(c_int64_t), intent(out) :: id
        id = 0
        if (size(theta) < npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_sample(h, theta, id)
    end function

    !> Tell: the return of sample id, in any order.
    integer function npgpe_report_return(h, id, ret) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int64_t), intent(in) :: id
        real(c_double), intent(in) :: ret
        status = c_npgpe_report_return(h, id, ret)
    end function

    !> size(ids) samples at once: sample j in thetas(:, j) (dim rows).
    integer function npgpe_sample_batch(h, thetas, ids) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(inout) :: thetas(:, :)
        integer(c_int64_t), intent(inout) :: ids(:)
        if (size(thetas, 1) /= npgpe_dim(h) .or. size(thetas, 2) < size(ids)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_sample_batch(h, int(size(ids), c_size_t), thetas, ids)
    end function

    integer function npgpe_report_batch(h, ids, returns) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int64_t), intent(in) :: ids(:)
        real(c_double), intent(in) :: returns(:)
        if (size(returns) /= size(ids)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_report_batch(h, int(size(ids), c_size_t), ids, returns)
    end function

    integer function npgpe_step(h) result(status)
        type(c_ptr), intent(in) :: h
        status = c_npgpe_step(h)
    end function

    integer function npgpe_discard_batch(h) result(status)
        type(c_ptr), intent(in) :: h
        status = c_npgpe_discard_batch(h)
    end function

    ! ---- getters --------------------------------------------------------------

    integer function npgpe_get_mean(h, mean) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: mean(:)
        if (size(mean) /= npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_mean(h, mean)
    end function

    integer function npgpe_get_sigma(h, sigma) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: sigma(:)
        if (size(sigma) /= npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_sigma(h, sigma)
    end function

    integer function npgpe_get_gradient(h, g) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: g(:)
        if (size(g) /= npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_gradient(h, g)
    end function

    !> The last raw Hessian estimate as a dim x dim matrix (C stores it row-major).
    integer function npgpe_get_hessian(h, hess) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: hess(:, :)
        real(c_double), allocatable :: rows(:)
        integer :: d
        d = npgpe_dim(h)
        if (size(hess, 1) /= d .or. size(hess, 2) /= d) then
            status = NPGPE_EINVAL
            return
        end if
        allocate (rows(d * d))
        status = c_npgpe_get_hessian(h, rows)
        if (status == NPGPE_OK) hess = transpose(reshape(rows, [d, d]))
    end function

    integer function npgpe_get_gradient_stderr(h, se) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: se(:)
        if (size(se) /= npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_gradient_stderr(h, se)
    end function

    !> Standard errors of the last Hessian estimate, dim x dim (symmetric, as the estimate).
    integer function npgpe_get_hessian_stderr(h, se) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: se(:, :)
        integer :: d
        d = npgpe_dim(h)
        if (size(se, 1) /= d .or. size(se, 2) /= d) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_hessian_stderr(h, se)
    end function

    integer function npgpe_get_baselines(h, b_grad, b_hess) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: b_grad, b_hess
        status = c_npgpe_get_baselines(h, b_grad, b_hess)
    end function

    integer function npgpe_get_hessian_modified(h, modified) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(out) :: modified
        integer(c_int) :: m
        status = c_npgpe_get_hessian_modified(h, m)
        modified = m /= 0
    end function

    integer function npgpe_get_step_flags(h, flags) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(out) :: flags
        integer(c_int) :: f
        status = c_npgpe_get_step_flags(h, f)
        flags = int(f)
    end function

    integer function npgpe_get_step_length(h, t) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: t
        status = c_npgpe_get_step_length(h, t)
    end function

    integer function npgpe_iteration(h) result(n)
        type(c_ptr), intent(in) :: h
        n = int(c_npgpe_iteration(h))
    end function

    integer function npgpe_dim(h) result(n)
        type(c_ptr), intent(in) :: h
        n = int(c_npgpe_dim(h))
    end function

    integer function npgpe_batch_size(h) result(n)
        type(c_ptr), intent(in) :: h
        n = int(c_npgpe_batch_size(h))
    end function

    integer function npgpe_pending(h) result(n)
        type(c_ptr), intent(in) :: h
        n = int(c_npgpe_pending(h))
    end function

    ! ---- checkpoint -----------------------------------------------------------

    !> The whole state as bytes; npgpe_load(h2, blob) continues bit-identically.
    integer function npgpe_save(h, blob) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int8_t), allocatable, target, intent(out) :: blob(:)
        integer(c_size_t) :: needed, cap
        needed = 0
        status = c_npgpe_save(h, c_null_ptr, 0_c_size_t, needed)
        if (status /= NPGPE_OK) return
        cap = needed
        allocate (blob(cap))
        status = c_npgpe_save(h, c_loc(blob), cap, needed)
    end function

    integer function npgpe_load(h, blob) result(status)
        type(c_ptr), intent(out) :: h
        integer(c_int8_t), intent(in) :: blob(:)
        status = c_npgpe_load(h, blob, int(size(blob), c_size_t))
    end function

    !> What npgpe_load would return for blob; msg receives the reason ("" if valid).
    integer function npgpe_validate_checkpoint(blob, msg) result(status)
        integer(c_int8_t), intent(in) :: blob(:)
        character(len=:), allocatable, intent(out) :: msg
        character(kind=c_char) :: buf(512)
        buf = c_null_char
        status = c_npgpe_validate_checkpoint(blob, int(size(blob), c_size_t), buf, &
                                             int(size(buf), c_size_t))
        msg = buffer_to_f_string(buf)
    end function

    ! ---- stop criteria, best so far, bounds, whole loop --------------------------

    !> At most n returns told (0: no limit); npgpe_asks_left never passes it.
    integer function npgpe_set_max_evaluations(h, n) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int64_t), intent(in) :: n
        status = c_npgpe_set_max_evaluations(h, n)
    end function

    !> Stop once a told return is >= target (the library maximizes).
    integer function npgpe_set_target_return(h, target) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(in) :: target
        status = c_npgpe_set_target_return(h, target)
    end function

    !> Stop once the last accepted step is below tol sigma in every coordinate.
    integer function npgpe_set_xtol(h, tol) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(in) :: tol
        status = c_npgpe_set_xtol(h, tol)
    end function

    !> Stop after n iterations without a new best (default 20, 0: off).
    integer function npgpe_set_no_progress_iterations(h, n) result(status)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: n
        status = c_npgpe_set_no_progress_iterations(h, int(n, c_size_t))
    end function

    !> NPGPE_STOP_* reason the run should end, NPGPE_STOP_NONE to go on.
    integer function npgpe_should_stop(h) result(reason)
        type(c_ptr), intent(in) :: h
        reason = int(c_npgpe_should_stop(h))
    end function

    function npgpe_stop_reason_string(reason) result(s)
        integer, intent(in) :: reason
        character(len=:), allocatable :: s
        s = c_to_f_string(c_npgpe_stop_reason_string(int(reason, c_int)))
    end function

    !> Returns told over the handle's life.
    integer(c_int64_t) function npgpe_evaluations(h) result(n)
        type(c_ptr), intent(in) :: h
        n = c_npgpe_evaluations(h)
    end function

    !> The best return told so far and its theta (size(theta) = dim).
    integer function npgpe_get_best(h, theta, ret) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: theta(:), ret
        status = c_npgpe_get_best(h, theta, ret)
    end function

    !> Box bounds, +-huge or ieee infinities for no bound (size dim each).
    integer function npgpe_set_bounds(h, lower, upper) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(in) :: lower(:), upper(:)
        status = c_npgpe_set_bounds(h, lower, upper)
    end function

    integer function npgpe_get_bounds(h, lower, upper) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: lower(:), upper(:)
        status = c_npgpe_get_bounds(h, lower, upper)
    end function

    !> The whole loop: objective is a bind(c) function
    !>     real(c_double) function f(theta, user) bind(c)
    !>         real(c_double), intent(in) :: theta(*)   (dim values)
    !>         type(c_ptr), value :: user
    !> passed as c_funloc(f); reason receives the NPGPE_STOP_* that ended it.
    integer function npgpe_optimize(h, objective, user, reason) result(status)
        type(c_ptr), intent(in) :: h
        type(c_funptr), intent(in) :: objective
        type(c_ptr), intent(in) :: user
        integer, intent(out) :: reason
        integer(c_int) :: r
        status = c_npgpe_optimize(h, objective, user, r)
        reason = int(r)
    end function

    ! ---- errors, version, theory ----------------------------------------------

    function npgpe_status_string(status) result(s)
        integer, intent(in) :: status
        character(len=:), allocatable :: s
        s = c_to_f_string(c_npgpe_status_string(int(status, c_int)))
    end function

    !> The message of the handle's last failure, "" after a success.
    function npgpe_last_error(h) result(s)
        type(c_ptr), intent(in) :: h
        character(len=:), allocatable :: s
        s = c_to_f_string(c_npgpe_last_error(h))
    end function

    function npgpe_version_string() result(s)
        character(len=:), allocatable :: s
        s = c_to_f_string(c_npgpe_version_string())
    end function

    !> The linked library's version; compare with NPGPE_VERSION_* of this module.
    subroutine npgpe_version(major, minor, patch)
        integer, intent(out) :: major, minor, patch
        integer(c_int) :: a, b, c
        call c_npgpe_version(a, b, c)
        major = a
        minor = b
        patch = c
    end subroutine

    !> Theorem IV.4's number of samples; NaN outside the domain.
    real(c_double) function npgpe_hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, &
                                                       eps, delta) result(n)
        real(c_double), intent(in) :: sigma(:), gamma, r_min, r_max, eps, delta
        integer, intent(in) :: horizon
        n = c_npgpe_hessian_sample_bound(int(size(sigma), c_size_t), sigma, gamma, &
                                         int(max(horizon, 0), c_size_t), r_min, r_max, eps, delta)
    end function

end module npgpe
