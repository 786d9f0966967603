#pragma once
// report.json of a consolidated oil-sand sample (docs/oil-sand-sample.md lists the keys).
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "viscodem/core/error.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/sample.hpp"

namespace viscodem::oilsand {

namespace internal {
inline std::string json_number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
}
inline std::string json_string(const std::string& s) {
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        o += c;
    }
    return o + "\"";
}
} // namespace internal

inline void write_report_json(const std::string& path, const OilSandSample& sample,
                              const OilSandParameters& p, const BitumenCalibration& cal,
                              const ConsolidationOptions& o, const ConsolidationResult& r,
                              double total_seconds) {
    using internal::json_number;
    std::ofstream f(path);
    if (!f) throw input_error(viscodem::detail::concat("cannot write '", path, "'"));
    const PhaseFractions a = assembly_fractions(r.state.assembly, r.box, p, sample.water_volume,
                                                sample.water_film_volume);
    const auto kv = [&](const char* k, const std::string& v, bool last = false) {
        f << "  \"" << k << "\": " << v << (last ? "\n" : ",\n");
    };
    f << "{\n";
    kv("data_provenance",
       internal::json_string("SYNTHETIC inputs (data/README.md): micrograph, sieve curve and DSR "
                             "data are synthetic; parameters marked ASSUMED / UNCONFIRMED in "
                             "docs/oil-sand-sample.md"));
    kv("source", internal::json_string(sample.source));
    kv("temperature_C", json_number(p.temperature_C));
    kv("area_fraction_quartz", json_number(a.quartz));
    kv("area_fraction_bitumen", json_number(a.bitumen));
    kv("area_fraction_water", json_number(a.water));
    kv("area_fraction_air", json_number(a.air));
    kv("image_area_fraction_quartz", json_number(sample.input_fractions.quartz));
    kv("image_area_fraction_bitumen", json_number(sample.input_fractions.bitumen));
    kv("image_area_fraction_water", json_number(sample.input_fractions.water));
    kv("image_area_fraction_air", json_number(sample.input_fractions.air));
    kv("drawn_area_fraction_water", json_number(sample.drawn_fractions.water));
    kv("water_film_pixels", std::to_string(sample.water_film_pixels));
    kv("water_film_volume_m3", json_number(sample.water_film_volume));
    kv("porosity", json_number(1.0 - a.quartz));
    kv("clumps", std::to_string(sample.clumps));
    kv("discs", std::to_string(sample.discs));
    kv("water_pebbles", std::to_string(sample.water_pebbles));
    kv("pebbles", std::to_string(r.state.assembly.pebble_count()));
    f << "  \"contacts_by_law\": {";
    for (std::size_t k = 0; k < rule::count; ++k)
        f << (k ? ", " : "") << "\"" << rule::names[k] << "\": " << r.contacts_by_rule[k];
    f << "},\n";
    kv("bridges", std::to_string(r.bridges));
    kv("bridge_volume_m3", json_number(r.bridge_volume));
    kv("water_volume_m3", json_number(sample.water_volume));
    kv("bond_gap_m", json_number(p.bond_gap_ratio * p.bitumen_disc_radius));
    kv("wall_stress_Pa",
       "[" + json_number(r.wall_stress.bottom) + ", " + json_number(r.wall_stress.right) + ", " +
           json_number(r.wall_stress.top) + ", " + json_number(r.wall_stress.left) + "]");
    kv("wall_order", "[\"bottom\", \"right\", \"top\", \"left\"]");
    kv("target_stress_Pa", json_number(o.target_stress));
    kv("max_wall_stress_Pa", json_number(r.max_wall_stress));
    kv("max_wall_stress_after_loading_Pa", json_number(r.max_wall_stress_later));
    kv("mean_stress_from_contacts_Pa", json_number(r.contact_stress_tensor.mean()));
    kv("contact_stress_xx_Pa", json_number(r.contact_stress_tensor.xx));
    kv("contact_stress_yy_Pa", json_number(r.contact_stress_tensor.yy));
    kv("box_width_m", json_number(r.box.width()));
    kv("box_height_m", json_number(r.box.height()));
    kv("converged", r.converged ? "true" : "false");
    kv("steps", std::to_string(r.steps));
    kv("quartz_normal_stiffness_N_per_m", json_number(resolved(p, cal).quartz_normal_stiffness));
    kv("wall_normal_stiffness_N_per_m", json_number(resolved(p, cal).wall_stiffness()));
    kv("dt_s", json_number(r.time_step));
    kv("dt_over_dt_crit", json_number(r.dt_over_dt_crit));
    kv("mass_scaling", o.mass_scaling ? "true" : "false");
    kv("mass_scaling_factor", json_number(r.mass_scaling_max));
    kv("control", o.control == WallControl::platens ? "\"platens\"" : "\"servo\"");
    kv("platen_mass_kg", json_number(r.platen_mass));
    kv("maxwell_time_s", json_number(r.maxwell_time));
    kv("relaxation_time_s", json_number(r.relaxation_time));
    kv("min_consolidation_time_s", json_number(r.min_time));
    kv("consolidation_time_s", json_number(r.consolidation_time));
    kv("creep_strain_over_relaxation_time",
       std::isfinite(r.creep_strain) ? json_number(r.creep_strain) : std::string("null"));
    kv("creep_tolerance", json_number(o.creep_tolerance));
    kv("test_stage_time_step_s", json_number(r.test_time_step));
    kv("shrunk_pebbles", std::to_string(r.shrunk_pebbles));
    kv("largest_shrink_fraction", json_number(r.largest_shrink));
    kv("burgers_reference_contacts", std::to_string(r.burgers_references));
    const auto& bb = cal.contacts.bitumen_bitumen.normal;
    const auto& bq = cal.contacts.bitumen_quartz.normal;
    kv("burgers_shear_fit_Pa_Pa_s", "[" + json_number(cal.fit.shear.maxwell_stiffness) + ", " +
                                        json_number(cal.fit.shear.maxwell_viscosity) + ", " +
                                        json_number(cal.fit.shear.kelvin_stiffness) + ", " +
                                        json_number(cal.fit.shear.kelvin_viscosity) + "]");
    kv("burgers_fit_max_relative_error", json_number(cal.fit.max_relative_error));
    kv("bitumen_bitumen_normal_Kmn_N_per_m", json_number(bb.maxwell_stiffness));
    kv("bitumen_quartz_normal_Kmn_N_per_m", json_number(bq.maxwell_stiffness));
    kv("consolidation_wall_time_s", json_number(r.wall_seconds));
    kv("wall_time_s", json_number(total_seconds), true);
    f << "}\n";
}

} // namespace viscodem::oilsand
