#pragma once
// Time-temperature superposition (PHYSICS.md section 5): shift factors a_T (reduced frequency
// w_r = a_T w) found by collapsing the isotherms onto one smooth master model, and Burgers
// parameters at any temperature inside the data's range.
//
// Method (section 5.2): the Christensen-Anderson (CA) model |G*|(w_r), delta(w_r) (section 5.3) is
// fitted jointly with the shift factors by Levenberg-Marquardt (Eigen, central-difference
// Jacobian) on the residuals ln(G'_m/G'_i), ln(G''_m/G''_i) of every point of every isotherm --
// the log form of the Baumgaertel-Winter objective, matched to log-normal scatter. The shift is
//   free       one log10 a_T per isotherm (a_T = 1 at the reference isotherm),
//   arrhenius  log10 a_T = Ea / (ln 10 R) (1/T - 1/T_r),
//   wlf        log10 a_T = -C1 (T - T_r) / (C2 + T - T_r).
// The free fit starts from pairwise overlap of neighbouring isotherms; its shifts then seed the
// Arrhenius and WLF fits (linear least squares), which are refined jointly with CA again.
//
// Burgers parameters at temperature T (no isotherm needed at T):
//   auto m = calibrate::fit_master_curve(data, calibrate::ShiftForm::arrhenius, 10.0);
//   auto fit = calibrate::burgers_at_temperature(m, -30.0, {10.0, 100.0});
// builds G', G'' at T from the master model on a log grid inside the window and fits Burgers there
// (burgers_fit.hpp). burgers_from_nearest_isotherm() fits the measured isotherm nearest T instead.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "viscodem/calibrate/burgers_fit.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem::calibrate {

inline constexpr double gas_constant = 8.314462618; ///< R [J/(mol K)]
inline constexpr double zero_celsius_K = 273.15;

/// Christensen-Anderson master model (PHYSICS.md 5.3) at the reference temperature.
struct ChristensenAnderson {
    double glassy_modulus_Pa = 1e9; ///< G_g
    double crossover_rad_s = 1.0;   ///< w_c at the reference temperature
    double rheological_index = 2.0; ///< R [-]

    /// G* = |G*| (cos delta + i sin delta) at reduced angular frequency w_r [rad/s].
    std::complex<double> modulus(double omega_reduced) const {
        const double b = std::log10(2.0) / rheological_index;
        const double g = glassy_modulus_Pa *
                         std::pow(1.0 + std::pow(crossover_rad_s / omega_reduced, b), -1.0 / b);
        const double delta =
            0.5 * std::numbers::pi / (1.0 + std::pow(omega_reduced / crossover_rad_s, b));
        return std::polar(g, delta);
    }
};

enum class ShiftForm { free, arrhenius, wlf };

inline ShiftForm parse_shift_form(std::string_view s) {
    if (s == "free") return ShiftForm::free;
    if (s == "arrhenius") return ShiftForm::arrhenius;
    if (s == "wlf") return ShiftForm::wlf;
    throw input_error(
        detail::concat("shift form must be \"free\", \"arrhenius\" or \"wlf\", got \"", s, "\""));
}
inline const char* name(ShiftForm f) {
    return f == ShiftForm::free ? "free" : f == ShiftForm::arrhenius ? "arrhenius" : "wlf";
}

/// log10 a_T(T) in one of the three forms.
struct ShiftFactors {
    ShiftForm form = ShiftForm::arrhenius;
    double reference_temperature_C = 10.0;
    std::vector<double> temperatures_C;       ///< isotherms (free form: where log10_aT is given)
    std::vector<double> log10_aT;             ///< free form: per isotherm
    double activation_energy_J_per_mol = 0.0; ///< arrhenius
    double wlf_c1 = 0.0;                      ///< wlf [-]
    double wlf_c2_K = 0.0;                    ///< wlf [K]

