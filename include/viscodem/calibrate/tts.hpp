#pragma once
// Time-temperature superposition (docs/calibration.md): shift factors a_T (reduced frequency
// w_r = a_T w) found by collapsing the isotherms onto one smooth master model, and Burgers
// parameters at any temperature inside the data's range.
//
// Method: the Christensen-Anderson (CA) model |G*|(w_r), delta(w_r) is
// fitted jointly with the shift factors by Levenberg-Marquardt (Eigen, central-difference
// Jacobian) on the residuals ln(G'_m/G'_i), ln(G''_m/G''_i) of every point of every isotherm --
// the log form of the Baumgaertel-Winter objective, matched to log-normal scatter. The shift is
//   free       one log10 a_T per isotherm (a_T = 1 at the reference isotherm),
//   arrhenius  log10 a_T = Ea / (ln 10 R) (1/T - 1/T_r),
//   wlf        log10 a_T = -C1 (T - T_r) / (C2 + T - T_r),
//   vft        log10 a_T = B / (T - T_inf) - B / (T_r - T_inf)   (Vogel-Fulcher-Tammann).
// WLF and VFT are one family written two ways (C2 = T_r - T_inf, C1 = B / C2); both are offered
// because rheologists know WLF and viscosity data are fitted with VFT, and the fits coincide.
// The free fit starts from pairwise overlap of neighbouring isotherms; its shifts then seed the
// closed forms (linear least squares), which are refined jointly with CA again.
//
// Burgers parameters for the temperatures a study asks for:
//   auto set = calibrate::fit_master_curves(data);     // every form, reference mid-range
//   const auto& m = set.best_closed_form();           // lowest rms residual
//   auto p = calibrate::burgers_for_temperature(data, m, -30.0, {10.0, 100.0});
// At an isotherm's temperature p.fit is that isotherm's own fit (what the oil-sand paper does);
// between isotherms it is the fit to the master model there (burgers_at_temperature).
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <optional>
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

/// Christensen-Anderson master model at the reference temperature (docs/calibration.md).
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

enum class ShiftForm { free, arrhenius, wlf, vft };
inline constexpr ShiftForm all_shift_forms[] = {ShiftForm::free, ShiftForm::arrhenius,
                                                ShiftForm::wlf, ShiftForm::vft};

inline const char* name(ShiftForm f) {
    switch (f) {
    case ShiftForm::free:
        return "free";
    case ShiftForm::arrhenius:
        return "arrhenius";
    case ShiftForm::wlf:
        return "wlf";
    case ShiftForm::vft:
        return "vft";
    }
    return "?";
}
inline ShiftForm parse_shift_form(std::string_view s) {
    for (ShiftForm f : all_shift_forms)
        if (s == name(f)) return f;
    throw input_error(viscodem::detail::concat(
        "shift form must be \"free\", \"arrhenius\", \"wlf\" or \"vft\", got \"", s, "\""));
}
/// A shift choice as configs write it: one form, or "best" (std::nullopt), the closed form whose
/// collapsed master curve has the smallest residual.
inline std::optional<ShiftForm> parse_shift_choice(std::string_view s) {
    if (s == "best") return std::nullopt;
    if (s == "free" || s == "arrhenius" || s == "wlf" || s == "vft") return parse_shift_form(s);
    throw input_error(viscodem::detail::concat(
        "shift must be \"best\", \"free\", \"arrhenius\", \"wlf\" or \"vft\", got \"", s, "\""));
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
    double vft_b_K = 0.0;                     ///< vft B [K]
    double vft_t_inf_C = 0.0;                 ///< vft T_inf [degC]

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
        case ShiftForm::vft:
            return vft_b_K / (T_C - vft_t_inf_C) - vft_b_K / (Tr - vft_t_inf_C);
        case ShiftForm::free:
            break;
        }
        const auto& T = temperatures_C;
        if (T.empty() || T_C < T.front() - 1e-9 || T_C > T.back() + 1e-9)
            throw input_error(viscodem::detail::concat("free shift factors: temperature ", T_C,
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
    /// The zero-shear viscosity the master model implies: CA tends to G'' = G_g w_r / w_c at low
    /// reduced frequency, so eta0(T) = G_g a_T / w_c. A closed-form shift extrapolates outside the
    /// data's range (say so where it is used); the free form refuses to.
    double zero_shear_viscosity(double T_C) const {
        return model.glassy_modulus_Pa * std::pow(10.0, shift.log10_at(T_C)) /
               model.crossover_rad_s;
    }
};

namespace detail {

/// Residuals ln(G'_m/G'_i), ln(G''_m/G''_i) of CA + shift, parameters
///   [ln G_g, ln w_c, ln R, shift...]:
///   free: log10 a_T of every isotherm but the reference; arrhenius: Ea / 1e5 J/mol;
///   wlf: C1, ln(C2 - C2_min) with C2_min = T_r - T_min so the denominator stays positive;
///   vft: B / 1e3 K, ln(T_min - T_inf) so T_inf stays below the coldest isotherm.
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
        const int shift = form == ShiftForm::free ? n - 1 : form == ShiftForm::arrhenius ? 1 : 2;
        return 3 + shift;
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
        } else if (form == ShiftForm::wlf) {
            m.shift.wlf_c1 = p[3];
            m.shift.wlf_c2_K = c2_min() + std::exp(p[4]);
        } else {
            m.shift.vft_b_K = 1e3 * p[3];
            m.shift.vft_t_inf_C = data->min_temperature_C() - std::exp(p[4]);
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

} // namespace detail

/// The isotherm nearest the middle of the data's temperature range (ties: the colder one): a
/// reference that keeps the shifts of both ends small.
inline double default_reference_temperature(const DsrData& data) {
    require(!data.isotherms.empty(), "master curve: no isotherms");
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& iso : data.isotherms)
        lo = std::min(lo, iso.temperature_C), hi = std::max(hi, iso.temperature_C);
    const double mid = 0.5 * (lo + hi);
    double best = data.isotherms.front().temperature_C;
    for (const auto& iso : data.isotherms) {
        const double d = std::abs(iso.temperature_C - mid), db = std::abs(best - mid);
        if (d < db || (d == db && iso.temperature_C < best)) best = iso.temperature_C;
    }
    return best;
}

