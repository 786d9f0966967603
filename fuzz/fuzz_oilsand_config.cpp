// The oil-sand configs as the programs read them: oil_sand_sample's (oilsand::read_run_config)
// and oil_sand_cyclic's study (flagship::read_study from examples/oil_sand_cyclic/report.hpp,
// which reads its [sample] table, or each [[samples]] entry laid over it, with read_run_config).
// Paths are resolved against an empty scratch folder, so a relative measured_csv is refused as
// unreadable; no sample is built.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "report.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/oilsand/run_config.hpp"

namespace {

void check_run_config(const viscodem::oilsand::RunConfig& r) {
    using fuzz::check_finite;
    const auto& m = r.model;
    for (double v : {m.temperature_C,          m.quartz_normal_stiffness,
                     m.quartz_stiffness_ratio, m.quartz_friction,
                     m.quartz_damping_ratio,   m.wall_normal_stiffness,
                     m.wall_damping_ratio,     m.bitumen_poisson_ratio,
                     m.quartz_young_modulus,   m.quartz_poisson_ratio,
                     m.bitumen_friction,       m.bond_gap_ratio,
                     m.bitumen_disc_radius,    m.bitumen_bulk_modulus,
                     m.film_min_gap,           m.film_cutoff_ratio,
                     m.surface_tension,        m.contact_angle_deg,
                     m.bridge_depth,           m.window.lo_rad_s,
                     m.window.hi_rad_s,        m.thickness,
                     m.quartz_density,         m.bitumen_density})
        check_finite("model parameter", v);
    if (m.reference_temperature_C)
        check_finite("reference_temperature_C", *m.reference_temperature_C);
    const auto& c = r.consolidation;
    for (double v :
         {c.target_stress, c.safety_factor, c.local_damping, c.platen_mass, c.platen_damping,
          c.gain_factor, c.max_velocity, c.platen_max_velocity, c.tolerance, c.kinetic_ratio,
          c.relaxation_times, c.creep_tolerance, c.max_mass_scaling})
        check_finite("consolidation option", v);
    check_finite("pixel_size_m", r.pixel_size);
    const auto& mo = r.micrograph;
    for (double v : {mo.quartz_fill.max_radius, mo.quartz_fill.min_radius, mo.bitumen_min_fraction,
                     mo.bridge_gap_px, mo.water_mass_fraction, mo.water_films.thickness_px})
        check_finite("micrograph option", v);
    for (double v : {r.psd.aspect, r.psd.pixel_size, r.psd.water_film_px, r.psd.shapes.aspect_min,
                     r.psd.shapes.aspect_max, r.psd.shapes.roughness})
        check_finite("psd option", v);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto base = fuzz::scratch() / "empty";
    fuzz::expect_success_or_input_error([&] {
        viscodem::Config cfg = viscodem::Config::parse(text, "fuzz.toml");
        check_run_config(viscodem::oilsand::read_run_config(cfg, base));
    });
    fuzz::expect_success_or_input_error([&] {
        viscodem::Config cfg = viscodem::Config::parse(text, "fuzz.toml");
        const flagship::Study s = flagship::read_study(cfg, base);
        check_run_config(s.sample);
        for (const auto& sample : s.samples) check_run_config(sample.run); // [[samples]]
        for (double v : s.temperatures) fuzz::check_finite("temperatures_C entry", v);
        for (double v : s.frequencies) fuzz::check_finite("frequencies_Hz entry", v);
        for (double v : s.amplitudes) fuzz::check_finite("amplitude_stress_Pa entry", v);
        const auto& c = s.cyclic;
        for (double v :
             {c.frequency, c.seating_stress, c.amplitude, c.confining_stress, c.peak_half_window,
              c.quasi_static_ratio, c.safety_factor, c.mass_scaling, c.platen_mass})
            fuzz::check_finite("cyclic option", v);
    });
    return 0;
}
