// The C API of the optimizer: argument checks, exception translation and
// calls into the core. No algorithm lives here.
#include "npgpe.h"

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
using libnpgpe::with_handle;

const char null_handle_message[] = "the handle is NULL";

// Whether an enum argument holds one of its values lo..hi, read as the raw
// integer the C caller passed.
template <class E>
bool known(const E &e, long lo, long hi) noexcept
{
    const long raw = raw_enum(e);
    return raw >= lo && raw <= hi;
}

template <class E>
npgpe_status unknown_value(libnpgpe::Error &err, const char *what, const E &e) noexcept
{
    return err.fail(NPGPE_EINVAL, "unknown %s %ld", what, raw_enum(e));
}

} // namespace

extern "C" {

npgpe_status npgpe_create(npgpe **out, npgpe_method method, size_t dim, const double *mean0,
                          const double *sigma, size_t batch_size, uint64_t seed)
{
    if (!out)
        return NPGPE_EINVAL;
    *out = nullptr;
    if (!mean0 || !sigma || !known(method, NPGPE_PGPE, NPGPE_NEWTON))
        return NPGPE_EINVAL;
    libnpgpe::Error scratch;
    if (libnpgpe::Engine::validate(method, dim, mean0, sigma, batch_size, scratch) != NPGPE_OK)
        return NPGPE_EINVAL;
    return libnpgpe::create_handle(out, method, dim, mean0, sigma, batch_size, seed);
}

npgpe_status npgpe_create_recommended(npgpe **out, size_t dim, const double *mean0, const double *sigma,
                                      uint64_t seed)
{
    if (!out)
        return NPGPE_EINVAL;
    *out = nullptr;
    if (!mean0 || !sigma || dim > libnpgpe::Recommended::max_dim())
        return NPGPE_EINVAL;
    const size_t batch = libnpgpe::Recommended::batch_size(dim);
    libnpgpe::Error scratch;
    if (libnpgpe::Engine::validate(NPGPE_NEWTON, dim, mean0, sigma, batch, scratch) != NPGPE_OK)
        return NPGPE_EINVAL;
    npgpe *h = nullptr;
    if (npgpe_status s = libnpgpe::create_handle(&h, NPGPE_NEWTON, dim, mean0, sigma, batch, seed))
        return s;
    const npgpe_status s = libnpgpe::guarded(h->err, [&] { return libnpgpe::Recommended::apply(h->engine, h->err); });
    if (s != NPGPE_OK) {
        delete h;
        return s;
    }
    *out = h;
    return NPGPE_OK;
}

void npgpe_destroy(npgpe *h) { delete h; }

npgpe_status npgpe_set_step_size(npgpe *h, double alpha)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_step_size(alpha, err); });
}

npgpe_status npgpe_set_gradient_baseline(npgpe *h, npgpe_baseline b)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!known(b, NPGPE_BASELINE_NONE, NPGPE_BASELINE_OPTIMAL))
            return unknown_value(err, "baseline", b);
        return e.set_gradient_baseline(b, err);
    });
}

npgpe_status npgpe_set_hessian_baseline(npgpe *h, npgpe_baseline b)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!known(b, NPGPE_BASELINE_NONE, NPGPE_BASELINE_OPTIMAL))
            return unknown_value(err, "baseline", b);
        return e.set_hessian_baseline(b, err);
    });
}

npgpe_status npgpe_set_double_sampling(npgpe *h, int on)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_double_sampling(on != 0, err); });
}

npgpe_status npgpe_set_antithetic(npgpe *h, int on)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_antithetic(on != 0, err); });
}

npgpe_status npgpe_set_max_pending(npgpe *h, size_t max_pending)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_max_pending(max_pending, err); });
}

npgpe_status npgpe_set_eigen_floor(npgpe *h, double delta_rel)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_eigen_floor(delta_rel, err); });
}