    /// Free form between isotherms: linear in 1/T (exact for Arrhenius-like data); outside the
    /// isotherms' range it is an error, not an extrapolation.
    double log10_at(double T_C) const {
        const double Tr = reference_temperature_C;
        switch (form) {
        case ShiftForm::arrhenius:
            return activation_energy_J_per_mol / (std::numbers::ln10 * gas_constant) *
                   (1.0 / (T_C + zero_celsius_K) - 1.0 / (Tr + zero_celsius_K));
        case ShiftForm::wlf:
            return -wlf_c1 * (T_C - Tr) / (wlf_c2_K + T_C - Tr);
        case ShiftForm::free:
            break;
        }
        const auto& T = temperatures_C;
        if (T.empty() || T_C < T.front() - 1e-9 || T_C > T.back() + 1e-9)
            throw input_error(detail::concat("free shift factors: temperature ", T_C,
                                             " degC is outside the isotherms' range"));
        std::size_t k = 0;
        while (k + 2 < T.size() && T_C > T[k + 1]) ++k;
        if (T.size() == 1) return log10_aT[0];
        const double x = 1.0 / (T_C + zero_celsius_K), x0 = 1.0 / (T[k] + zero_celsius_K),
                     x1 = 1.0 / (T[k + 1] + zero_celsius_K);
        return log10_aT[k] + (log10_aT[k + 1] - log10_aT[k]) * (x - x0) / (x1 - x0);
    }
};

struct MasterCurve {
    ChristensenAnderson model;
    ShiftFactors shift;
    double min_temperature_C = 0.0, max_temperature_C = 0.0; ///< range of the fitted data
    double rms_log_residual = 0.0; ///< sqrt(mean of ln(G'_m/G'_i)^2 and ln(G''_m/G''_i)^2)
    std::size_t points = 0;
    int solver_status = 0;

    /// G*(w, T) = CA(a_T w).
    std::complex<double> modulus(double omega, double T_C) const {
        return model.modulus(std::pow(10.0, shift.log10_at(T_C)) * omega);
    }
};

namespace internal {

/// Residuals ln(G'_m/G'_i), ln(G''_m/G''_i) of CA + shift, parameters
///   [ln G_g, ln w_c, ln R, shift...]:
///   free: log10 a_T of every isotherm but the reference; arrhenius: Ea / 1e5 J/mol;
///   wlf: C1, ln(C2 - C2_min) with C2_min = T_r - T_min so the denominator stays positive.
struct MasterResiduals {
    using Scalar = double;
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

    const DsrData* data = nullptr;
    ShiftForm form = ShiftForm::free;
    double Tr = 10.0;
    std::size_t ref = 0; ///< reference isotherm (free form)
    int n_values = 0;

    int inputs() const {
        const int n = static_cast<int>(data->isotherms.size());
        return 3 + (form == ShiftForm::free ? n - 1 : form == ShiftForm::arrhenius ? 1 : 2);
    }
    int values() const { return n_values; }
    double c2_min() const { return Tr - data->min_temperature_C(); }

