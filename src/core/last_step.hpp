// What the last step used: the estimates it was built from (rescaled from
// the estimators' binary exponents), their standard errors, the baselines,
// the NPGPE_FLAG_* flags and the step length taken. The C API reports them
// (npgpe_get_last_*); the checkpoint stores them.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "core/line_search.hpp"

namespace libnpgpe {

struct LastStep {
    Eigen::VectorXd gradient;
    Eigen::MatrixXd hessian; // dim x dim for every method (the format stores it so)
    Eigen::VectorXd gradient_se; // standard errors (+inf: unknown)
    Eigen::MatrixXd hessian_se;
    double b_grad = 0.0, b_hess = 0.0;
    std::uint32_t flags = 0;
    double t = 0.0;

    explicit LastStep(Eigen::Index dim)
        : gradient(Eigen::VectorXd::Zero(dim)), hessian(Eigen::MatrixXd::Zero(dim, dim)),
          gradient_se(Eigen::VectorXd::Zero(dim)), hessian_se(Eigen::MatrixXd::Zero(dim, dim))
    {
    }

    // Version 1's fields; versions 2 on add stderr_fields().
    template <class Io>
    void fields(Io &io)
    {
        io.f64s("last_gradient", gradient, "dim");
        io.f64s("last_hessian", hessian, "dim*dim");
        io.f64("last_b_grad", b_grad);
        io.f64("last_b_hess", b_hess);
        io.u32("last_flags", flags);
        io.f64("last_t", t);
    }
    template <class Io>
    void stderr_fields(Io &io)
    {
        io.f64s("last_gradient_se", gradient_se, "dim");
        io.f64s("last_hessian_se", hessian_se, "dim*dim");
    }

    // `newton`: the method has a Hessian. Overflow to +-inf is possible in a
    // reported estimate, NaN is not. nullptr, or a reason.
    const char *check(bool newton) const noexcept
    {
        if (!(t >= 0.0 && t <= LineSearch::max_t))
            return "last step length out of range";
        if ((gradient_se.array() < 0.0).any() || has_nan(gradient_se) || (hessian_se.array() < 0.0).any() ||
            has_nan(hessian_se))
            return "last step's standard errors negative or NaN";
        if (has_nan(gradient) || has_nan(hessian) || std::isnan(b_grad) || std::isnan(b_hess))
            return "last step's estimates are NaN";
        if (!newton && (b_hess != 0.0 || flags != 0))
            return "a Hessian baseline or step flags on a method without a Hessian";
        return nullptr;
    }

private:
    template <class Dense>
    static bool has_nan(const Dense &a) noexcept
    {
        for (Eigen::Index i = 0; i < a.size(); ++i)
            if (std::isnan(a.data()[i]))
                return true;
        return false;
    }
};

} // namespace libnpgpe
