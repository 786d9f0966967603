// Bitumen calibration: Burgers fit per isotherm, master curve (free / Arrhenius / WLF shifts),
// Burgers parameters at chosen temperatures from the master curve, and contact parameters.
//   calibrate_bitumen --data data/bitumen_dsr.csv --out out/calibrate [--config config.toml]
// Then: /usr/bin/python3 examples/calibrate_bitumen/plot.py out/calibrate
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "viscodem/calibrate/burgers_fit.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/calibrate/micro_macro.hpp"
#include "viscodem/calibrate/tts.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/csv.hpp"

using namespace viscodem;
using namespace viscodem::calibrate;

namespace {
const char* shipped_provenance =
    "SYNTHETIC DSR data (Christensen-Anderson model, 3 % log-normal scatter, Arrhenius shift "
    "200 kJ/mol; data/README.md) - not a measured bitumen";

struct Settings {
    std::string provenance;
    BurgersFitOptions fit;
    double reference_C = 10.0;
    ShiftForm shift = ShiftForm::arrhenius;
    std::vector<double> predict_C;
    FrequencyWindow predict_window;
    int points_per_decade = 10;
    MicroMacroAssumptions contact;
};

Settings read_settings(Config& cfg) {
    Settings s;
    s.provenance = cfg.get_or<std::string>("data_provenance", shipped_provenance);
    auto& f = cfg.table("fit");
    s.fit.window = {f.get_or("window_lo_rad_s", 0.5), f.get_or("window_hi_rad_s", 500.0)};
    s.fit.starts = int(f.get_integer_in("starts", 8, 1, 1000));
    s.fit.bounds = {f.get_or("modulus_min_Pa", 0.0), f.get_or("modulus_max_Pa", 0.0),
                    f.get_or("viscosity_min_Pa_s", 0.0), f.get_or("viscosity_max_Pa_s", 0.0)};
    auto& m = cfg.table("master");
    s.reference_C = m.get_or("reference_temperature_C", 10.0);
    s.shift = parse_shift_form(m.get_or<std::string>("shift", "arrhenius"));
    auto& p = cfg.table("predict");
    s.predict_C = p.get_or("temperatures_C", std::vector<double>{-30.0, 10.0});
    s.predict_window = {p.get_or("window_lo_rad_s", 10.0), p.get_or("window_hi_rad_s", 100.0)};
    s.points_per_decade = int(p.get_integer_in("points_per_decade", 10, 1, 1000));
    auto& c = cfg.table("contact");
    s.contact = {c.get_or("bitumen_poisson_ratio", 0.35), c.get_or("thickness_m", 1.0),
                 c.get_or("quartz_young_modulus_Pa", 95e9), c.get_or("quartz_poisson_ratio", 0.08)};
    cfg.finish();
    s.fit.window.validate();
    s.predict_window.validate();
    s.contact.validate();
    return s;
}

std::string num(double v) {
    return detail::concat(v);
}

void contact_rows(CsvWriter& out, double T, const std::string& source, const BurgersFit& fit,
                  const MicroMacroAssumptions& a) {
    const auto c = contact_parameters(fit.shear, a);
    auto row = [&](const char* pair, const char* dir, const BurgersElement& e) {
        out.text_row({num(T), source, pair, dir, num(e.maxwell_stiffness), num(e.maxwell_viscosity),
                      num(e.kelvin_stiffness), num(e.kelvin_viscosity)});
    };
    row("bitumen-bitumen", "normal", c.bitumen_bitumen.normal);
    row("bitumen-bitumen", "shear", c.bitumen_bitumen.shear);
    row("bitumen-quartz", "normal", c.bitumen_quartz.normal);
    row("bitumen-quartz", "shear", c.bitumen_quartz.shear);
}

std::vector<double> params(const BurgersFit& f) {
    return {f.shear.maxwell_stiffness,
            f.shear.maxwell_viscosity,
            f.shear.kelvin_stiffness,
            f.shear.kelvin_viscosity,
            f.objective,
            f.max_relative_error,
            double(f.points.size())};
}
} // namespace

