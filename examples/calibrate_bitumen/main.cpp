// Bitumen calibration: Burgers fit per isotherm, master curve with every shift law, Burgers and
// contact parameters at the temperatures asked for, and a check of the shift against measured
// viscosities.
//   calibrate_bitumen --data data/bitumen_dsr.csv --out out/calibrate [--config config.toml]
//                     [--viscosity data/athabasca_bitumen_viscosity.csv]
// Then: /usr/bin/python3 examples/calibrate_bitumen/plot.py out/calibrate
// Every CSV is plain (one header line); provenance.json and report.md beside them say where the
// numbers come from.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "viscodem/calibrate/burgers_fit.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/calibrate/micro_macro.hpp"
#include "viscodem/calibrate/tts.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/dsr_csv.hpp"

using namespace viscodem;
using namespace viscodem::calibrate;

namespace {
const char* shipped_provenance =
    "SYNTHETIC DSR data (Christensen-Anderson model, 3 % log-normal scatter, VFT shift fitted to "
    "measured Athabasca viscosities; data/README.md) - not a measured bitumen";
const char* viscosity_provenance =
    "MEASURED steady-shear viscosity of Athabasca bitumen (Nourozieh, Kariznovi & Abedi 2015, SPE "
    "Reservoir Evaluation & Engineering 18(3):375; data/README.md)";

struct Settings {
    std::string provenance;
    BurgersFitOptions fit;
    std::optional<double> reference_C; ///< empty: the isotherm nearest mid-range
    std::optional<ShiftForm> shift;    ///< empty: the best closed form
    std::vector<double> predict_C;     ///< empty: every isotherm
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
    if (m.has("reference_temperature_C")) s.reference_C = m.get<double>("reference_temperature_C");
    s.shift = parse_shift_choice(m.get_or<std::string>("shift", "best"));
    auto& p = cfg.table("predict");
    s.predict_C = p.get_or("temperatures_C", std::vector<double>{});
    s.predict_window = {p.get_or("window_lo_rad_s", 10.0), p.get_or("window_hi_rad_s", 100.0)};
    s.points_per_decade = int(p.get_integer_in("points_per_decade", 10, 1, 1000));
    auto& c = cfg.table("contact");
    s.contact = {c.get_or("bitumen_poisson_ratio", 0.35), c.get_or("thickness_m", 1.0),
                 c.get_or("quartz_young_modulus_Pa", 95e9), c.get_or("quartz_poisson_ratio", 0.08)};
    cfg.finish();
    s.fit.window.validate();
    s.predict_window.validate();
    s.contact.validate();
    for (double T : s.predict_C) require_finite("predict.temperatures_C", T);
    return s;
}

std::string num(double v) {
    return viscodem::detail::concat(v);
}
double deg(double rad) {
    return rad * 180.0 / std::numbers::pi;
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

std::vector<std::string> params(const BurgersFit& f) {
    return {num(f.shear.maxwell_stiffness),
            num(f.shear.maxwell_viscosity),
            num(f.shear.kelvin_stiffness),
            num(f.shear.kelvin_viscosity),
            num(f.objective),
            num(f.max_relative_error),
            num(double(f.points.size())),
            f.on_bound ? "1" : "0"};
}

const ShiftForm closed_forms[] = {ShiftForm::arrhenius, ShiftForm::wlf, ShiftForm::vft};

// Writes `text` to `path` through a temporary file, so a reader never sees half a sidecar.
void write_text(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        if (!(out << text)) throw input_error(viscodem::detail::concat("cannot write '", tmp, "'"));
    }
    std::filesystem::rename(tmp, path);
}
} // namespace

