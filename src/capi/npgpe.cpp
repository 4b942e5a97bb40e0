// The C API of the optimizer: argument checks, exception translation and
// calls into the core. No algorithm lives here.
#include "npgpe.h"

#include <cmath>
#include <cstring>
#include <memory>

#include "capi/guard.hpp"
#include "capi/handle.hpp"
#include "core/engine.hpp"
#include "core/recommended.hpp"
#include "core/sample_bound.hpp"

namespace {

#define NPGPE_STRINGIFY2(x) #x
#define NPGPE_STRINGIFY(x) NPGPE_STRINGIFY2(x)

using libnpgpe::null_argument;
using libnpgpe::raw_enum;
using libnpgpe::get_value;
using libnpgpe::with_handle;

const char null_handle_message[] = "the handle is NULL";

// A dim x dim matrix of the last Newton step, row-major out of the
// column-major core; NPGPE_ESTATE for methods without a Hessian.
template <class Get>
npgpe_status get_hessian_matrix(const npgpe *h, double *out, const char *name, Get get)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!out)
            return null_argument(err, name);
        if (e.options().method != NPGPE_NEWTON)
            return err.fail(NPGPE_ESTATE, "only Newton PGPE estimates a Hessian");
        const Eigen::MatrixXd &m = get(e);
        const size_t d = e.dim();
        for (size_t i = 0; i < d; ++i)
            for (size_t j = 0; j < d; ++j)
                out[i * d + j] = m(Eigen::Index(i), Eigen::Index(j));
        return NPGPE_OK;
    });
}

// dim doubles of the engine, NPGPE_EINVAL for NULL.
template <class Get>
npgpe_status get_vector(const npgpe *h, double *out, const char *name, Get get)
{
    return libnpgpe::get_into(h, out, name, [&](const libnpgpe::Engine &e, double *to) {
        std::memcpy(to, get(e).data(), e.dim() * sizeof(double));
    });
}

// What npgpe_create refuses, and why (npgpe_validate_create).
// `method` by reference: the C caller may pass any int, which must not be
// loaded as the enum type before raw_enum() has read it.
npgpe_status check_create(libnpgpe::Error &err, const npgpe_method &method, size_t dim, const double *mean0,
                          const double *sigma, size_t batch_size) noexcept
{
    if (raw_enum(method) < NPGPE_PGPE || raw_enum(method) > NPGPE_NEWTON)
        return err.fail(NPGPE_EINVAL, "unknown method %ld", raw_enum(method));
    if (!mean0)
        return null_argument(err, "mean0");
    if (!sigma)
        return null_argument(err, "sigma");
    return libnpgpe::Engine::validate(method, dim, mean0, sigma, batch_size, err);
}

// What npgpe_create_recommended refuses, and why.
npgpe_status check_create_recommended(libnpgpe::Error &err, size_t dim, const double *mean0,
                                      const double *sigma) noexcept
{
    if (dim > libnpgpe::Recommended::max_dim())
        return err.fail(NPGPE_EINVAL, "dim %zu exceeds %zu, the largest the recommended "
                        "configuration's regression fit accepts", dim, libnpgpe::Recommended::max_dim());
    return check_create(err, NPGPE_NEWTON, dim, mean0, sigma, libnpgpe::Recommended::batch_size(dim));
}

// Every option setter, typed or not, is this call (core/options.def).
npgpe_status set_option(npgpe *h, long o, double value)
{
    return with_handle(h, &npgpe::engine,
                       [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_option(o, value, err); });
}

} // namespace

extern "C" {

npgpe_status npgpe_create(npgpe **out, npgpe_method method, size_t dim, const double *mean0,
                          const double *sigma, size_t batch_size, uint64_t seed)
{
    return libnpgpe::create_checked(
        out, [&](libnpgpe::Error &err) { return check_create(err, method, dim, mean0, sigma, batch_size); },
        method, dim, mean0, sigma, batch_size, seed);
}

npgpe_status npgpe_validate_create(npgpe_method method, size_t dim, const double *mean0,
                                   const double *sigma, size_t batch_size, uint64_t, char *msg,
                                   size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) {
        return check_create(err, method, dim, mean0, sigma, batch_size);
    });
}

npgpe_status npgpe_create_recommended(npgpe **out, size_t dim, const double *mean0, const double *sigma,
                                      uint64_t seed)
{
    const auto check = [&](libnpgpe::Error &err) { return check_create_recommended(err, dim, mean0, sigma); };
    if (!out)
        return NPGPE_EINVAL;
    npgpe *h = nullptr;
    if (npgpe_status s = libnpgpe::create_checked(&h, check, NPGPE_NEWTON, dim, mean0, sigma,
                                                  libnpgpe::Recommended::batch_size(dim), seed)) {
        *out = nullptr;
        return s;
    }
    const npgpe_status s = libnpgpe::guarded(h->err, [&] { return libnpgpe::Recommended::apply(h->engine, h->err); });
    if (s != NPGPE_OK) {
        delete h;
        h = nullptr;
    }
    *out = h;
    return s;
}

