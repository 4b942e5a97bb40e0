// The box constraint of npgpe_set_bounds as a smooth map T from the unbounded
// search space onto the box [lower, upper], coordinate by coordinate (the
// construction of pycma's BoundTransform): the identity in the interior,
// a quadratic of slope 1 to 0 within a margin of each finite bound, and beyond
// the margins a mirror image, periodic when both bounds are finite. The search
// distribution lives in the unbounded space u, the host sees theta = T(u), so
// every estimator is that of the objective J(T(u)) and stays consistent.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace libnpgpe {

class BoxTransform {
public:
    // Whether any bound is finite; without, T is the identity and costs nothing.
    bool active() const noexcept { return active_; }
    std::size_t dim() const noexcept { return static_cast<std::size_t>(lower_.size()); }
    const Eigen::VectorXd &lower() const noexcept { return lower_; }
    const Eigen::VectorXd &upper() const noexcept { return upper_; }

    // The index of the first coordinate whose bounds are refused (NaN, lower
    // > upper, lower = +inf or upper = -inf), or -1 when all are valid.
    static long first_invalid(std::size_t dim, const double *lower, const double *upper) noexcept;

    // Needs first_invalid() == -1; NULL means -inf (lower) or +inf (upper)
    // everywhere. Allocates on the first call.
    void set(std::size_t dim, const double *lower, const double *upper);

    // theta = T(u), in place, dim doubles.
    void map(double *x) const noexcept;
    // The u in the central branch (between the outer edges of the margins)
    // with T(u) = x, for x inside the box, in place.
    void unmap(double *x) const noexcept;
    // Whether x lies in the box.
    bool contains(const double *x) const noexcept;

    // The margins of coordinate i: al below, au above (0 for an infinite bound).
    static double margin(double lo, double hi, double bound) noexcept;

    // A flag, then the bounds if they were ever set (core/checkpoint_io.hpp);
    // a reader refuses invalid bounds. Reading allocates.
    template <class Io>
    void fields(Io &io, std::size_t d)
    {
        bool stored = dim() == d;
        io.flag("set", stored);
        if (io.when("set", stored)) {
            if constexpr (Io::reading) {
                lower_.resize(static_cast<Eigen::Index>(d)); // may throw std::bad_alloc
                upper_.resize(static_cast<Eigen::Index>(d));
            }
            io.f64s("lower", lower_, "dim");
            io.f64s("upper", upper_, "dim");
            if constexpr (Io::reading) {
                if (io.ok() && first_invalid(d, lower_.data(), upper_.data()) >= 0)
                    return io.fail("checkpoint holds invalid bounds");
                if (io.ok())
                    set(d, lower_.data(), upper_.data()); // recomputes active_
            }
        }
        io.end();
    }

private:
    static double map1(double u, double lo, double hi) noexcept;
    static double unmap1(double x, double lo, double hi) noexcept;

    bool active_ = false;
    Eigen::VectorXd lower_, upper_; // empty until set() is first called
};

} // namespace libnpgpe
