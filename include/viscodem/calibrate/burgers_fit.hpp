#pragma once
// Fit of one Burgers unit (G1, eta1 Maxwell; G2, eta2 Kelvin) to the storage and loss moduli of an
// isotherm (docs/calibration.md):
//
//   chi2(p) = sum_i [ (G'_m(w_i)/G'_i - 1)^2 + (G''_m(w_i)/G''_i - 1)^2 ]      (Baumgaertel-Winter)
//
// over a frequency window. Unknowns are the natural logs of the four parameters (positivity for
// free, columns of the Jacobian of one scale); box bounds on them are kept by the smooth map
// ln p = lo + (hi - lo)(1 + sin x)/2 (as MINUIT does), so the solver works unconstrained in x.
// Solver: Eigen's MINPACK port (unsupported/Eigen/NonLinearOptimization, lmder with our analytic
// Jacobian), from several deterministic starts; the best objective wins.
//
//   auto fit = calibrate::fit_burgers(isotherm, {.window = {10.0, 100.0}});
//   fit.shear.maxwell_stiffness;  // G1 [Pa]; fit.objective, fit.max_relative_error, fit.points
//
// The model values come from contact/burgers_closed_form.hpp (burgers::complex_modulus).
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/NonLinearOptimization>

#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem::calibrate {

/// (G1, eta1, G2, eta2) <-> BurgersElement, continuum (shear) reading: moduli in Pa, viscosities in
/// Pa s.
inline BurgersElement burgers_from_log(const Eigen::Vector4d& lnp) {
    return {std::exp(lnp[0]), std::exp(lnp[1]), std::exp(lnp[2]), std::exp(lnp[3])};
}
inline Eigen::Vector4d log_of(const BurgersElement& e) {
    return {std::log(e.maxwell_stiffness), std::log(e.maxwell_viscosity),
            std::log(e.kelvin_stiffness), std::log(e.kelvin_viscosity)};
}

/// The Baumgaertel-Winter residuals r_{2i} = G'_m/G'_i - 1, r_{2i+1} = G''_m/G''_i - 1 as a
/// function of ln p, with the analytic Jacobian. An Eigen functor (operator() and df()).
struct BurgersResiduals {
    using Scalar = double;
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

    std::vector<double> omega, storage, loss;

    int inputs() const { return 4; }
    int values() const { return static_cast<int>(2 * omega.size()); }

    int operator()(const Eigen::VectorXd& lnp, Eigen::VectorXd& r) const {
        const BurgersElement e = burgers_from_log(lnp);
        for (std::size_t i = 0; i < omega.size(); ++i) {
            const std::complex<double> g = burgers::complex_modulus(e, omega[i]);
            r[2 * i] = g.real() / storage[i] - 1.0;
            r[2 * i + 1] = g.imag() / loss[i] - 1.0;
        }
        return 0;
    }
    // G* = 1/J*, so dG*/dq = -G*^2 dJ*/dq; with J* = 1/G1 + 1/(i w eta1) + 1/(G2 + i w eta2):
    //   dJ*/dlnG1 = -1/G1, dJ*/dln eta1 = -1/(i w eta1),
    //   dJ*/dlnG2 = -G2/(G2 + i w eta2)^2, dJ*/dln eta2 = -i w eta2/(G2 + i w eta2)^2.
    int df(const Eigen::VectorXd& lnp, Eigen::MatrixXd& jac) const {
        using namespace std::complex_literals;
        const BurgersElement e = burgers_from_log(lnp);
        for (std::size_t i = 0; i < omega.size(); ++i) {
            const double w = omega[i];
            const std::complex<double> g = burgers::complex_modulus(e, w);
            const std::complex<double> kel = e.kelvin_stiffness + 1i * w * e.kelvin_viscosity;
            const std::array<std::complex<double>, 4> dJ = {
                -1.0 / e.maxwell_stiffness, -1.0 / (1i * w * e.maxwell_viscosity),
                -e.kelvin_stiffness / (kel * kel), -(1i * w * e.kelvin_viscosity) / (kel * kel)};
            for (int k = 0; k < 4; ++k) {
                const std::complex<double> dG = -g * g * dJ[k];
                jac(2 * i, k) = dG.real() / storage[i];
                jac(2 * i + 1, k) = dG.imag() / loss[i];
            }
        }
        return 0;
    }
    double objective(const BurgersElement& e) const {
        Eigen::VectorXd r(values());
        (*this)(log_of(e), r);
        return r.squaredNorm();
    }
};

/// Box bounds [Pa] and [Pa s], applied to G1 and G2, and to eta1 and eta2. A bound left at 0 is
/// derived from the data in the window: moduli in [1e-4 min|G*|, 1e4 max|G*|], viscosities in
/// [1e-4 min(|G*|/w), 1e4 max(|G*|/w)] -- wide enough never to bind for a sensible fit, tight
/// enough to keep the solver out of overflow.
struct BurgersBounds {
    double modulus_min_Pa = 0.0;
    double modulus_max_Pa = 0.0;
    double viscosity_min_Pa_s = 0.0;
    double viscosity_max_Pa_s = 0.0;
};