npgpe_status npgpe_validate_create_recommended(size_t dim, const double *mean0, const double *sigma,
                                               uint64_t, char *msg, size_t msg_cap)
{
    return libnpgpe::explain(msg, msg_cap, [&](libnpgpe::Error &err) {
        return check_create_recommended(err, dim, mean0, sigma);
    });
}

void npgpe_destroy(npgpe *h) { delete h; }

npgpe_status npgpe_set_option(npgpe *h, npgpe_option o, double value) { return set_option(h, raw_enum(o), value); }

npgpe_status npgpe_get_option(const npgpe *h, npgpe_option o, double *value)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!value)
            return null_argument(err, "value");
        return e.get_option(raw_enum(o), *value, err);
    });
}

npgpe_status npgpe_option_info(npgpe_option o, npgpe_method m, const char **name, double *lower, double *upper,
                               double *default_value, int *applies)
{
    const libnpgpe::OptionRow *row = libnpgpe::option_row(raw_enum(o));
    if (!row || raw_enum(m) < NPGPE_PGPE || raw_enum(m) > NPGPE_NEWTON)
        return NPGPE_EINVAL;
    if (name)
        *name = row->name;
    if (lower)
        *lower = row->lower;
    if (upper)
        *upper = row->upper;
    if (default_value)
        *default_value = libnpgpe::option_default(row->id, m, SIZE_MAX);
    if (applies)
        *applies = row->applies(m) ? 1 : 0;
    return NPGPE_OK;
}

npgpe_status npgpe_set_step_size(npgpe *h, double alpha) { return set_option(h, NPGPE_OPTION_STEP_SIZE, alpha); }
npgpe_status npgpe_set_gradient_baseline(npgpe *h, npgpe_baseline b) { return set_option(h, NPGPE_OPTION_GRADIENT_BASELINE, raw_enum(b)); }
npgpe_status npgpe_set_hessian_baseline(npgpe *h, npgpe_baseline b) { return set_option(h, NPGPE_OPTION_HESSIAN_BASELINE, raw_enum(b)); }
npgpe_status npgpe_set_double_sampling(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_DOUBLE_SAMPLING, on != 0); }
npgpe_status npgpe_set_antithetic(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_ANTITHETIC, on != 0); }
npgpe_status npgpe_set_max_pending(npgpe *h, size_t n) { return set_option(h, NPGPE_OPTION_MAX_PENDING, double(n)); }
npgpe_status npgpe_set_eigen_floor(npgpe *h, double delta_rel) { return set_option(h, NPGPE_OPTION_EIGEN_FLOOR, delta_rel); }
npgpe_status npgpe_set_estimator(npgpe *h, npgpe_estimator e) { return set_option(h, NPGPE_OPTION_ESTIMATOR, raw_enum(e)); }
npgpe_status npgpe_set_step_control(npgpe *h, npgpe_step_control c) { return set_option(h, NPGPE_OPTION_STEP_CONTROL, raw_enum(c)); }
npgpe_status npgpe_set_candidate_evaluations(npgpe *h, size_t m) { return set_option(h, NPGPE_OPTION_CANDIDATE_EVALUATIONS, double(m)); }
npgpe_status npgpe_set_sigma_adaptation(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_SIGMA_ADAPTATION, on != 0); }
npgpe_status npgpe_set_sigma_shape(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_SIGMA_SHAPE, on != 0); }
npgpe_status npgpe_set_safeguard(npgpe *h, npgpe_safeguard s) { return set_option(h, NPGPE_OPTION_SAFEGUARD, raw_enum(s)); }
npgpe_status npgpe_set_baseline_split(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_BASELINE_SPLIT, on != 0); }
npgpe_status npgpe_set_sample_reuse(npgpe *h, size_t m) { return set_option(h, NPGPE_OPTION_SAMPLE_REUSE, double(m)); }
npgpe_status npgpe_set_adaptive_sampling(npgpe *h, int on) { return set_option(h, NPGPE_OPTION_ADAPTIVE_SAMPLING, on != 0); }
npgpe_status npgpe_set_step_work(npgpe *h, size_t madds) { return set_option(h, NPGPE_OPTION_STEP_WORK, static_cast<double>(madds)); }

npgpe_status npgpe_get_noise_estimate(const npgpe *h, double *sd)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!sd)
            return null_argument(err, "sd");
        if (!e.noise().known())
            return err.fail(NPGPE_ESTATE, "no noise estimate yet: it comes from regression fits with "
                            "more samples than coefficients");
        *sd = e.noise().sd();
        return NPGPE_OK;
    });
}

size_t npgpe_asks_left(const npgpe *h) { return h ? h->engine.asks_left() : 0; }

npgpe_status npgpe_sample(npgpe *h, double *theta, uint64_t *id)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!theta)
            return null_argument(err, "theta");
        if (!id)
            return null_argument(err, "id");
        return e.sample(theta, id, err);
    });
}

npgpe_status npgpe_sample_batch(npgpe *h, size_t k, double *thetas, uint64_t *ids)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (k > 0 && !thetas)
            return null_argument(err, "thetas");
        if (k > 0 && !ids)
            return null_argument(err, "ids");
        return e.sample_batch(k, thetas, ids, err);
    });
}