    MasterCurve unpack(const Eigen::VectorXd& p) const {
        MasterCurve m;
        m.model = {std::exp(p[0]), std::exp(p[1]), std::exp(p[2])};
        m.shift.form = form;
        m.shift.reference_temperature_C = Tr;
        for (const auto& iso : data->isotherms) m.shift.temperatures_C.push_back(iso.temperature_C);
        if (form == ShiftForm::free) {
            int k = 3;
            for (std::size_t j = 0; j < data->isotherms.size(); ++j)
                m.shift.log10_aT.push_back(j == ref ? 0.0 : p[k++]);
        } else if (form == ShiftForm::arrhenius) {
            m.shift.activation_energy_J_per_mol = 1e5 * p[3];
        } else {
            m.shift.wlf_c1 = p[3];
            m.shift.wlf_c2_K = c2_min() + std::exp(p[4]);
        }
        if (form != ShiftForm::free)
            for (double T : m.shift.temperatures_C) m.shift.log10_aT.push_back(m.shift.log10_at(T));
        m.min_temperature_C = data->min_temperature_C();
        m.max_temperature_C = data->max_temperature_C();
        return m;
    }
    int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
        const MasterCurve m = unpack(p);
        int i = 0;
        for (std::size_t j = 0; j < data->isotherms.size(); ++j) {
            const auto& iso = data->isotherms[j];
            const double a = std::pow(10.0, m.shift.log10_aT[j]);
            for (std::size_t k = 0; k < iso.size(); ++k) {
                const std::complex<double> g = m.model.modulus(a * iso.omega[k]);
                r[i++] = std::log(g.real() / iso.storage[k]);
                r[i++] = std::log(g.imag() / iso.loss[k]);
            }
        }
        for (int k = 0; k < r.size(); ++k)
            if (!std::isfinite(r[k])) r[k] = 1e3; // pushes the solver back out of overflow
        return 0;
    }
};

/// log10 w at which the piecewise-linear log|G*|(log w) of an isotherm reaches y (linear
/// extrapolation past the ends).
inline double invert_log_modulus(const Isotherm& iso, double y) {
    const std::size_t n = iso.size();
    auto X = [&](std::size_t i) { return std::log10(iso.omega[i]); };
    auto Y = [&](std::size_t i) { return std::log10(std::hypot(iso.storage[i], iso.loss[i])); };
    std::size_t k = 0;
    while (k + 2 < n && y > Y(k + 1)) ++k;
    const double dy = Y(k + 1) - Y(k);
    if (std::abs(dy) < 1e-12) return X(k);
    return X(k) + (X(k + 1) - X(k)) * (y - Y(k)) / dy;
}

inline double fit_lm(MasterResiduals& f, Eigen::VectorXd& p, int* status) {
    Eigen::NumericalDiff<MasterResiduals, Eigen::Central> nd(f);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<MasterResiduals, Eigen::Central>> lm(nd);
    lm.parameters.maxfev = 20000;
    lm.parameters.xtol = 1e-12;
    lm.parameters.ftol = 1e-14;
    *status = static_cast<int>(lm.minimize(p));
    Eigen::VectorXd r(f.values());
    f(p, r);
    return r.squaredNorm();
}

} // namespace internal