int main(int argc, char** argv) try {
    CLI::App app{"Fit Burgers parameters, shift factors and contact parameters to DSR data"};
    std::string data_path, out_dir, config_path, viscosity_path;
    app.add_option("--data", data_path, "DSR CSV")->required();
    app.add_option("--out", out_dir, "output folder")->required();
    app.add_option("--config", config_path, "TOML settings (all keys optional)");
    app.add_option("--viscosity", viscosity_path,
                   "measured steady-shear viscosities (CSV: temperature_C, viscosity_Pa_s) to "
                   "check the shift against");
    CLI11_PARSE(app, argc, argv);

    // Every input is read and checked before anything is written.
    Config cfg = config_path.empty() ? Config() : Config::load(config_path);
    const Settings s = read_settings(cfg);
    const DsrData data = read_dsr_csv(data_path);
    std::vector<ViscosityPoint> measured;
    if (!viscosity_path.empty()) {
        const bool by_sample = CsvTable::read(viscosity_path).has("sample_initial_boiling_point_C");
        measured =
            read_viscosity_csv(viscosity_path, by_sample ? "sample_initial_boiling_point_C" : "");
    }
    const MasterCurveSet masters = fit_master_curves(data, s.reference_C);
    const MasterCurve& master = masters.chosen(s.shift);
    const double Tr = masters.reference_temperature_C;
    std::vector<double> predict_C = s.predict_C;
    if (predict_C.empty())
        for (const auto& iso : data.isotherms) predict_C.push_back(iso.temperature_C);

    std::filesystem::create_directories(out_dir);
    const std::string dir = out_dir + "/";
    const std::string window =
        viscodem::detail::concat(s.fit.window.lo_rad_s, "-", s.fit.window.hi_rad_s);
    nlohmann::ordered_json files;
    std::cout << "data: " << s.provenance << "\n";

    // 1. Burgers fit per isotherm over the window.
    CsvWriter bp(dir + "burgers_parameters.csv",
                 {"temperature_C", "G1_Pa", "eta1_Pa_s", "G2_Pa", "eta2_Pa_s", "objective",
                  "max_relative_error", "points", "on_bound"});
    files["burgers_parameters.csv"] =
        "shear Burgers unit fitted to each isotherm over " + window +
        " rad/s; objective sum of (G'_m/G'_i - 1)^2 + (G''_m/G''_i - 1)^2; on_bound 1 where a "
        "parameter sits on its bound";
    CsvWriter pts(dir + "fit_points.csv",
                  {"temperature_C", "angular_frequency_rad_s", "storage_relative_error",
                   "loss_relative_error", "dynamic_modulus_relative_error",
                   "phase_angle_error_deg"});
    files["fit_points.csv"] = "per-point errors of the fits in burgers_parameters.csv";
    CsvWriter curves(dir + "fitted_curves.csv", {"temperature_C", "angular_frequency_rad_s",
                                                 "dynamic_modulus_Pa", "phase_angle_deg"});
    files["fitted_curves.csv"] = "the Burgers units of burgers_parameters.csv over each isotherm";
    CsvWriter cp(dir + "contact_parameters.csv",
                 {"temperature_C", "source", "pair", "direction", "maxwell_stiffness_N_per_m",
                  "maxwell_viscosity_N_s_per_m", "kelvin_stiffness_N_per_m",
                  "kelvin_viscosity_N_s_per_m"});
    files["contact_parameters.csv"] = viscodem::detail::concat(
        "contact Burgers parameters from the micro-macro relation (docs/calibration.md); ASSUMED: "
        "bitumen nu = ",
        s.contact.bitumen_poisson_ratio, ", thickness t = ", s.contact.thickness_m,
        " m, equal disc radii; UNCONFIRMED: quartz E = ", s.contact.quartz_young_modulus_Pa,
        " Pa, nu = ", s.contact.quartz_poisson_ratio);
    for (const auto& iso : data.isotherms) {
        const BurgersFit f = fit_burgers(iso, s.fit);
        std::vector<std::string> row = {num(iso.temperature_C)};
        for (const auto& v : params(f)) row.push_back(v);
        bp.text_row(row);
        for (const auto& p : f.points)
            pts.row({iso.temperature_C, p.omega_rad_s, p.storage_relative, p.loss_relative,
                     p.dynamic_relative, p.phase_error_deg});
        for (int i = 0; i <= 120; ++i) {
            const double w =
                iso.omega.front() * std::pow(iso.omega.back() / iso.omega.front(), i / 120.0);
            curves.row({iso.temperature_C, w, burgers::dynamic_modulus(f.shear, w),
                        deg(burgers::phase_angle(f.shear, w))});
        }
        contact_rows(cp, iso.temperature_C, "isotherm_fit_" + window + "_rad_s", f, s.contact);
        std::cout << "T = " << iso.temperature_C << " degC: G1 = " << f.shear.maxwell_stiffness
                  << " Pa, eta1 = " << f.shear.maxwell_viscosity
                  << " Pa s, G2 = " << f.shear.kelvin_stiffness
                  << " Pa, eta2 = " << f.shear.kelvin_viscosity << " Pa s, objective "
                  << f.objective << ", max rel. error " << f.max_relative_error
                  << (f.on_bound ? " (ON A BOUND)" : "") << "\n";
    }

    // 2. Master curve with every shift form; the chosen one reduces the data and predicts.
    CsvWriter mm(dir + "master_models.csv",
                 {"shift", "reference_temperature_C", "glassy_modulus_Pa", "crossover_rad_s",
                  "rheological_index", "activation_energy_J_per_mol", "wlf_c1", "wlf_c2_K",
                  "vft_b_K", "vft_t_inf_C", "rms_log_residual", "points", "chosen"});
    files["master_models.csv"] = viscodem::detail::concat(
        "Christensen-Anderson master model fitted jointly with each shift form at ", Tr,
        " degC; rms_log_residual over ln G' and ln G''; chosen 1 for the "
        "form that reduces the data and predicts");
    for (const MasterCurve& m : masters.fits) {
        mm.text_row({name(m.shift.form), num(Tr), num(m.model.glassy_modulus_Pa),
                     num(m.model.crossover_rad_s), num(m.model.rheological_index),
                     num(m.shift.activation_energy_J_per_mol), num(m.shift.wlf_c1),
                     num(m.shift.wlf_c2_K), num(m.shift.vft_b_K), num(m.shift.vft_t_inf_C),
                     num(m.rms_log_residual), num(double(m.points)), &m == &master ? "1" : "0"});
        std::cout << "master curve (" << name(m.shift.form) << "): "
                  << (MasterCurveSet::converged(m)
                          ? viscodem::detail::concat("rms log residual ", m.rms_log_residual)
                          : std::string("the fit did not converge"))
                  << (&m == &master ? "  <- used" : "") << "\n";
    }
    CsvWriter sf(dir + "shift_factors.csv", {"temperature_C", "log10_aT_free", "log10_aT_arrhenius",
                                             "log10_aT_wlf", "log10_aT_vft"});
    files["shift_factors.csv"] =
        viscodem::detail::concat("reduced frequency = a_T * frequency, reference ", Tr, " degC");
    for (std::size_t j = 0; j < data.isotherms.size(); ++j) {
        std::vector<double> row = {data.isotherms[j].temperature_C};
        for (ShiftForm form : all_shift_forms) row.push_back(masters.of(form).shift.log10_aT[j]);
        sf.row(row);
    }
    CsvWriter mc(dir + "master_curve.csv",
                 {"reduced_frequency_rad_s", "dynamic_modulus_Pa", "phase_angle_deg"});
    files["master_curve.csv"] = viscodem::detail::concat(
        "master model with the ", name(master.shift.form), " shift, reference ", Tr, " degC");
    CsvWriter mp(dir + "measured_points.csv",
                 {"temperature_C", "angular_frequency_rad_s", "reduced_frequency_rad_s",
                  "dynamic_modulus_Pa", "phase_angle_deg"});
    files["measured_points.csv"] = viscodem::detail::concat("input points, reduced with the ",
                                                            name(master.shift.form), " shift");
    double wr_lo = INFINITY, wr_hi = 0.0;
    for (const auto& iso : data.isotherms) {
        const double a = std::pow(10.0, master.shift.log10_at(iso.temperature_C));
        wr_lo = std::min(wr_lo, a * iso.omega.front()),
        wr_hi = std::max(wr_hi, a * iso.omega.back());
        for (std::size_t i = 0; i < iso.size(); ++i)
            mp.row({iso.temperature_C, iso.omega[i], a * iso.omega[i],
                    std::hypot(iso.storage[i], iso.loss[i]),
                    deg(std::atan2(iso.loss[i], iso.storage[i]))});
    }
    for (int i = 0; i <= 300; ++i) {
        const double wr = wr_lo * std::pow(wr_hi / wr_lo, i / 300.0);
        const auto g = master.model.modulus(wr);
        mc.row({wr, std::abs(g), deg(std::arg(g))});
    }
    CsvWriter sc(dir + "shift_curve.csv",
                 {"temperature_C", "log10_aT_arrhenius", "log10_aT_wlf", "log10_aT_vft"});
    files["shift_curve.csv"] = "the closed-form shifts over the data's temperature range";
    for (double T = data.min_temperature_C(); T <= data.max_temperature_C() + 1e-9; T += 1.0) {
        std::vector<double> row = {T};
        for (ShiftForm form : closed_forms) row.push_back(masters.of(form).shift.log10_at(T));
        sc.row(row);
    }

    // 3. Burgers parameters at the requested temperatures over the loading band: an isotherm's
    // own fit where there is one, the master curve between.
    CsvWriter pb(dir + "predicted_burgers.csv",
                 {"temperature_C", "source", "used", "window_lo_rad_s", "window_hi_rad_s", "G1_Pa",
                  "eta1_Pa_s", "G2_Pa", "eta2_Pa_s", "objective", "max_relative_error", "points",
                  "on_bound"});
    files["predicted_burgers.csv"] =
        "isotherm: fitted to the measured isotherm at T (used where T is an isotherm); "
        "master_curve: fitted to the master model at T (used between isotherms)";
    CsvWriter pc(dir + "predicted_curves.csv",
                 {"temperature_C", "angular_frequency_rad_s", "master_dynamic_modulus_Pa",
                  "master_phase_angle_deg", "burgers_dynamic_modulus_Pa",
                  "burgers_phase_angle_deg"});
    files["predicted_curves.csv"] = "master model at T and the Burgers unit used at T";
    const std::string band =
        viscodem::detail::concat(s.predict_window.lo_rad_s, "-", s.predict_window.hi_rad_s);
    nlohmann::ordered_json refused = nlohmann::ordered_json::array();
    for (double T : predict_C) {
        TemperatureBurgers used;
        try {
            used = burgers_for_temperature(data, master, T, s.predict_window, s.fit,
                                           s.points_per_decade);
        } catch (const input_error& e) {
            std::cerr << "calibrate_bitumen: refused predict.temperatures_C = " << T << ": "
                      << e.what() << "\n";
            refused.push_back({{"temperature_C", T}, {"reason", e.what()}});
            continue;
        }
        std::vector<std::pair<BurgersSource, BurgersFit>> rows = {{used.source, used.fit}};
        if (used.source == BurgersSource::isotherm)
            rows.emplace_back(
                BurgersSource::master_curve,
                burgers_at_temperature(master, T, s.predict_window, s.fit, s.points_per_decade));
        for (const auto& [src, f] : rows) {
            std::vector<std::string> cells = {num(T), name(src), src == used.source ? "1" : "0",
                                              num(s.predict_window.lo_rad_s),
                                              num(s.predict_window.hi_rad_s)};
            for (const auto& v : params(f)) cells.push_back(v);
            pb.text_row(cells);
        }
        contact_rows(cp, T, std::string(name(used.source)) + "_" + band + "_rad_s", used.fit,
                     s.contact);
        const double lo = s.predict_window.lo_rad_s / 10.0, hi = s.predict_window.hi_rad_s * 10.0;
        for (int i = 0; i <= 120; ++i) {
            const double w = lo * std::pow(hi / lo, i / 120.0);
            const auto g = master.modulus(w, T);
            pc.row({T, w, std::abs(g), deg(std::arg(g)),
                    burgers::dynamic_modulus(used.fit.shear, w),
                    deg(burgers::phase_angle(used.fit.shear, w))});
        }
        const auto& e = used.fit.shear;
        std::cout << "T = " << T << " degC over " << band << " rad/s (" << name(used.source)
                  << "): G1 = " << e.maxwell_stiffness << " Pa, eta1 = " << e.maxwell_viscosity
                  << " Pa s, G2 = " << e.kelvin_stiffness << " Pa, eta2 = " << e.kelvin_viscosity
                  << " Pa s\n";
    }

    // 4. The zero-shear viscosity each closed-form master curve implies, against measurements: a
    // check of the data's shift, not a measurement of ours.
    nlohmann::ordered_json viscosity_check;
    std::vector<std::string> failed; // checks whose figure came out undefined
    if (!measured.empty()) {
        CsvWriter vc(dir + "viscosity_check.csv",
                     {"sample_initial_boiling_point_C", "temperature_C", "measured_viscosity_Pa_s",
                      "inside_dsr_range", "eta0_arrhenius_Pa_s", "eta0_wlf_Pa_s", "eta0_vft_Pa_s",
                      "factor_arrhenius", "factor_wlf", "factor_vft"});
        files["viscosity_check.csv"] =
            "zero-shear viscosity eta0 = G_g a_T / w_c of each master curve at the measured "
            "temperatures (closed-form shifts extrapolate outside the DSR data's range; "
            "inside_dsr_range says where), factor = eta0 / measured";
        std::vector<double> log_factor_sq(3, 0.0);
        for (const auto& p : measured) {
            std::vector<double> row = {p.sample, p.temperature_C, p.viscosity_Pa_s,
                                       p.temperature_C >= data.min_temperature_C() &&
                                               p.temperature_C <= data.max_temperature_C()
                                           ? 1.0
                                           : 0.0};
            std::vector<double> factors;
            for (ShiftForm form : closed_forms)
                row.push_back(masters.of(form).zero_shear_viscosity(p.temperature_C));
            for (int k = 0; k < 3; ++k) {
                factors.push_back(row[4 + k] / p.viscosity_Pa_s);
                log_factor_sq[k] += std::pow(std::log10(factors.back()), 2);
            }
            for (double f : factors) row.push_back(f);
            vc.row(row);
        }
        CsvWriter vcurve(dir + "viscosity_curve.csv", {"temperature_C", "eta0_arrhenius_Pa_s",
                                                       "eta0_wlf_Pa_s", "eta0_vft_Pa_s"});
        files["viscosity_curve.csv"] = "eta0(T) of each closed-form master curve, -30 to 100 degC";
        for (double T = -30.0; T <= 100.0 + 1e-9; T += 2.0) {
            std::vector<double> row = {T};
            for (ShiftForm form : closed_forms)
                row.push_back(masters.of(form).zero_shear_viscosity(T));
            vcurve.row(row);
        }
        for (int k = 0; k < 3; ++k) {
            const double rms = std::sqrt(log_factor_sq[k] / double(measured.size()));
            // A form whose eta0 overflows or vanishes at a measured temperature has no factor.
            if (!std::isfinite(rms)) {
                failed.push_back(viscodem::detail::concat(
                    "viscosity check (", name(closed_forms[k]),
                    "): eta0 is not finite and positive at every measured temperature "
                    "(viscosity_check.csv), so it has no factor"));
                viscosity_check[name(closed_forms[k])] = {{"failed", failed.back()}};
                std::cerr << "calibrate_bitumen: " << failed.back() << "\n";
                continue;
            }
            viscosity_check[name(closed_forms[k])] = {{"rms_log10_factor", rms},
                                                      {"typical_factor", std::pow(10.0, rms)}};
            std::cout << "viscosity check (" << name(closed_forms[k])
                      << "): eta0 off the measured viscosities by a factor " << std::pow(10.0, rms)
                      << " (rms of log10 over " << measured.size() << " points)\n";
        }
    }

    // 5. Sidecars: provenance for programs (and the figures' titles), a report for people.
    nlohmann::ordered_json prov;
    prov["program"] = "calibrate_bitumen";
    prov["data"] = s.provenance;
    prov["data_file"] = data_path;
    prov["config_file"] = config_path;
    prov["fit_window_rad_s"] = {s.fit.window.lo_rad_s, s.fit.window.hi_rad_s};
    prov["predict_window_rad_s"] = {s.predict_window.lo_rad_s, s.predict_window.hi_rad_s};
    prov["reference_temperature_C"] = Tr;
    prov["shift_asked"] = s.shift ? name(*s.shift) : "best";
    prov["shift_used"] = name(master.shift.form);
    for (const MasterCurve& m : masters.fits)
        prov["rms_log_residual"][name(m.shift.form)] = m.rms_log_residual;
    prov["predict_temperatures_C"] = predict_C;
    prov["refused_temperatures"] = refused;
    if (!measured.empty()) {
        prov["viscosity_file"] = viscosity_path;
        prov["viscosity_data"] = viscosity_provenance;
        prov["viscosity_check"] = viscosity_check;
    }
    prov["files"] = files;
    write_text(dir + "provenance.json", prov.dump(2) + "\n");

    std::string md = "# Bitumen calibration\n\nData: " + s.provenance + " (`" + data_path +
                     "`).\n\n## Master curve\n\nReference " + num(Tr) +
                     " degC. Residual (rms of ln G', ln G'') per shift form:\n\n"
                     "| shift | rms log residual | used |\n|---|---|---|\n";
    for (const MasterCurve& m : masters.fits)
        md += viscodem::detail::concat("| ", name(m.shift.form), " | ", m.rms_log_residual, " | ",
                                       &m == &master ? "yes" : "", " |\n");
    if (!measured.empty()) {
        md += "\n## Zero-shear viscosity against measurements\n\n" +
              std::string(viscosity_provenance) +
              ". Typical factor eta0(model)/eta(measured) (10^rms of log10), per shift form: ";
        for (ShiftForm form : closed_forms) {
            const auto& c = viscosity_check[name(form)];
            md += c.contains("typical_factor")
                      ? viscodem::detail::concat(name(form), " ", c["typical_factor"].get<double>(),
                                                 "; ")
                      : viscodem::detail::concat(name(form), " FAILED (",
                                                 c["failed"].get<std::string>(), "); ");
        }
        md += "per point in viscosity_check.csv. A check of the data's shift, not a measurement "
              "of ours.\n";
    }
    if (!refused.empty()) {
        md += "\n## Refused temperatures\n\n";
        for (const auto& r : refused) md += "- " + r["reason"].get<std::string>() + "\n";
    }
    md += "\n## Files\n\n";
    for (const auto& [k, v] : files.items()) md += "- `" + k + "`: " + v.get<std::string>() + "\n";
    write_text(dir + "report.md", md);

    std::cout << "wrote " << dir << "\n";
    if (!failed.empty()) {
        std::cerr << "calibrate_bitumen: " << failed.size()
                  << " check(s) failed (see report.md); everything else written\n";
        return 2;
    }
    if (!refused.empty()) {
        std::cerr << "calibrate_bitumen: " << refused.size()
                  << " requested temperature(s) refused (see report.md); everything else written\n";
        return 2;
    }
    return 0;
} catch (const std::exception& e) {
    std::cerr << "calibrate_bitumen: " << e.what() << "\n";
    return 1;
}