struct BurgersFitOptions {
    FrequencyWindow window{};   ///< default 0.5-500 rad/s
    BurgersBounds bounds{};     ///< 0 = derived from the data
    int starts = 8;             ///< deterministic multi-start count (>= 1)
    int max_evaluations = 4000; ///< per start
};

/// Per-point misfit of a fit.
struct PointError {
    double omega_rad_s;
    double storage_relative; ///< G'_m/G'_i - 1
    double loss_relative;    ///< G''_m/G''_i - 1
    double dynamic_relative; ///< |G*|_m/|G*|_i - 1
    double phase_error_deg;  ///< delta_m - delta_i
};

struct BurgersFit {
    double temperature_C = 0.0;
    FrequencyWindow window{};
    BurgersElement shear{};          ///< G1, eta1, G2, eta2 (shear, continuum units)
    double objective = 0.0;          ///< chi2 at the solution
    double max_relative_error = 0.0; ///< max over points of |G'_m/G'_i - 1| and |G''_m/G''_i - 1|
    std::vector<PointError> points;
    BurgersBounds bounds{}; ///< the bounds actually used
    bool on_bound = false;  ///< a parameter ended within 1e-6 (in ln) of a bound
    int solver_status = 0;  ///< Eigen LevenbergMarquardtSpace::Status of the best start
    int best_start = 0;
};

namespace detail {

/// The bounded reparameterisation x -> ln p (per component) and its derivative.
struct LogBox {
    Eigen::Vector4d lo, hi;
    Eigen::Vector4d to_log(const Eigen::VectorXd& x) const {
        Eigen::Vector4d q;
        for (int k = 0; k < 4; ++k) q[k] = lo[k] + (hi[k] - lo[k]) * 0.5 * (1.0 + std::sin(x[k]));
        return q;
    }
    Eigen::Vector4d slope(const Eigen::VectorXd& x) const {
        Eigen::Vector4d d;
        for (int k = 0; k < 4; ++k) d[k] = (hi[k] - lo[k]) * 0.5 * std::cos(x[k]);
        return d;
    }
    Eigen::VectorXd from_log(const Eigen::Vector4d& q) const {
        Eigen::VectorXd x(4);
        for (int k = 0; k < 4; ++k) {
            const double s = 2.0 * (q[k] - lo[k]) / (hi[k] - lo[k]) - 1.0;
            x[k] = std::asin(std::clamp(s, -1.0 + 1e-12, 1.0 - 1e-12));
        }
        return x;
    }
};

/// BurgersResiduals seen through LogBox: what the solver minimises.
struct BoundedResiduals {
    using Scalar = double;
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    const BurgersResiduals* f;
    LogBox box;
    int inputs() const { return 4; }
    int values() const { return f->values(); }
    int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
        return (*f)(Eigen::VectorXd(box.to_log(x)), r);
    }
    int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) const {
        f->df(Eigen::VectorXd(box.to_log(x)), jac);
        jac = jac * box.slope(x).asDiagonal();
        return 0;
    }
};

/// Component k of the Halton point n in bases 2, 3, 5, 7, in [0, 1).
inline double halton(int n, int k) {
    constexpr int base[4] = {2, 3, 5, 7};
    double f = 1.0, r = 0.0;
    for (int i = n; i > 0; i /= base[k]) {
        f /= base[k];
        r += f * (i % base[k]);
    }
    return r;
}

} // namespace detail

/// The residual functor for an isotherm restricted to a window (>= 3 points required).
inline BurgersResiduals residuals_in_window(const Isotherm& iso, const FrequencyWindow& w) {
    w.validate();
    const Isotherm in = select(iso, w);
    if (in.size() < 3)
        throw input_error(viscodem::detail::concat(
            "Burgers fit at ", iso.temperature_C, " degC: ", in.size(), " point(s) in the window [",
            w.lo_rad_s, ", ", w.hi_rad_s, "] rad/s, at least 3 are needed"));
    for (std::size_t i = 0; i < in.size(); ++i) {
        require_positive("angular frequency [rad/s]", in.omega[i]);
        require_positive("storage modulus G' [Pa]", in.storage[i]);
        require_positive("loss modulus G'' [Pa]", in.loss[i]);
    }
    return {in.omega, in.storage, in.loss};
}

/// Per-point errors, the largest relative error and the objective of parameters e on data f.
inline void evaluate_fit(const BurgersResiduals& f, BurgersFit& fit) {
    fit.points.clear();
    fit.max_relative_error = 0.0;
    for (std::size_t i = 0; i < f.omega.size(); ++i) {
        const std::complex<double> g = burgers::complex_modulus(fit.shear, f.omega[i]);
        const std::complex<double> m(f.storage[i], f.loss[i]);
        PointError p{f.omega[i], g.real() / f.storage[i] - 1.0, g.imag() / f.loss[i] - 1.0,
                     std::abs(g) / std::abs(m) - 1.0,
                     (std::arg(g) - std::arg(m)) * 180.0 / std::numbers::pi};
        fit.max_relative_error = std::max(
            {fit.max_relative_error, std::abs(p.storage_relative), std::abs(p.loss_relative)});
        fit.points.push_back(p);
    }
    fit.objective = f.objective(fit.shear);
}