int main(int argc, char** argv) try {
    CLI::App app{"Fit Burgers parameters, shift factors and contact parameters to DSR data"};
    std::string data_path, out_dir, config_path;
    app.add_option("--data", data_path, "DSR CSV")->required();
    app.add_option("--out", out_dir, "output folder")->required();
    app.add_option("--config", config_path, "TOML settings (all keys optional)");
    CLI11_PARSE(app, argc, argv);

    Config cfg = config_path.empty() ? Config() : Config::load(config_path);
    const Settings s = read_settings(cfg);
    const DsrData data = read_dsr_csv(data_path);
    std::filesystem::create_directories(out_dir);
    const std::string dir = out_dir + "/";
    const std::string window = detail::concat(s.fit.window.lo_rad_s, "-", s.fit.window.hi_rad_s);

    // 1. Burgers fit per isotherm over the window.
    CsvWriter bp(dir + "burgers_parameters.csv",
                 {"temperature_C", "G1_Pa", "eta1_Pa_s", "G2_Pa", "eta2_Pa_s", "objective",
                  "max_relative_error", "points"});
    bp.comment("data: " + s.provenance);
    bp.comment("shear Burgers fit per isotherm over " + window +
               " rad/s, objective sum of "
               "(G'_m/G'_i - 1)^2 + (G''_m/G''_i - 1)^2");
    CsvWriter pts(dir + "fit_points.csv",
                  {"temperature_C", "angular_frequency_rad_s", "storage_relative_error",
                   "loss_relative_error", "dynamic_modulus_relative_error",
                   "phase_angle_error_deg"});
    pts.comment("data: " + s.provenance);
    CsvWriter curves(dir + "fitted_curves.csv", {"temperature_C", "angular_frequency_rad_s",
                                                 "dynamic_modulus_Pa", "phase_angle_deg"});
    curves.comment("Burgers model of burgers_parameters.csv; data: " + s.provenance);
    CsvWriter cp(dir + "contact_parameters.csv",
                 {"temperature_C", "source", "pair", "direction", "maxwell_stiffness_N_per_m",
                  "maxwell_viscosity_N_s_per_m", "kelvin_stiffness_N_per_m",
                  "kelvin_viscosity_N_s_per_m"});
    cp.comment("data: " + s.provenance);
    cp.comment(detail::concat(
        "ASSUMED: bitumen nu = ", s.contact.bitumen_poisson_ratio,
        ", thickness t = ", s.contact.thickness_m,
        " m, equal disc radii; UNCONFIRMED: quartz E = ", s.contact.quartz_young_modulus_Pa,
        " Pa, nu = ", s.contact.quartz_poisson_ratio, ", rod relation (PHYSICS.md 3.1, 3.3)"));
    std::cout << "data: " << s.provenance << "\n";
    for (const auto& iso : data.isotherms) {
        const BurgersFit f = fit_burgers(iso, s.fit);
        std::vector<double> row = {iso.temperature_C};
        for (double v : params(f)) row.push_back(v);
        bp.row(row);
        for (const auto& p : f.points)
            pts.row({iso.temperature_C, p.omega_rad_s, p.storage_relative, p.loss_relative,
                     p.dynamic_relative, p.phase_error_deg});
        for (int i = 0; i <= 120; ++i) {
            const double w =
                iso.omega.front() * std::pow(iso.omega.back() / iso.omega.front(), i / 120.0);
            curves.row({iso.temperature_C, w, burgers::dynamic_modulus(f.shear, w),
                        burgers::phase_angle(f.shear, w) * 180.0 / std::numbers::pi});
        }
        contact_rows(cp, iso.temperature_C, "isotherm_fit_" + window + "_rad_s", f, s.contact);
        std::cout << "T = " << iso.temperature_C << " degC: G1 = " << f.shear.maxwell_stiffness
                  << " Pa, eta1 = " << f.shear.maxwell_viscosity
                  << " Pa s, G2 = " << f.shear.kelvin_stiffness
                  << " Pa, eta2 = " << f.shear.kelvin_viscosity << " Pa s, objective "
                  << f.objective << ", max rel. error " << f.max_relative_error
                  << (f.on_bound ? " (ON A BOUND)" : "") << "\n";
    }

    // 2. Master curve with each shift form; the configured one is used for predictions.
    CsvWriter mm(dir + "master_models.csv",
                 {"shift", "reference_temperature_C", "glassy_modulus_Pa", "crossover_rad_s",
                  "rheological_index", "activation_energy_J_per_mol", "wlf_c1", "wlf_c2_K",
                  "rms_log_residual", "points"});
    mm.comment("Christensen-Anderson master model fitted jointly with the shift; data: " +
               s.provenance);
    std::vector<MasterCurve> masters;
    for (ShiftForm form : {ShiftForm::free, ShiftForm::arrhenius, ShiftForm::wlf}) {
        const MasterCurve m = fit_master_curve(data, form, s.reference_C);
        mm.text_row({name(form), num(s.reference_C), num(m.model.glassy_modulus_Pa),
                     num(m.model.crossover_rad_s), num(m.model.rheological_index),
                     num(m.shift.activation_energy_J_per_mol), num(m.shift.wlf_c1),
                     num(m.shift.wlf_c2_K), num(m.rms_log_residual), num(double(m.points))});
        std::cout << "master curve (" << name(form) << "): rms log residual " << m.rms_log_residual
                  << "\n";
        masters.push_back(m);
    }
    CsvWriter sf(dir + "shift_factors.csv",
                 {"temperature_C", "log10_aT_free", "log10_aT_arrhenius", "log10_aT_wlf"});
    sf.comment(detail::concat("reduced frequency = a_T * frequency, reference ", s.reference_C,
                              " degC; data: ", s.provenance));
    for (std::size_t j = 0; j < data.isotherms.size(); ++j)
        sf.row({data.isotherms[j].temperature_C, masters[0].shift.log10_aT[j],
                masters[1].shift.log10_aT[j], masters[2].shift.log10_aT[j]});
    const MasterCurve& master = masters[static_cast<int>(s.shift)];
    CsvWriter mc(dir + "master_curve.csv",
                 {"reduced_frequency_rad_s", "dynamic_modulus_Pa", "phase_angle_deg"});
    mc.comment(detail::concat("master model, ", name(s.shift), " shift, reference ", s.reference_C,
                              " degC; data: ", s.provenance));
    CsvWriter mp(dir + "measured_points.csv",
                 {"temperature_C", "angular_frequency_rad_s", "reduced_frequency_rad_s",
                  "dynamic_modulus_Pa", "phase_angle_deg"});
    mp.comment(detail::concat("input points, reduced with the ", name(s.shift),
                              " shift; data: ", s.provenance));
    double wr_lo = INFINITY, wr_hi = 0.0;
    for (const auto& iso : data.isotherms) {
        const double a = std::pow(10.0, master.shift.log10_at(iso.temperature_C));
        wr_lo = std::min(wr_lo, a * iso.omega.front()),
        wr_hi = std::max(wr_hi, a * iso.omega.back());
        for (std::size_t i = 0; i < iso.size(); ++i)
            mp.row({iso.temperature_C, iso.omega[i], a * iso.omega[i],
                    std::hypot(iso.storage[i], iso.loss[i]),
                    std::atan2(iso.loss[i], iso.storage[i]) * 180.0 / std::numbers::pi});
    }
    CsvWriter sc(dir + "shift_curve.csv", {"temperature_C", "log10_aT_arrhenius", "log10_aT_wlf"});
    sc.comment("data: " + s.provenance);
    for (double T = data.min_temperature_C(); T <= data.max_temperature_C() + 1e-9; T += 1.0)
        sc.row({T, masters[1].shift.log10_at(T), masters[2].shift.log10_at(T)});
    for (int i = 0; i <= 300; ++i) {
        const double wr = wr_lo * std::pow(wr_hi / wr_lo, i / 300.0);
        const auto g = master.model.modulus(wr);
        mc.row({wr, std::abs(g), std::arg(g) * 180.0 / std::numbers::pi});
    }

    // 3. Burgers parameters at the requested temperatures over the loading band.
    CsvWriter pb(dir + "predicted_burgers.csv",
                 {"temperature_C", "source", "window_lo_rad_s", "window_hi_rad_s", "G1_Pa",
                  "eta1_Pa_s", "G2_Pa", "eta2_Pa_s", "objective", "max_relative_error", "points"});
    pb.comment("master_curve: fitted to the master model at T; nearest_isotherm: to the measured "
               "isotherm nearest T; data: " +
               s.provenance);
    CsvWriter pc(dir + "predicted_curves.csv",
                 {"temperature_C", "angular_frequency_rad_s", "master_dynamic_modulus_Pa",
                  "master_phase_angle_deg", "burgers_dynamic_modulus_Pa",
                  "burgers_phase_angle_deg"});
    pc.comment("master model at T and the Burgers unit fitted to it; data: " + s.provenance);
    const std::string band =
        detail::concat(s.predict_window.lo_rad_s, "-", s.predict_window.hi_rad_s);
    for (double T : s.predict_C) {
        const BurgersFit fm =
            burgers_at_temperature(master, T, s.predict_window, s.fit, s.points_per_decade);
        const BurgersFit fi = burgers_from_nearest_isotherm(data, T, s.predict_window, s.fit);
        const double lo = s.predict_window.lo_rad_s / 10.0, hi = s.predict_window.hi_rad_s * 10.0;
        for (int i = 0; i <= 120; ++i) {
            const double w = lo * std::pow(hi / lo, i / 120.0);
            const auto g = master.modulus(w, T);
            pc.row({T, w, std::abs(g), std::arg(g) * 180.0 / std::numbers::pi,
                    burgers::dynamic_modulus(fm.shear, w),
                    burgers::phase_angle(fm.shear, w) * 180.0 / std::numbers::pi});
        }
        for (const auto& [src, f] : {std::pair{"master_curve", fm}, {"nearest_isotherm", fi}}) {
            std::vector<std::string> cells = {num(T), src, num(s.predict_window.lo_rad_s),
                                              num(s.predict_window.hi_rad_s)};
            for (double v : params(f)) cells.push_back(num(v));
            pb.text_row(cells);
            contact_rows(cp, T, std::string(src) + "_" + band + "_rad_s", f, s.contact);
        }
        std::cout << "T = " << T << " degC over " << band
                  << " rad/s (master curve): G1 = " << fm.shear.maxwell_stiffness
                  << " Pa, eta1 = " << fm.shear.maxwell_viscosity
                  << " Pa s, G2 = " << fm.shear.kelvin_stiffness
                  << " Pa, eta2 = " << fm.shear.kelvin_viscosity << " Pa s\n";
    }
    std::cout << "wrote " << dir << "\n";
    return 0;
} catch (const std::exception& e) {
    std::cerr << "calibrate_bitumen: " << e.what() << "\n";
    return 1;
}