npgpe_status npgpe_set_estimator(npgpe *h, npgpe_estimator e)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &en, libnpgpe::Error &err) {
        if (!known(e, NPGPE_ESTIMATOR_SCORE, NPGPE_ESTIMATOR_REGRESSION))
            return unknown_value(err, "estimator", e);
        return en.set_estimator(e, err);
    });
}

npgpe_status npgpe_set_step_control(npgpe *h, npgpe_step_control c)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!known(c, NPGPE_STEP_UNIT, NPGPE_STEP_TRUST_REGION))
            return unknown_value(err, "step control", c);
        return e.set_step_control(c, err);
    });
}

npgpe_status npgpe_set_candidate_evaluations(npgpe *h, size_t m)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_candidate_evaluations(m, err); });
}

npgpe_status npgpe_set_sigma_adaptation(npgpe *h, int on)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_sigma_adaptation(on != 0, err); });
}

npgpe_status npgpe_set_sample_reuse(npgpe *h, size_t m)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_sample_reuse(m, err); });
}

npgpe_status npgpe_set_adaptive_sampling(npgpe *h, int on)
{
    return with_handle(h, &npgpe::engine, [&](libnpgpe::Engine &e, libnpgpe::Error &err) { return e.set_adaptive_sampling(on != 0, err); });
}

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
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!mean)
            return null_argument(err, "mean");
        std::memcpy(mean, e.distribution().mu.data(), e.dim() * sizeof(double));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_sigma(const npgpe *h, double *sigma)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!sigma)
            return null_argument(err, "sigma");
        std::memcpy(sigma, e.distribution().sigma.data(), e.dim() * sizeof(double));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_gradient(const npgpe *h, double *g)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!g)
            return null_argument(err, "g");
        std::memcpy(g, e.last_gradient().data(), e.dim() * sizeof(double));
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_hessian(const npgpe *h, double *H)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!H)
            return null_argument(err, "H");
        if (e.options().method != NPGPE_NEWTON)
            return err.fail(NPGPE_ESTATE, "only Newton PGPE estimates a Hessian");
        const size_t d = e.dim();
        for (size_t i = 0; i < d; ++i) // row-major out of the column-major core
            for (size_t j = 0; j < d; ++j)
                H[i * d + j] = e.last_hessian()(Eigen::Index(i), Eigen::Index(j));
        return NPGPE_OK;
    });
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

npgpe_status npgpe_get_hessian_modified(const npgpe *h, int *modified)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!modified)
            return null_argument(err, "modified");
        *modified = e.last_hessian_modified() ? 1 : 0;
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_step_flags(const npgpe *h, unsigned *flags)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!flags)
            return null_argument(err, "flags");
        *flags = e.last_flags();
        return NPGPE_OK;
    });
}

npgpe_status npgpe_get_step_length(const npgpe *h, double *t)
{
    return with_handle(h, &npgpe::engine, [&](const libnpgpe::Engine &e, libnpgpe::Error &err) {
        if (!t)
            return null_argument(err, "t");
        *t = e.last_step_length();
        return NPGPE_OK;
    });
}

size_t npgpe_iteration(const npgpe *h) { return h ? h->engine.iteration() : 0; }
size_t npgpe_dim(const npgpe *h) { return h ? h->engine.dim() : 0; }
size_t npgpe_batch_size(const npgpe *h) { return h ? h->engine.batch_size() : 0; }
size_t npgpe_pending(const npgpe *h) { return h ? h->engine.pending() : 0; }

const char *npgpe_status_string(npgpe_status s)
{
    switch (raw_enum(s)) {
    case NPGPE_OK: return "success";
    case NPGPE_EINVAL: return "invalid argument";
    case NPGPE_ESTATE: return "call not valid in the current state";
    case NPGPE_ENOMEM: return "out of memory";
    case NPGPE_ENUMERIC: return "non-finite value or degenerate estimate";
    case NPGPE_EUNKNOWN_ID: return "unknown sample id";
    case NPGPE_ECORRUPT: return "corrupt or foreign checkpoint";
    case NPGPE_EINTERNAL: return "internal error";
    }
    return "unknown status";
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