/// Fits (G1, eta1, G2, eta2) to one isotherm over options.window.
inline BurgersFit fit_burgers(const Isotherm& iso, const BurgersFitOptions& opt = {}) {
    if (opt.starts < 1)
        throw input_error(viscodem::detail::concat("fit starts must be >= 1, got ", opt.starts));
    if (opt.max_evaluations < 10)
        throw input_error(viscodem::detail::concat("fit max evaluations must be >= 10, got ",
                                                   opt.max_evaluations));
    const BurgersResiduals f = residuals_in_window(iso, opt.window);
    const std::size_t n = f.omega.size();

    // Data scales for the bounds and the first guess (docs/calibration.md).
    double gmin = INFINITY, gmax = 0.0, vmin = INFINITY, vmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double g = std::hypot(f.storage[i], f.loss[i]);
        gmin = std::min(gmin, g), gmax = std::max(gmax, g);
        vmin = std::min(vmin, g / f.omega[i]), vmax = std::max(vmax, g / f.omega[i]);
    }
    BurgersBounds b = opt.bounds;
    if (b.modulus_min_Pa == 0.0) b.modulus_min_Pa = 1e-4 * gmin;
    if (b.modulus_max_Pa == 0.0) b.modulus_max_Pa = 1e4 * gmax;
    if (b.viscosity_min_Pa_s == 0.0) b.viscosity_min_Pa_s = 1e-4 * vmin;
    if (b.viscosity_max_Pa_s == 0.0) b.viscosity_max_Pa_s = 1e4 * vmax;
    require_positive("lower modulus bound [Pa]", b.modulus_min_Pa);
    require_positive("lower viscosity bound [Pa s]", b.viscosity_min_Pa_s);
    if (!(b.modulus_max_Pa > b.modulus_min_Pa) || !(b.viscosity_max_Pa_s > b.viscosity_min_Pa_s))
        throw input_error(viscodem::detail::concat(
            "Burgers bounds: upper must exceed lower (moduli [", b.modulus_min_Pa, ", ",
            b.modulus_max_Pa, "] Pa, viscosities [", b.viscosity_min_Pa_s, ", ",
            b.viscosity_max_Pa_s, "] Pa s)"));
    detail::LogBox box;
    box.lo = {std::log(b.modulus_min_Pa), std::log(b.viscosity_min_Pa_s),
              std::log(b.modulus_min_Pa), std::log(b.viscosity_min_Pa_s)};
    box.hi = {std::log(b.modulus_max_Pa), std::log(b.viscosity_max_Pa_s),
              std::log(b.modulus_max_Pa), std::log(b.viscosity_max_Pa_s)};

    const double g_hi = std::hypot(f.storage[n - 1], f.loss[n - 1]);
    const double w_mid = std::sqrt(f.omega.front() * f.omega.back());
    const Eigen::Vector4d guess = {std::log(2.0 * g_hi),
                                   std::log(10.0 * f.loss.front() / f.omega.front()),
                                   std::log(g_hi), std::log(g_hi / w_mid)};

    detail::BoundedResiduals bf{&f, box};
    BurgersFit best;
    double best_obj = INFINITY;
    for (int s = 0; s < opt.starts; ++s) {
        // Start 0 is the guess; the others spread +-1 decade around it on a Halton pattern.
        Eigen::Vector4d q = guess;
        for (int k = 0; k < 4 && s > 0; ++k)
            q[k] += std::log(10.0) * (2.0 * detail::halton(s, k) - 1.0);
        for (int k = 0; k < 4; ++k) q[k] = std::clamp(q[k], box.lo[k], box.hi[k]);
        Eigen::VectorXd x = box.from_log(q);
        Eigen::LevenbergMarquardt<detail::BoundedResiduals> lm(bf);
        lm.parameters.maxfev = opt.max_evaluations;
        lm.parameters.xtol = 1e-13;
        lm.parameters.ftol = 1e-15;
        const auto status = lm.minimize(x);
        const BurgersElement e = burgers_from_log(box.to_log(x));
        const double obj = f.objective(e);
        if (std::isfinite(obj) && obj < best_obj) {
            best_obj = obj;
            best.shear = e;
            best.solver_status = static_cast<int>(status);
            best.best_start = s;
            const Eigen::Vector4d lq = box.to_log(x);
            best.on_bound = false;
            for (int k = 0; k < 4; ++k)
                if (lq[k] - box.lo[k] < 1e-6 || box.hi[k] - lq[k] < 1e-6) best.on_bound = true;
        }
    }
    if (!std::isfinite(best_obj))
        throw input_error(viscodem::detail::concat("Burgers fit at ", iso.temperature_C,
                                                   " degC: no start gave a finite objective"));
    best.temperature_C = iso.temperature_C;
    best.window = opt.window;
    best.bounds = b;
    evaluate_fit(f, best);
    return best;
}

} // namespace viscodem::calibrate