npgpe_status npgpe_report_batch(npgpe *h, size_t k, const uint64_t *ids, const double *returns)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (k > 0 && !ids)
            return null_argument(err, "ids");
        if (k > 0 && !returns)
            return null_argument(err, "returns");
        return e.tell_batch(k, ids, returns, err);
    });
}

npgpe_status npgpe_report_return(npgpe *h, uint64_t id, double ret)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.tell(id, ret, err); });
}

npgpe_status npgpe_step(npgpe *h)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.step(err); });
}

npgpe_status npgpe_discard_batch(npgpe *h)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &) {
        e.discard_batch();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_mean(const npgpe *h, double *mean)
{
    return libnpgpe::get_into(h, mean, "mean", [](const libnpgpe::Engine &e, double *to) { e.host_mean(to); });
}

npgpe_status npgpe_get_sigma(const npgpe *h, double *sigma)
{
    return get_vector(h, sigma, "sigma", [](const libnpgpe::Engine &e) -> const Eigen::VectorXd & { return e.distribution().sigma; });
}

npgpe_status npgpe_get_gradient(const npgpe *h, double *g)
{
    return get_vector(h, g, "g", [](const libnpgpe::Engine &e) -> const Eigen::VectorXd & { return e.last_gradient(); });
}

npgpe_status npgpe_get_gradient_stderr(const npgpe *h, double *se)
{
    return get_vector(h, se, "se", [](const libnpgpe::Engine &e) -> const Eigen::VectorXd & { return e.last_gradient_stderr(); });
}

npgpe_status npgpe_get_hessian(const npgpe *h, double *H)
{
    return get_hessian_matrix(h, H, "H", [](const libnpgpe::Engine &e) -> const Eigen::MatrixXd & { return e.last_hessian(); });
}

npgpe_status npgpe_get_hessian_stderr(const npgpe *h, double *se)
{
    return get_hessian_matrix(h, se, "se", [](const libnpgpe::Engine &e) -> const Eigen::MatrixXd & { return e.last_hessian_stderr(); });
}

npgpe_status npgpe_get_baselines(const npgpe *h, double *b_grad, double *b_hess)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &) {
        if (b_grad)
            *b_grad = e.last_gradient_baseline();
        if (b_hess)
            *b_hess = e.last_hessian_baseline();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_step_flags(const npgpe *h, unsigned *flags)
{
    return get_value(h, flags, "flags", [](const libnpgpe::Engine &e) { return e.last_flags(); });
}

npgpe_status npgpe_get_hessian_modified(const npgpe *h, int *modified)
{
    return get_value(h, modified, "modified",
                     [](const libnpgpe::Engine &e) { return (e.last_flags() & NPGPE_FLAG_HESSIAN_MODIFIED) ? 1 : 0; });
}

npgpe_status npgpe_get_step_length(const npgpe *h, double *t)
{
    return get_value(h, t, "t", [](const libnpgpe::Engine &e) { return e.last_step_length(); });
}

size_t npgpe_iteration(const npgpe *h) { return h ? h->engine.iteration() : 0; }
size_t npgpe_dim(const npgpe *h) { return h ? h->engine.dim() : 0; }
size_t npgpe_batch_size(const npgpe *h) { return h ? h->engine.batch_size() : 0; }
size_t npgpe_pending(const npgpe *h) { return h ? h->engine.pending() : 0; }

const char *npgpe_status_string(npgpe_status s)
{
    static const libnpgpe::Name names[] = {
        {NPGPE_OK, "success"},
        {NPGPE_EINVAL, "invalid argument"},
        {NPGPE_ESTATE, "call not valid in the current state"},
        {NPGPE_ENOMEM, "out of memory"},
        {NPGPE_ENUMERIC, "non-finite value or degenerate estimate"},
        {NPGPE_EUNKNOWN_ID, "unknown sample id"},
        {NPGPE_ECORRUPT, "corrupt or foreign checkpoint"},
        {NPGPE_EINTERNAL, "internal error"},
    };
    return libnpgpe::name_of(raw_enum(s), names, "unknown status");
}

const char *npgpe_last_error(const npgpe *h) { return h ? h->err.text() : null_handle_message; }

const char *npgpe_version_string(void)
{
    return NPGPE_STRINGIFY(NPGPE_VERSION_MAJOR) "." NPGPE_STRINGIFY(NPGPE_VERSION_MINOR) "." NPGPE_STRINGIFY(
        NPGPE_VERSION_PATCH);
}

void npgpe_version(int *major, int *minor, int *patch)
{
    if (major)
        *major = NPGPE_VERSION_MAJOR;
    if (minor)
        *minor = NPGPE_VERSION_MINOR;
    if (patch)
        *patch = NPGPE_VERSION_PATCH;
}

double npgpe_hessian_sample_bound(size_t dim, const double *sigma, double gamma, size_t horizon,
                                  double r_min, double r_max, double eps, double delta)
{
    return libnpgpe::hessian_sample_bound(dim, sigma, gamma, horizon, r_min, r_max, eps, delta);
}

} // extern "C"
