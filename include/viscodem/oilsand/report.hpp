#pragma once
// report.json of a consolidated oil-sand sample (docs/oil-sand-sample.md lists the keys), written
// with nlohmann-json (io/json.hpp: strings escaped, numbers that are not finite as null).
#include <string>

#include "viscodem/core/error.hpp"
#include "viscodem/io/json.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/sample.hpp"

namespace viscodem::oilsand {

inline void write_report_json(const std::string& path, const OilSandSample& sample,
                              const OilSandParameters& p, const BitumenCalibration& cal,
                              const ConsolidationOptions& o, const ConsolidationResult& r,
                              double total_seconds) {
    const PhaseFractions a = assembly_fractions(r.state.assembly, r.box, p, sample.water_volume,
                                                sample.water_film_volume);
    nlohmann::ordered_json j;
    // Not finite numbers (a creep strain never measured) come out as null (write_json).
    const auto kv = [&](const char* k, const nlohmann::ordered_json& v) { j[k] = v; };
    kv("data_provenance", "SYNTHETIC inputs (data/README.md): micrograph, sieve curve and DSR "
                          "data are synthetic; parameters marked ASSUMED / UNCONFIRMED in "
                          "docs/oil-sand-sample.md");
    kv("source", sample.source);
    kv("temperature_C", p.temperature_C);
    kv("area_fraction_quartz", a.quartz);
    kv("area_fraction_bitumen", a.bitumen);
    kv("area_fraction_water", a.water);
    kv("area_fraction_air", a.air);
    kv("image_area_fraction_quartz", sample.input_fractions.quartz);
    kv("image_area_fraction_bitumen", sample.input_fractions.bitumen);
    kv("image_area_fraction_water", sample.input_fractions.water);
    kv("image_area_fraction_air", sample.input_fractions.air);
    kv("drawn_area_fraction_water", sample.drawn_fractions.water);
    kv("water_film_pixels", sample.water_film_pixels);
    kv("water_film_volume_m3", sample.water_film_volume);
    kv("porosity", 1.0 - a.quartz);
    kv("clumps", sample.clumps);
    kv("discs", sample.discs);
    kv("water_pebbles", sample.water_pebbles);
    kv("pebbles", r.state.assembly.pebble_count());
    nlohmann::ordered_json by_law;
    for (std::size_t k = 0; k < rule::count; ++k) by_law[rule::names[k]] = r.contacts_by_rule[k];
    kv("contacts_by_law", by_law);
    kv("bridges", r.bridges);
    kv("bridge_volume_m3", r.bridge_volume);
    kv("water_volume_m3", sample.water_volume);
    kv("bond_gap_m", p.bond_gap_ratio * p.bitumen_disc_radius);
    kv("wall_stress_Pa",
       {r.wall_stress.bottom, r.wall_stress.right, r.wall_stress.top, r.wall_stress.left});
    kv("wall_order", {"bottom", "right", "top", "left"});
    kv("target_stress_Pa", o.target_stress);
    kv("max_wall_stress_Pa", r.max_wall_stress);
    kv("max_wall_stress_after_loading_Pa", r.max_wall_stress_later);
    kv("mean_stress_from_contacts_Pa", r.contact_stress_tensor.mean());
    kv("contact_stress_xx_Pa", r.contact_stress_tensor.xx);
    kv("contact_stress_yy_Pa", r.contact_stress_tensor.yy);
    kv("box_width_m", r.box.width());
    kv("box_height_m", r.box.height());
    kv("converged", r.converged);
    kv("steps", r.steps);
    kv("quartz_normal_stiffness_N_per_m", resolved(p, cal).quartz_normal_stiffness);
    kv("wall_normal_stiffness_N_per_m", resolved(p, cal).wall_stiffness());
    kv("dt_s", r.time_step);
    kv("dt_over_dt_crit", r.dt_over_dt_crit);
    kv("mass_scaling", o.mass_scaling);
    kv("mass_scaling_factor", r.mass_scaling_max);
    kv("control", o.control == WallControl::platens ? "platens" : "servo");
    kv("platen_mass_kg", r.platen_mass);
    kv("maxwell_time_s", r.maxwell_time);
    kv("relaxation_time_s", r.relaxation_time);
    kv("min_consolidation_time_s", r.min_time);
    kv("consolidation_time_s", r.consolidation_time);
    kv("creep_strain_over_relaxation_time", r.creep_strain);
    kv("creep_tolerance", o.creep_tolerance);
    kv("test_stage_time_step_s", r.test_time_step);
    kv("shrunk_pebbles", r.shrunk_pebbles);
    kv("largest_shrink_fraction", r.largest_shrink);
    kv("burgers_reference_contacts", r.burgers_references);
    const auto& bb = cal.contacts.bitumen_bitumen.normal;
    const auto& bq = cal.contacts.bitumen_quartz.normal;
    kv("burgers_shear_fit_Pa_Pa_s",
       {cal.fit.shear.maxwell_stiffness, cal.fit.shear.maxwell_viscosity,
        cal.fit.shear.kelvin_stiffness, cal.fit.shear.kelvin_viscosity});
    kv("burgers_fit_max_relative_error", cal.fit.max_relative_error);
    kv("bitumen_bitumen_normal_Kmn_N_per_m", bb.maxwell_stiffness);
    kv("bitumen_quartz_normal_Kmn_N_per_m", bq.maxwell_stiffness);
    kv("consolidation_wall_time_s", r.wall_seconds);
    kv("wall_time_s", total_seconds);
    write_json(path, j);
}

} // namespace viscodem::oilsand