/// Collapses the isotherms of `data` at `reference_temperature_C` with the shift in `form`.
/// The free form needs an isotherm at the reference temperature.
inline MasterCurve fit_master_curve(const DsrData& unsorted, ShiftForm form,
                                    double reference_temperature_C) {
    DsrData data = unsorted;
    std::sort(
        data.isotherms.begin(), data.isotherms.end(),
        [](const Isotherm& a, const Isotherm& b) { return a.temperature_C < b.temperature_C; });
    const auto& isos = data.isotherms;
    require(isos.size() >= 2, "master curve: at least 2 isotherms are needed");
    require_finite("reference temperature [degC]", reference_temperature_C);
    std::size_t ref = 0;
    for (std::size_t j = 0; j < isos.size(); ++j)
        if (std::abs(isos[j].temperature_C - reference_temperature_C) <
            std::abs(isos[ref].temperature_C - reference_temperature_C))
            ref = j;
    if (std::abs(isos[ref].temperature_C - reference_temperature_C) > 1e-9)
        throw input_error(detail::concat(
            "master curve: reference temperature ", reference_temperature_C,
            " degC must be one of the isotherms (nearest: ", isos[ref].temperature_C, " degC)"));

    // Free shifts from pairwise overlap, outward from the reference isotherm.
    std::vector<double> s(isos.size(), 0.0);
    auto place = [&](std::size_t a, std::size_t b) {
        const auto& A = isos[a];
        const auto& B = isos[b];
        double ymin = INFINITY, ymax = -INFINITY;
        for (std::size_t i = 0; i < A.size(); ++i) {
            const double y = std::log10(std::hypot(A.storage[i], A.loss[i]));
            ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
        double sum = 0.0, sum_all = 0.0;
        int n = 0;
        for (std::size_t i = 0; i < B.size(); ++i) {
            const double y = std::log10(std::hypot(B.storage[i], B.loss[i]));
            const double d = internal::invert_log_modulus(A, y) + s[a] - std::log10(B.omega[i]);
            sum_all += d;
            if (y >= ymin && y <= ymax) sum += d, ++n;
        }
        s[b] = n > 0 ? sum / n : sum_all / static_cast<double>(B.size());
    };
    for (std::size_t j = ref + 1; j < isos.size(); ++j) place(j - 1, j);
    for (std::size_t j = ref; j-- > 0;) place(j + 1, j);

    // CA start: G_g = 10 max|G*|; R from |G*| and delta (PHYSICS.md 5.3); w_c from delta.
    double gmax = 0.0;
    for (const auto& iso : isos)
        for (std::size_t i = 0; i < iso.size(); ++i)
            gmax = std::max(gmax, std::hypot(iso.storage[i], iso.loss[i]));
    const double Gg = 10.0 * gmax;
    std::vector<double> Rs, wcs;
    for (std::size_t j = 0; j < isos.size(); ++j)
        for (std::size_t i = 0; i < isos[j].size(); ++i) {
            const double g = std::hypot(isos[j].storage[i], isos[j].loss[i]);
            const double d =
                std::atan2(isos[j].loss[i], isos[j].storage[i]) * 180.0 / std::numbers::pi;
            if (d > 10.0 && d < 80.0)
                Rs.push_back(std::log10(2.0) * std::log10(g / Gg) / std::log10(1.0 - d / 90.0));
        }
    std::sort(Rs.begin(), Rs.end());
    const double R0 = Rs.empty() ? 2.0 : std::clamp(Rs[Rs.size() / 2], 0.3, 10.0);
    const double b = std::log10(2.0) / R0;
    for (std::size_t j = 0; j < isos.size(); ++j)
        for (std::size_t i = 0; i < isos[j].size(); ++i) {
            const double d =
                std::atan2(isos[j].loss[i], isos[j].storage[i]) * 180.0 / std::numbers::pi;
            if (d > 5.0 && d < 85.0)
                wcs.push_back(std::log10(isos[j].omega[i]) + s[j] - std::log10(90.0 / d - 1.0) / b);
        }
    std::sort(wcs.begin(), wcs.end());
    // No phase angle in range: put the crossover a decade above the stiffest reduced point.
    double wc0 = 0.0;
    if (!wcs.empty()) {
        wc0 = wcs[wcs.size() / 2];
    } else {
        wc0 = -INFINITY;
        for (std::size_t j = 0; j < isos.size(); ++j)
            wc0 = std::max(wc0, std::log10(isos[j].omega.back()) + s[j] + 1.0);
    }

    internal::MasterResiduals f;
    f.data = &data;
    f.Tr = reference_temperature_C;
    f.ref = ref;
    for (const auto& iso : isos) f.n_values += 2 * static_cast<int>(iso.size());

    f.form = ShiftForm::free;
    Eigen::VectorXd p(f.inputs());
    p[0] = std::log(Gg), p[1] = wc0 * std::numbers::ln10, p[2] = std::log(R0);
    for (std::size_t j = 0, k = 3; j < isos.size(); ++j)
        if (j != ref) p[k++] = s[j];
    int status = 0;
    double chi2 = internal::fit_lm(f, p, &status);
    MasterCurve m = f.unpack(p);

    if (form != ShiftForm::free) {
        const auto free_shift = m.shift;
        f.form = form;
        Eigen::VectorXd q(f.inputs());
        q.head(3) = p.head(3);
        const double Tr_K = reference_temperature_C + zero_celsius_K;
        if (form == ShiftForm::arrhenius) {
            double sxy = 0.0, sxx = 0.0;
            for (std::size_t j = 0; j < isos.size(); ++j) {
                const double x = 1.0 / (isos[j].temperature_C + zero_celsius_K) - 1.0 / Tr_K;
                sxy += x * free_shift.log10_aT[j], sxx += x * x;
            }
            q[3] = sxy / sxx * std::numbers::ln10 * gas_constant / 1e5;
        } else {
            // (T - Tr)/log a_T = -C2/C1 - (T - Tr)/C1: a straight line in T - Tr.
            double sx = 0, sy = 0, sxx = 0, sxy = 0;
            int n = 0;
            for (std::size_t j = 0; j < isos.size(); ++j) {
                if (j == ref || std::abs(free_shift.log10_aT[j]) < 1e-9) continue;
                const double x = isos[j].temperature_C - reference_temperature_C;
                const double y = x / free_shift.log10_aT[j];
                sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
            }
            double c1 = 19.0, c2 = 92.0; // SHRP values if the line is degenerate
            const double den = n * sxx - sx * sx;
            if (n >= 2 && std::abs(den) > 1e-12) {
                const double slope = (n * sxy - sx * sy) / den, icpt = (sy - slope * sx) / n;
                if (slope < 0.0) c1 = -1.0 / slope, c2 = -icpt * c1;
            }
            q[3] = c1;
            q[4] = std::log(std::max(c2 - f.c2_min(), 1.0));
        }
        chi2 = internal::fit_lm(f, q, &status);
        m = f.unpack(q);
    }
    m.points = static_cast<std::size_t>(f.n_values / 2);
    m.rms_log_residual = std::sqrt(chi2 / f.n_values);
    m.solver_status = status;
    return m;
}

/// The master model's G', G'' at temperature T on `points_per_decade` log-spaced frequencies
/// spanning the window (both ends included).
inline Isotherm master_isotherm(const MasterCurve& m, double T_C, const FrequencyWindow& w,
                                int points_per_decade = 10) {
    w.validate();
    if (points_per_decade < 1)
        throw input_error(
            detail::concat("points per decade must be >= 1, got ", points_per_decade));
    if (!(T_C >= m.min_temperature_C - 1e-9 && T_C <= m.max_temperature_C + 1e-9))
        throw input_error(detail::concat("temperature ", T_C, " degC is outside the data's range [",
                                         m.min_temperature_C, ", ", m.max_temperature_C, "] degC"));
    const double decades = std::log10(w.hi_rad_s / w.lo_rad_s);
    const int n = std::max(3, static_cast<int>(std::ceil(decades * points_per_decade)) + 1);
    Isotherm iso;
    iso.temperature_C = T_C;
    for (int i = 0; i < n; ++i) {
        const double omega = w.lo_rad_s * std::pow(w.hi_rad_s / w.lo_rad_s, double(i) / (n - 1));
        const std::complex<double> g = m.modulus(omega, T_C);
        iso.omega.push_back(omega);
        iso.storage.push_back(g.real());
        iso.loss.push_back(g.imag());
    }
    return iso;
}

/// Burgers parameters at temperature T over window w, fitted to the master curve at T (any T in
/// the data's range). The objective and errors are against the master model, not measurements.
inline BurgersFit burgers_at_temperature(const MasterCurve& m, double T_C, const FrequencyWindow& w,
                                         BurgersFitOptions opt = {}, int points_per_decade = 10) {
    opt.window = w;
    return fit_burgers(master_isotherm(m, T_C, w, points_per_decade), opt);
}

/// Burgers parameters fitted to the measured isotherm nearest T, over window w.
inline BurgersFit burgers_from_nearest_isotherm(const DsrData& data, double T_C,
                                                const FrequencyWindow& w,
                                                BurgersFitOptions opt = {}) {
    opt.window = w;
    return fit_burgers(data.nearest(T_C), opt);
}

} // namespace viscodem::calibrate
