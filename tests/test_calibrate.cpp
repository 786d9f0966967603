// Calibration of bitumen Burgers parameters: the fit against data made from known parameters,
// the objective and Jacobian against direct computation, the shift factors against known
// Arrhenius / WLF / VFT shifts, any set of isotherms, the micro-macro relation against the
// oil-sand paper's contact parameters (docs/calibration.md), and bad input.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include "viscodem/calibrate/burgers_fit.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/calibrate/micro_macro.hpp"
#include "viscodem/calibrate/tts.hpp"
#include "viscodem/io/dsr_csv.hpp"

using namespace viscodem;
using namespace viscodem::calibrate;

namespace {
// The oil-sand paper's shear Burgers sets (docs/calibration.md, "contact parameters").
const BurgersElement warm{3.13e7, 7.0e5, 1.02e7, 2.93e5};  // 10 degC
const BurgersElement cold{6.31e8, 3.78e8, 1.79e9, 3.36e7}; // -30 degC

// Portable N(0, 1): mt19937_64 output is fixed by the standard, Box-Muller is written out.
double gauss(std::mt19937_64& g) {
    const double u1 = static_cast<double>(g() >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(g() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Log-spaced points over 0.5-500 rad/s from a Burgers unit, with log-normal scatter.
Isotherm burgers_data(const BurgersElement& e, int n, double scatter = 0.0,
                      std::uint64_t seed = 1) {
    std::mt19937_64 g(seed);
    Isotherm iso;
    for (int i = 0; i < n; ++i) {
        const double w = 0.5 * std::pow(1000.0, double(i) / (n - 1));
        const auto c = burgers::complex_modulus(e, w);
        iso.omega.push_back(w);
        iso.storage.push_back(c.real() * std::exp(scatter * gauss(g)));
        iso.loss.push_back(c.imag() * std::exp(scatter * gauss(g)));
    }
    return iso;
}

double max_param_error(const BurgersElement& a, const BurgersElement& b) {
    return std::max({std::abs(a.maxwell_stiffness / b.maxwell_stiffness - 1.0),
                     std::abs(a.maxwell_viscosity / b.maxwell_viscosity - 1.0),
                     std::abs(a.kelvin_stiffness / b.kelvin_stiffness - 1.0),
                     std::abs(a.kelvin_viscosity / b.kelvin_viscosity - 1.0)});
}

// CA isotherms at the given temperatures, shifted by `shift`, 4 points a decade over 0.005-500.
DsrData ca_data(const ChristensenAnderson& ca, const ShiftFactors& shift,
                std::initializer_list<double> temps, double scatter = 0.0) {
    std::mt19937_64 g(7);
    DsrData d;
    for (double T : temps) {
        Isotherm iso;
        iso.temperature_C = T;
        const double a = std::pow(10.0, shift.log10_at(T));
        for (int i = 0; i <= 20; ++i) {
            const double w = 0.005 * std::pow(10.0, i / 4.0);
            const auto c = ca.modulus(a * w);
            iso.omega.push_back(w);
            iso.storage.push_back(c.real() * std::exp(scatter * gauss(g)));
            iso.loss.push_back(c.imag() * std::exp(scatter * gauss(g)));
        }
        d.isotherms.push_back(iso);
    }
    return d;
}

std::string write_temp(const std::string& name, const std::string& text) {
    const auto p = std::filesystem::temp_directory_path() / ("viscodem_calibrate_" + name);
    std::ofstream(p) << text;
    return p.string();
}

} // namespace

TEST_CASE("noise-free Burgers data: parameters recovered to 1e-4 relative") {
    for (const auto& e : {warm, cold}) {
        const BurgersFit fit = fit_burgers(burgers_data(e, 13)); // default window 0.5-500 rad/s
        CAPTURE(e.maxwell_stiffness);
        CHECK(max_param_error(fit.shear, e) < 1e-4);
        CHECK(fit.objective < 1e-12);
        CHECK(fit.points.size() == 13);
    }
}

TEST_CASE("3 % log-normal scatter: parameters within 5 % (10 noise realisations)") {
    // 31 points over 0.5-500 rad/s; over 50 seeds the worst parameter error is 4.2 %, typical 1 %.
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        CAPTURE(seed);
        const BurgersFit fit = fit_burgers(burgers_data(warm, 31, 0.03, seed));
        CHECK(max_param_error(fit.shear, warm) < 0.05);
    }
}

TEST_CASE("objective, per-point errors and the largest error equal a direct computation") {
    const Isotherm iso = burgers_data(warm, 13, 0.03, 3);
    const BurgersFit fit = fit_burgers(iso);
    double chi2 = 0.0, worst = 0.0;
    REQUIRE(fit.points.size() == iso.size());
    for (std::size_t i = 0; i < iso.size(); ++i) {
        const double rs = burgers::storage_modulus(fit.shear, iso.omega[i]) / iso.storage[i] - 1.0;
        const double rl = burgers::loss_modulus(fit.shear, iso.omega[i]) / iso.loss[i] - 1.0;
        chi2 += rs * rs + rl * rl;
        worst = std::max({worst, std::abs(rs), std::abs(rl)});
        CHECK(fit.points[i].storage_relative == rel_approx(rs).epsilon(1e-12));
        CHECK(fit.points[i].loss_relative == rel_approx(rl).epsilon(1e-12));
    }
    CHECK(fit.objective == rel_approx(chi2).epsilon(1e-12));
    CHECK(fit.max_relative_error == rel_approx(worst).epsilon(1e-12));
    // The fit is a minimum: nudging any parameter by 1 % raises the objective.
    for (int k = 0; k < 4; ++k) {
        Eigen::Vector4d q = log_of(fit.shear);
        q[k] += 0.01;
        CHECK(residuals_in_window(iso, {}).objective(burgers_from_log(q)) > fit.objective);
    }
}

TEST_CASE("analytic Jacobian equals a central finite difference (1e-6 relative)") {
    const Isotherm iso = burgers_data(warm, 13, 0.03, 5);
    const BurgersResiduals f = residuals_in_window(iso, {});
    const Eigen::VectorXd x = log_of({5e7, 2e5, 3e6, 9e5}); // off the data's parameters
    Eigen::MatrixXd J(f.values(), 4), Jfd(f.values(), 4);
    f.df(x, J);
    const double h = 1e-6;
    for (int k = 0; k < 4; ++k) {
        Eigen::VectorXd xp = x, xm = x, rp(f.values()), rm(f.values());
        xp[k] += h, xm[k] -= h;
        f(xp, rp), f(xm, rm);
        Jfd.col(k) = (rp - rm) / (2.0 * h);
    }
    CHECK((J - Jfd).norm() / J.norm() < 1e-6);
    for (int k = 0; k < 4; ++k) CHECK((J.col(k) - Jfd.col(k)).norm() < 1e-6 * J.col(k).norm());
}

TEST_CASE("fitted parameters are positive and inside their bounds; a binding bound holds") {
    const DsrData d = read_dsr_csv(VISCODEM_SOURCE_DIR "/data/bitumen_dsr.csv");
    CHECK(d.isotherms.size() == 6);
    for (const auto& iso : d.isotherms) {
        CHECK(iso.size() == 21);
        const BurgersFit f = fit_burgers(iso);
        const auto& b = f.bounds;
        for (double g : {f.shear.maxwell_stiffness, f.shear.kelvin_stiffness}) {
            CHECK(g > 0.0);
            CHECK(g >= b.modulus_min_Pa);
            CHECK(g <= b.modulus_max_Pa);
        }
        for (double v : {f.shear.maxwell_viscosity, f.shear.kelvin_viscosity}) {
            CHECK(v > 0.0);
            CHECK(v >= b.viscosity_min_Pa_s);
            CHECK(v <= b.viscosity_max_Pa_s);
        }
    }
    // True G1 = 3.13e7 Pa; a ceiling of 2e7 Pa must bind and be kept.
    BurgersFitOptions opt;
    opt.bounds = {1e3, 2e7, 1e2, 1e9};
    const BurgersFit f = fit_burgers(burgers_data(warm, 13), opt);
    CHECK(f.on_bound);
    CHECK(f.shear.maxwell_stiffness <= 2e7 * (1.0 + 1e-12));
    CHECK(f.shear.kelvin_stiffness <= 2e7 * (1.0 + 1e-12));
    CHECK(f.objective > 1e-6); // the bound costs misfit
}

TEST_CASE("a known Arrhenius shift is recovered within 1 % (exact and 3 % scatter)") {
    const ChristensenAnderson ca{1e9, 2e5, 2.0};
    ShiftFactors truth;
    truth.form = ShiftForm::arrhenius;
    truth.reference_temperature_C = 10.0;
    truth.activation_energy_J_per_mol = 150e3;
    for (double scatter : {0.0, 0.03}) {
        CAPTURE(scatter);
        const DsrData d = ca_data(ca, truth, {-30.0, 0.0, 10.0, 30.0, 60.0}, scatter);
        const MasterCurve m = fit_master_curve(d, ShiftForm::arrhenius, 10.0);
        CHECK(m.shift.activation_energy_J_per_mol == rel_approx(150e3).epsilon(0.01));
        CHECK(m.model.rheological_index == rel_approx(2.0).epsilon(0.01));
        if (scatter == 0.0) {
            // Without scatter the master model itself comes back too.
            CHECK(m.rms_log_residual < 1e-6);
            CHECK(m.model.crossover_rad_s == rel_approx(2e5).epsilon(1e-4));
            CHECK(m.model.glassy_modulus_Pa == rel_approx(1e9).epsilon(1e-4));
        }
        // Free shifts: each log10 a_T within 1 % (of a decade, at the reference).
        const MasterCurve mf = fit_master_curve(d, ShiftForm::free, 10.0);
        for (std::size_t j = 0; j < d.isotherms.size(); ++j) {
            const double T = d.isotherms[j].temperature_C;
            CAPTURE(T);
            CHECK(std::abs(mf.shift.log10_aT[j] - truth.log10_at(T)) <
                  0.01 * std::max(1.0, std::abs(truth.log10_at(T))));
        }
    }
}

TEST_CASE("a known WLF shift is recovered within 1 %") {
    const ChristensenAnderson ca{8e8, 5e3, 1.7};
    ShiftFactors truth;
    truth.form = ShiftForm::wlf;
    truth.reference_temperature_C = 10.0;
    truth.wlf_c1 = 19.0, truth.wlf_c2_K = 92.0;
    const DsrData d = ca_data(ca, truth, {-30.0, -10.0, 10.0, 30.0, 50.0});
    const MasterCurve m = fit_master_curve(d, ShiftForm::wlf, 10.0);
    CHECK(m.shift.wlf_c1 == rel_approx(19.0).epsilon(0.01));
    CHECK(m.shift.wlf_c2_K == rel_approx(92.0).epsilon(0.01));
    CHECK(m.model.glassy_modulus_Pa == rel_approx(8e8).epsilon(0.01));
}

TEST_CASE("Burgers at a temperature without an isotherm, from the master curve") {
    const ChristensenAnderson ca{1e9, 2e5, 2.0};
    ShiftFactors truth;
    truth.form = ShiftForm::arrhenius;
    truth.reference_temperature_C = 10.0;
    truth.activation_energy_J_per_mol = 200e3;
    const DsrData d = ca_data(ca, truth, {-30.0, 0.0, 30.0, 10.0}); // unsorted on purpose
    const MasterCurve m = fit_master_curve(d, ShiftForm::arrhenius, 10.0);
    // At -20 degC (no isotherm) the master model is the true CA curve shifted by the true a_T.
    const double T = -20.0, a = std::pow(10.0, truth.log10_at(T));
    for (double w : {10.0, 31.6, 100.0}) {
        const auto g = m.modulus(w, T), g0 = ca.modulus(a * w);
        CHECK(std::abs(g / g0 - 1.0) < 1e-5);
    }
    const BurgersFit f = burgers_at_temperature(m, T, {10.0, 100.0});
    CHECK(f.temperature_C == T);
    CHECK(f.points.size() == 11); // 10 a decade, both ends
    // Its objective is that of a Burgers fit to the true curve at T.
    Isotherm exact;
    for (const auto& p : f.points) {
        const auto g0 = ca.modulus(a * p.omega_rad_s);
        exact.omega.push_back(p.omega_rad_s);
        exact.storage.push_back(g0.real());
        exact.loss.push_back(g0.imag());
    }
    CHECK(residuals_in_window(exact, {10.0, 100.0}).objective(f.shear) ==
          rel_approx(f.objective).epsilon(1e-3));
    CHECK(!error_of([&] { burgers_at_temperature(m, 40.0, {10.0, 100.0}); }).empty());
    // Free shifts interpolate linearly in 1/T: exact for an Arrhenius shift.
    const MasterCurve mf = fit_master_curve(d, ShiftForm::free, 10.0);
    CHECK(mf.shift.log10_at(T) == rel_approx(truth.log10_at(T)).epsilon(1e-4));
    CHECK(error_of([&] { fit_master_curve(d, ShiftForm::free, 5.0); }).find("5") !=
          std::string::npos);
}

TEST_CASE("a known VFT shift is recovered within 1 %; WLF is the same family") {
    const ChristensenAnderson ca{1e9, 2e5, 2.0};
    ShiftFactors truth;
    truth.form = ShiftForm::vft;
    truth.reference_temperature_C = 10.0;
    truth.vft_b_K = 854.30, truth.vft_t_inf_C = 187.72 - zero_celsius_K; // data/README.md's law
    for (double scatter : {0.0, 0.03}) {
        CAPTURE(scatter);
        const DsrData d = ca_data(ca, truth, {-30.0, 0.0, 10.0, 30.0, 60.0, 90.0}, scatter);
        const MasterCurve v = fit_master_curve(d, ShiftForm::vft, 10.0);
        CHECK(v.shift.vft_b_K == rel_approx(854.30).epsilon(0.01));
        CHECK(v.shift.vft_t_inf_C + zero_celsius_K == rel_approx(187.72).epsilon(0.01));
        if (scatter == 0.0) CHECK(v.rms_log_residual < 1e-6);
        // WLF with C2 = Tr - T_inf, C1 = B / C2 is the same curve: the same residual.
        const MasterCurve w = fit_master_curve(d, ShiftForm::wlf, 10.0);
        CHECK(std::abs(w.rms_log_residual - v.rms_log_residual) < 1e-4 * v.rms_log_residual + 1e-9);
        CHECK(w.shift.wlf_c2_K == rel_approx(10.0 - v.shift.vft_t_inf_C).epsilon(1e-3));
        CHECK(w.shift.wlf_c1 == rel_approx(v.shift.vft_b_K / w.shift.wlf_c2_K).epsilon(1e-3));
        // A constant activation energy cannot follow it: the best closed form is not Arrhenius.
        const MasterCurveSet set = fit_master_curves(d, 10.0);
        CHECK(set.of(ShiftForm::arrhenius).rms_log_residual > 10.0 * v.rms_log_residual);
        CHECK(set.best_closed_form().shift.form == ShiftForm::wlf); // first of the tie
    }
}

TEST_CASE("zero-shear viscosity of the master curve: G_g a_T / w_c, the terminal G''/w") {
    const ChristensenAnderson ca{1e9, 2e5, 2.0};
    ShiftFactors truth;
    truth.form = ShiftForm::vft;
    truth.reference_temperature_C = 10.0;
    truth.vft_b_K = 854.30, truth.vft_t_inf_C = 187.72 - zero_celsius_K;
    const MasterCurve m =
        fit_master_curve(ca_data(ca, truth, {-30.0, 10.0, 60.0}), ShiftForm::vft, 10.0);
    for (double T : {-30.0, 10.0, 45.0, 100.0}) { // 100 degC: the closed form extrapolates
        CAPTURE(T);
        const double a = std::pow(10.0, truth.log10_at(T));
        // CA reaches its terminal G''/w = eta0 slowly (a factor (1 + x^b)^(-1/b) at x = w_r/w_c,
        // b = log 2 / R: still 25 % low nine decades below the crossover), so 40 decades below.
        const double w = 1e-40 * 2e5 / a;
        const double terminal = ca.modulus(a * w).imag() / w;
        CHECK(m.zero_shear_viscosity(T) == rel_approx(terminal).epsilon(1e-4));
    }
    CHECK(m.zero_shear_viscosity(10.0) == rel_approx(1e9 / 2e5).epsilon(1e-4));
}

TEST_CASE("any set of isotherms: -20, 5 and 25 degC, no 10 degC") {
    const ChristensenAnderson ca{1e9, 2e5, 2.0};
    ShiftFactors truth;
    truth.form = ShiftForm::vft;
    truth.reference_temperature_C = 10.0;
    truth.vft_b_K = 854.30, truth.vft_t_inf_C = 187.72 - zero_celsius_K;
    const DsrData d = ca_data(ca, truth, {-20.0, 5.0, 25.0});
    CHECK(default_reference_temperature(d) == 5.0);
    const MasterCurveSet set = fit_master_curves(d); // no reference given
    CHECK(set.reference_temperature_C == 5.0);
    const MasterCurve& m = set.best_closed_form();
    CHECK(m.shift.form != ShiftForm::arrhenius);
    // Between isotherms: the master model, which is the truth at 10 degC.
    const auto at10 = burgers_for_temperature(d, m, 10.0, {10.0, 100.0});
    CHECK(at10.source == BurgersSource::master_curve);
    const double a10 = std::pow(10.0, truth.log10_at(10.0));
    for (double w : {10.0, 31.6, 100.0})
        CHECK(std::abs(m.modulus(w, 10.0) / ca.modulus(a10 * w) - 1.0) < 1e-4);
    // At an isotherm: its own fit, the same as fitting it directly.
    const auto at5 = burgers_for_temperature(d, m, 5.0, {10.0, 100.0});
    CHECK(at5.source == BurgersSource::isotherm);
    const BurgersFit direct = fit_burgers(d.isotherms[1], {.window = {10.0, 100.0}});
    CHECK(at5.fit.shear.maxwell_stiffness == direct.shear.maxwell_stiffness);
    CHECK(at5.fit.shear.kelvin_viscosity == direct.shear.kelvin_viscosity);
    // Outside the data: refused by name, with the range.
    const std::string e = error_of([&] { burgers_for_temperature(d, m, -30.0, {10.0, 100.0}); });
    CHECK(e.find("-30 degC is outside the data's range [-20, 25]") != std::string::npos);
    // Reference ties go to the colder isotherm.
    CHECK(default_reference_temperature(ca_data(ca, truth, {0.0, 10.0})) == 0.0);
    CHECK(default_reference_temperature(ca_data(ca, truth, {-30.0, 0.0, 10.0, 30.0, 60.0, 90.0})) ==
          30.0);
}

TEST_CASE("shift choices by name") {
    CHECK(parse_shift_choice("best") == std::nullopt);
    CHECK(parse_shift_choice("vft") == ShiftForm::vft);
    CHECK(parse_shift_form("wlf") == ShiftForm::wlf);
    CHECK(error_of([] { parse_shift_choice("williams"); }).find("\"williams\"") !=
          std::string::npos);
    CHECK(!error_of([] { parse_shift_form("best"); }).empty()); // a form, not a choice
}

TEST_CASE("contact parameters: the paper's values, and the quartz spring in series") {
    const auto c = contact_parameters(warm, {.bitumen_poisson_ratio = 0.35, .thickness_m = 1.0});
    const auto& n = c.bitumen_bitumen.normal;
    // The paper's normal set (t = 1 m, nu = 0.35): 8.45e7 N/m, 1.89e6 N s/m, 2.76e7 N/m, 7.91e5 N
    // s/m, three digits from unrounded fits, hence 0.5 %.
    CHECK(n.maxwell_stiffness == rel_approx(8.45e7).epsilon(5e-3));
    CHECK(n.maxwell_viscosity == rel_approx(1.89e6).epsilon(5e-3));
    CHECK(n.kelvin_stiffness == rel_approx(2.76e7).epsilon(5e-3));
    CHECK(n.kelvin_viscosity == rel_approx(7.91e5).epsilon(5e-3));
    CHECK(n.kelvin_stiffness == rel_approx(2.0 * 1.35 * 1.02e7).epsilon(1e-12));
    CHECK(c.bitumen_bitumen.shear.maxwell_stiffness == rel_approx(3.13e7));
    CHECK(c.bitumen_bitumen.shear.kelvin_viscosity == rel_approx(2.93e5));
    // Contact |K*| of the normal unit is 2(1 + nu) t |G*|: every element scales alike.
    for (double w : {2 * std::numbers::pi * 3, 2 * std::numbers::pi * 10})
        CHECK(burgers::dynamic_modulus(n, w) ==
              rel_approx(2.7 * burgers::dynamic_modulus(warm, w)).epsilon(1e-12));
    // Bitumen-quartz: 1/K_m = 1/(2 K_m,bb) + 1/(2 E_q t); the rest 2x.
    const auto& bq = c.bitumen_quartz.normal;
    CHECK(1.0 / bq.maxwell_stiffness ==
          rel_approx(1.0 / (2 * 8.451e7) + 1.0 / (2 * 95e9)).epsilon(1e-3));
    CHECK(bq.kelvin_stiffness == rel_approx(2 * n.kelvin_stiffness));
    CHECK(bq.maxwell_viscosity == rel_approx(2 * n.maxwell_viscosity));
    const double kqs = 2 * 95e9 / (2 * 1.08);
    CHECK(1.0 / c.bitumen_quartz.shear.maxwell_stiffness ==
          rel_approx(1.0 / (2 * 3.13e7) + 1.0 / kqs));
    CHECK(!error_of([] { contact_parameters(warm, {.bitumen_poisson_ratio = 0.6}); }).empty());
    CHECK(!error_of([] { contact_parameters(warm, {.thickness_m = 0.0}); }).empty());
}

TEST_CASE("bad DSR input: a named error with the file, the line and the column") {
    const std::string head =
        "temperature_C,angular_frequency_rad_s,storage_modulus_Pa,loss_modulus_Pa,note\n";
    const std::string three = "10,1,100,200,0\n10,2,150,300,0\n10,4,200,380,0\n";

    const std::string few = write_temp("few.csv", head + three + "30,1,1,2,0\n30,2,2,3,0\n");
    std::string e = error_of([&] { read_dsr_csv(few); });
    CHECK(e.find(few) != std::string::npos);
    CHECK(e.find("30 degC has 2 point(s)") != std::string::npos);
    CHECK(e.find("line 5, 6") != std::string::npos);

    const std::string neg = write_temp("neg.csv", head + three + "30,1,1,2,0\n30,2,-2,3,0\n");
    e = error_of([&] { read_dsr_csv(neg); });
    CHECK(e.find(neg + ": line 6, column 'storage_modulus_Pa'") != std::string::npos);
    CHECK(e.find("-2") != std::string::npos);
    const std::string zero = write_temp("zero.csv", head + "10,1,100,0,0\n" + three);
    CHECK(error_of([&] { read_dsr_csv(zero); }).find("line 2, column 'loss_modulus_Pa'") !=
          std::string::npos);

    const std::string missing = write_temp(
        "missing.csv", "temperature_C,angular_frequency_rad_s,storage_modulus_Pa\n10,1,100\n");
    e = error_of([&] { read_dsr_csv(missing); });
    CHECK(e.find(missing) != std::string::npos);
    CHECK(e.find("missing column 'loss_modulus_Pa'") != std::string::npos);

    // Extra columns are ignored; a falling frequency column is read in rising order.
    const std::string ok =
        write_temp("ok.csv", head + "10,4,200,380,9\n10,2,150,300,9\n10,1,100,200,9\n");
    const DsrData d = read_dsr_csv(ok);
    REQUIRE(d.isotherms.size() == 1);
    CHECK(d.isotherms[0].omega == std::vector<double>{1.0, 2.0, 4.0});
    CHECK(d.isotherms[0].storage == std::vector<double>{100.0, 150.0, 200.0});

    // A frequency column that turns back within an isotherm.
    const std::string turn =
        write_temp("turn.csv", head + "10,1,100,200,0\n10,4,200,380,0\n10,2,150,300,0\n");
    e = error_of([&] { read_dsr_csv(turn); });
    CHECK(e.find(turn + ": line 4, column 'angular_frequency_rad_s': frequency 2 rad/s after 4") !=
          std::string::npos);
    CHECK(e.find("monotone") != std::string::npos);
    // A temperature that comes back after another one's rows: a duplicate isotherm.
    const std::string dup = write_temp("dup.csv", head + three + "30,1,1,2,0\n30,2,2,3,0\n" +
                                                      "30,4,3,4,0\n10,8,300,400,0\n");
    e = error_of([&] { read_dsr_csv(dup); });
    CHECK(e.find(dup + ": line 8, column 'temperature_C': temperature 10 degC appears again") !=
          std::string::npos);
    CHECK(e.find("lines 2-4") != std::string::npos);
    // NaN, empty and non-numeric cells.
    const std::string nan = write_temp("nan.csv", head + "10,1,nan,200,0\n" + three);
    CHECK(error_of([&] {
              read_dsr_csv(nan);
          }).find(nan + ": line 2, column 'storage_modulus_Pa': 'nan' is not a finite number") !=
          std::string::npos);
    const std::string empty = write_temp("empty.csv", head + "10,1,100,,0\n" + three);
    CHECK(error_of([&] {
              read_dsr_csv(empty);
          }).find(empty + ": line 2, column 'loss_modulus_Pa': '' is empty") != std::string::npos);
    const std::string word = write_temp("word.csv", head + "ten,1,100,200,0\n" + three);
    CHECK(error_of([&] {
              read_dsr_csv(word);
          }).find(word + ": line 2, column 'temperature_C': 'ten' is not a number") !=
          std::string::npos);

    // Too few points in the fit window names the temperature and the window.
    e = error_of([&] { fit_burgers(d.isotherms[0], {.window = {1.5, 5.0}}); });
    CHECK(e.find("10 degC: 2 point(s) in the window [1.5, 5]") != std::string::npos);
    CHECK(!error_of([&] { fit_burgers(d.isotherms[0], {.window = {5.0, 1.0}}); }).empty());
}

TEST_CASE("measured viscosities: the shipped file reads; bad values are named") {
    const auto v = read_viscosity_csv(std::string(VISCODEM_SOURCE_DIR) +
                                          "/data/athabasca_bitumen_viscosity.csv",
                                      "sample_initial_boiling_point_C");
    REQUIRE(v.size() == 23);
    CHECK(v.front().sample == 192.4);
    CHECK(v.front().temperature_C == 52.7);
    CHECK(v.front().viscosity_Pa_s == 14.64);
    const std::string bad = write_temp("visc.csv", "temperature_C,viscosity_Pa_s\n50,10\n60,-1\n");
    CHECK(error_of([&] {
              read_viscosity_csv(bad);
          }).find(bad + ": line 3, column 'viscosity_Pa_s': must be > 0, got -1") !=
          std::string::npos);
    const std::string no_col = write_temp("visc2.csv", "temperature_C,eta\n50,10\n");
    CHECK(error_of([&] { read_viscosity_csv(no_col); }).find("missing column 'viscosity_Pa_s'") !=
          std::string::npos);
}