/// Collapses the isotherms of `data` at `reference_temperature_C` with the shift in `form`.
/// The reference must be one of the isotherms (the free form pins a_T = 1 there).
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
        throw input_error(viscodem::detail::concat(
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
            const double d = detail::invert_log_modulus(A, y) + s[a] - std::log10(B.omega[i]);
            sum_all += d;
            if (y >= ymin && y <= ymax) sum += d, ++n;
        }
        s[b] = n > 0 ? sum / n : sum_all / static_cast<double>(B.size());
    };
    for (std::size_t j = ref + 1; j < isos.size(); ++j) place(j - 1, j);
    for (std::size_t j = ref; j-- > 0;) place(j + 1, j);

    // CA start: G_g = 10 max|G*|; R from |G*| and delta (docs/calibration.md); w_c from delta.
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

    detail::MasterResiduals f;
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
    double chi2 = detail::fit_lm(f, p, &status);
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
            // (T - Tr)/log a_T = -C2/C1 - (T - Tr)/C1: a straight line in T - Tr, for WLF and
            // for VFT (C2 = Tr - T_inf, B = C1 C2).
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
            c2 = std::max(c2, f.c2_min() + 1.0);
            if (form == ShiftForm::wlf) {
                q[3] = c1;
                q[4] = std::log(c2 - f.c2_min());
            } else {
                q[3] = c1 * c2 / 1e3;
                q[4] = std::log(c2 - f.c2_min()); // T_min - T_inf = C2 - (Tr - T_min)
            }
        }
        chi2 = detail::fit_lm(f, q, &status);
        m = f.unpack(q);
    }
    m.points = static_cast<std::size_t>(f.n_values / 2);
    m.rms_log_residual = std::sqrt(chi2 / f.n_values);
    m.solver_status = status;
    return m;
}

/// Every shift form fitted at one reference, so a user sees which collapses the data best.
struct MasterCurveSet {
    double reference_temperature_C = 0.0;
    std::vector<MasterCurve> fits; ///< in the order of all_shift_forms

    const MasterCurve& of(ShiftForm f) const {
        for (const auto& m : fits)
            if (m.shift.form == f) return m;
        throw input_error(
            viscodem::detail::concat("master curve: no fit with the ", name(f), " shift"));
    }
    /// The closed form (arrhenius, wlf, vft) with the smallest rms residual; the first listed wins
    /// a tie within 1e-9 relative, so WLF and VFT, which coincide, do not flip with round-off.
    const MasterCurve& best_closed_form() const {
        const MasterCurve* best = nullptr;
        for (const auto& m : fits) {
            if (m.shift.form == ShiftForm::free || !converged(m)) continue;
            if (!best || m.rms_log_residual < best->rms_log_residual * (1.0 - 1e-9)) best = &m;
        }
        require(best != nullptr,
                "master curve: no closed-form shift fitted the data to a finite residual");
        return *best;
    }
    /// A choice as parse_shift_choice gives it: one form, or the best closed form. A chosen form
    /// whose fit did not converge to finite values is refused, not used.
    const MasterCurve& chosen(std::optional<ShiftForm> choice) const {
        if (!choice) return best_closed_form();
        const MasterCurve& m = of(*choice);
        if (!converged(m))
            throw result_error(viscodem::detail::concat("master curve with the ", name(*choice),
                                                        " shift: the fit did not converge (rms log "
                                                        "residual ",
                                                        m.rms_log_residual, ")"));
        return m;
    }
    /// The fit came to a finite residual and finite model parameters.
    static bool converged(const MasterCurve& m) {
        return std::isfinite(m.rms_log_residual) && std::isfinite(m.model.glassy_modulus_Pa) &&
               std::isfinite(m.model.crossover_rad_s) && std::isfinite(m.model.rheological_index);
    }
};

/// Fits every shift form at `reference_temperature_C` (default: default_reference_temperature).
inline MasterCurveSet fit_master_curves(const DsrData& data,
                                        std::optional<double> reference_temperature_C = {}) {
    MasterCurveSet set;
    set.reference_temperature_C =
        reference_temperature_C ? *reference_temperature_C : default_reference_temperature(data);
    for (ShiftForm f : all_shift_forms)
        set.fits.push_back(fit_master_curve(data, f, set.reference_temperature_C));
    return set;
}

/// The master model's G', G'' at temperature T on `points_per_decade` log-spaced frequencies
/// spanning the window (both ends included).
inline Isotherm master_isotherm(const MasterCurve& m, double T_C, const FrequencyWindow& w,
                                int points_per_decade = 10) {
    w.validate();
    if (points_per_decade < 1)
        throw input_error(
            viscodem::detail::concat("points per decade must be >= 1, got ", points_per_decade));
    if (!(T_C >= m.min_temperature_C - 1e-9 && T_C <= m.max_temperature_C + 1e-9))
        throw input_error(
            viscodem::detail::concat("temperature ", T_C, " degC is outside the data's range [",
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

/// Where the Burgers parameters of a temperature come from.
enum class BurgersSource { isotherm, master_curve };
inline const char* name(BurgersSource s) {
    return s == BurgersSource::isotherm ? "isotherm" : "master_curve";
}

struct TemperatureBurgers {
    double temperature_C = 0.0;
    BurgersSource source = BurgersSource::isotherm;
    BurgersFit fit;
};

/// Burgers parameters at T over window w: at an isotherm's temperature (within 1e-9 degC) the fit
/// to that isotherm's own points, between isotherms the fit to the master model at T. Outside
/// the data's range it is an error naming T and the range: a shift law is not extrapolated into
/// a study's contact parameters.
inline TemperatureBurgers burgers_for_temperature(const DsrData& data, const MasterCurve& m,
                                                  double T_C, const FrequencyWindow& w,
                                                  BurgersFitOptions opt = {},
                                                  int points_per_decade = 10) {
    require_finite("temperature [degC]", T_C);
    require(!data.isotherms.empty(), "Burgers parameters: no isotherms");
    if (!(T_C >= data.min_temperature_C() - 1e-9 && T_C <= data.max_temperature_C() + 1e-9))
        throw input_error(viscodem::detail::concat(
            "temperature ", T_C, " degC is outside the data's range [", data.min_temperature_C(),
            ", ", data.max_temperature_C(), "] degC"));
    TemperatureBurgers out;
    out.temperature_C = T_C;
    const Isotherm& near = data.nearest(T_C);
    if (std::abs(near.temperature_C - T_C) <= 1e-9) {
        opt.window = w;
        out.source = BurgersSource::isotherm;
        out.fit = fit_burgers(near, opt);
    } else {
        out.source = BurgersSource::master_curve;
        out.fit = burgers_at_temperature(m, T_C, w, opt, points_per_decade);
    }
    return out;
}

} // namespace viscodem::calibrate
