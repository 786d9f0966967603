#pragma once
// The oil-sand sample run read from a strict TOML config (docs/oil-sand-sample.md lists every
// key). Relative paths are resolved against the config file's folder. Exactly one of psd_csv and
// image_png; unknown keys are an error.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/sample.hpp"

namespace viscodem::oilsand {

struct RunConfig {
    OilSandParameters model;
    ConsolidationOptions consolidation;
    // Sample source: exactly one of psd_csv, image_png.
    std::string psd_csv, image_png, labels_png, meta_json;
    double pixel_size = 0.0; ///< [m], needed without meta_json
    bool quick = false;      ///< micrograph: the centre 300 x 225 px crop
    MicrographOptions micrograph;
    PsdSampleOptions psd;
    /// [checkpoint]: how often the consolidation checkpoints (the program sets path and resume).
    CheckpointOptions checkpoint;
};

/// [checkpoint]: how often a long run writes its checkpoint (docs/reliability.md). every_steps
/// (0 = not by steps) and every_seconds of wall time (0 = not by time; default 300). The path
/// and resume come from the program.
inline CheckpointOptions read_checkpoint_options(Config& cfg) {
    CheckpointOptions c;
    Config& t = cfg.table("checkpoint");
    c.every_steps = t.get_count("every_steps", 0, 0, std::size_t(1) << 53);
    c.every_seconds = t.get_in("every_seconds", 300.0, 0.0, 1e9);
    return c;
}

/// [run_guard]: the checks that stop a run that went wrong (simulation/run_guard.hpp,
/// docs/reliability.md): interval (steps between checks, 0: none), energy_tolerance (of the
/// energy turnover), escape_margin_m.
inline RunGuardSettings read_run_guard(Config& cfg) {
    RunGuardSettings g;
    Config& t = cfg.table("run_guard");
    g.interval = t.get_count("interval", g.interval, 0, std::size_t(1) << 53);
    g.energy_tolerance = t.get_in("energy_tolerance", g.energy_tolerance, 1e-9, 1e9);
    g.escape_margin = t.get_in("escape_margin_m", g.escape_margin, 0.0, 1e9);
    return g;
}

/// A fingerprint of a config file's content (keys sorted, as Config::canonical_text) without its
/// [checkpoint] table: a run resumes from a checkpoint of the same inputs only, and may take
/// checkpoints more or less often than the run that wrote it.
inline std::uint64_t config_fingerprint(const std::string& path) {
    toml::table t;
    try {
        t = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw input_error(viscodem::detail::concat(path, ": ", e.description()));
    }
    t.erase("checkpoint");
    std::ostringstream text;
    text << toml::toml_formatter(t);
    return fingerprint(text.str());
}

inline RunConfig read_run_config(Config& cfg, const std::filesystem::path& base) {
    const auto path = [&](const std::string& key) {
        std::string v = cfg.get_or<std::string>(key, "");
        if (v.empty()) return v;
        const std::filesystem::path q(v);
        return (q.is_absolute() ? q : base / q).lexically_normal().string();
    };
    RunConfig r;
    r.psd_csv = path("psd_csv");
    r.image_png = path("image_png");
    r.labels_png = path("labels_png");
    r.meta_json = path("meta_json");
    if (r.psd_csv.empty() == r.image_png.empty())
        throw input_error(viscodem::detail::concat(cfg.where(),
                                                   ": give exactly one of 'psd_csv' and "
                                                   "'image_png' (got ",
                                                   r.psd_csv.empty() ? "neither" : "both", ")"));
    // Every number is checked here against the key it came from (the options' own validate()
    // name their fields, not the config's keys). The ranges are the physical ones; a
    // temperature outside the DSR data is refused by the calibration.
    constexpr double inf = std::numeric_limits<double>::infinity();
    r.pixel_size = cfg.get_in("pixel_size_m", 0.0, 0.0, 1.0); // 0: from meta_json
    r.quick = cfg.get_or("quick", false);
    OilSandParameters& m = r.model;
    m.temperature_C = cfg.get_in("temperature_C", m.temperature_C, -273.15, 1000.0);
    m.bitumen_disc_radius = cfg.get_positive("bitumen_disc_radius_m", m.bitumen_disc_radius);
    m.dsr_csv = path("dsr_csv");
    if (m.dsr_csv.empty())
        throw input_error(viscodem::detail::concat(cfg.where(), ": missing key 'dsr_csv'"));
    m.thickness = cfg.get_positive("thickness_m", m.thickness);
    ConsolidationOptions& c = r.consolidation;
    c.target_stress = cfg.get_positive("target_stress_Pa", c.target_stress);

    auto& q = cfg.table("quartz");
    m.quartz_normal_stiffness =
        q.get_in("normal_stiffness_N_per_m", m.quartz_normal_stiffness, 0.0, 1e16);
    m.quartz_stiffness_ratio = q.get_positive("stiffness_ratio", m.quartz_stiffness_ratio);
    m.quartz_friction = q.get_in("friction", m.quartz_friction, 0.0, 10.0);
    m.quartz_damping_ratio = q.get_in("damping_ratio", m.quartz_damping_ratio, 0.0, 1.0);
    m.quartz_density = q.get_positive("density_kg_per_m3", m.quartz_density);
    m.quartz_young_modulus = q.get_positive("young_modulus_Pa", m.quartz_young_modulus);
    m.quartz_poisson_ratio = q.get_in("poisson_ratio", m.quartz_poisson_ratio, -1.0, 0.5);
    auto& w = cfg.table("wall");
    m.wall_normal_stiffness =
        w.get_in("normal_stiffness_N_per_m", m.wall_normal_stiffness, 0.0, 1e16);
    m.wall_damping_ratio = w.get_in("damping_ratio", m.wall_damping_ratio, 0.0, 1.0);
    auto& b = cfg.table("bitumen");
    if (b.has("reference_temperature_C"))
        m.reference_temperature_C = b.get_in("reference_temperature_C", 0.0, -273.15, 1000.0);
    {
        const std::string shift = b.get_or<std::string>("shift", "best");
        try {
            m.shift = calibrate::parse_shift_choice(shift);
        } catch (const input_error& e) {
            throw input_error(
                viscodem::detail::concat(cfg.where(), ": ", b.path("shift"), ": ", e.what()));
        }
    }
    m.window = {b.get_positive("window_lo_rad_s", m.window.lo_rad_s),
                b.get_positive("window_hi_rad_s", m.window.hi_rad_s)};
    if (!(m.window.lo_rad_s < m.window.hi_rad_s))
        throw input_error(viscodem::detail::concat(
            cfg.where(), ": ", b.path("window_lo_rad_s"), " = ", m.window.lo_rad_s,
            " must be below ", b.path("window_hi_rad_s"), " = ", m.window.hi_rad_s));
    m.bitumen_poisson_ratio = b.get_in("poisson_ratio", m.bitumen_poisson_ratio, -1.0, 0.5);
    m.bitumen_friction = b.get_in("friction", m.bitumen_friction, 0.0, 10.0);
    m.bond_gap_ratio = b.get_in("bond_gap_ratio", m.bond_gap_ratio, 0.0, 10.0);
    m.bitumen_density = b.get_positive("density_kg_per_m3", m.bitumen_density);
    m.bitumen_bulk_modulus = b.get_positive("bulk_modulus_Pa", m.bitumen_bulk_modulus);
    auto& fi = cfg.table("films");
    m.films = fi.get_or("enabled", m.films);
    m.film_min_gap = fi.get_positive("min_gap_m", m.film_min_gap);
    m.film_cutoff_ratio = fi.get_in("cutoff_ratio", m.film_cutoff_ratio, 1e-6, 1.0);
    const std::string scheme = b.get_or<std::string>("scheme", "central");
    if (scheme != "central" && scheme != "exact")
        throw input_error(viscodem::detail::concat(cfg.where(), ": ", b.path("scheme"),
                                                   " must be \"central\" or \"exact\", got \"",
                                                   scheme, "\""));
    m.burgers_scheme = scheme == "exact" ? BurgersScheme::exact : BurgersScheme::central;
    auto& wa = cfg.table("water");
    m.surface_tension = wa.get_positive("surface_tension_N_per_m", m.surface_tension);
    m.contact_angle_deg = wa.get_in("contact_angle_deg", m.contact_angle_deg, 0.0, 90.0);
    m.bridge_depth = wa.get_positive("bridge_depth_m", m.bridge_depth);

    auto& s = cfg.table("consolidation");
    c.safety_factor = s.get_in("safety_factor", c.safety_factor, 1e-6, 1.0);
    c.local_damping = s.get_in("local_damping", c.local_damping, 0.0, 1.0);
    c.gain_factor = s.get_in("gain_factor", c.gain_factor, 1e-6, 1.0);
    c.max_velocity = s.get_positive("max_velocity_m_per_s", c.max_velocity);
    c.tolerance = s.get_in("tolerance", c.tolerance, 1e-9, 1.0);
    c.kinetic_ratio = s.get_in("kinetic_ratio", c.kinetic_ratio, 1e-15, 1.0);
    c.hold_steps = s.get_count("hold_steps", c.hold_steps, 0, 100000000);
    c.max_steps = s.get_count("max_steps", c.max_steps, 1, 10000000000);
    c.mass_scaling = s.get_or("mass_scaling", c.mass_scaling);
    c.relaxation_times = s.get_in("relaxation_times", c.relaxation_times, 0.0, 1e6);
    c.creep_tolerance = s.get_in("creep_tolerance", c.creep_tolerance, 0.0, 1.0);
    c.relaxation_steps = s.get_count("relaxation_steps", c.relaxation_steps, 1, 1000000000);
    c.max_mass_scaling = s.get_in("max_mass_scaling", c.max_mass_scaling, 1.0, 1e20);
    {
        const std::string control = s.get_or<std::string>("control", "platens");
        try {
            c.control = parse_wall_control(control);
        } catch (const input_error& e) {
            throw input_error(
                viscodem::detail::concat(cfg.where(), ": ", s.path("control"), ": ", e.what()));
        }
    }
    c.platen_mass = s.get_in("platen_mass_kg", c.platen_mass, 0.0, inf);
    c.platen_damping = s.get_in("platen_damping", c.platen_damping, 0.0, 0.999);
    c.platen_max_velocity =
        s.get_in("platen_max_velocity_m_per_s", c.platen_max_velocity, 0.0, 1e6);
    c.history_every = s.get_count("history_every", c.history_every, 1, 1000000000);
    r.checkpoint = read_checkpoint_options(cfg);
    c.guard = read_run_guard(cfg);

    auto& im = cfg.table("micrograph");
    MicrographOptions& mo = r.micrograph;
    mo.quartz_fill.max_radius =
        im.get_in("quartz_max_radius_px", mo.quartz_fill.max_radius, 0.5, 10000.0);
    mo.quartz_fill.min_radius =
        im.get_in("quartz_min_radius_px", mo.quartz_fill.min_radius, 0.5, 10000.0);
    if (mo.quartz_fill.min_radius > mo.quartz_fill.max_radius)
        throw input_error(viscodem::detail::concat(
            cfg.where(), ": ", im.path("quartz_min_radius_px"), " = ", mo.quartz_fill.min_radius,
            " exceeds ", im.path("quartz_max_radius_px"), " = ", mo.quartz_fill.max_radius));
    mo.quartz_fill.max_pebbles =
        int(im.get_integer_in("quartz_max_pebbles", mo.quartz_fill.max_pebbles, 1, 4096));
    mo.bitumen_min_fraction = im.get_in("bitumen_min_fraction", mo.bitumen_min_fraction, 1e-9, 1.0);
    mo.bridge_gap_px = im.get_in("bridge_gap_px", mo.bridge_gap_px, 0.0, 1000.0);
    mo.crop_x = int(im.get_integer_in("crop_x_px", 0, 0, 1000000));
    mo.crop_y = int(im.get_integer_in("crop_y_px", 0, 0, 1000000));
    mo.crop_width = int(im.get_integer_in("crop_width_px", 0, 0, 1000000));
    mo.crop_height = int(im.get_integer_in("crop_height_px", 0, 0, 1000000));
    mo.water_mass_fraction = im.get_in("water_mass_fraction", mo.water_mass_fraction, 0.0, 0.49);
    mo.water_films.thickness_px =
        im.get_in("water_film_px", mo.water_films.thickness_px, 1.0, 100.0);
    mo.water_films.seed = std::uint64_t(im.get_integer_in(
        "water_film_seed", std::int64_t(mo.water_films.seed), 0, std::int64_t(1) << 53));
    if (!r.psd_csv.empty() && mo.water_mass_fraction > 0.0)
        throw input_error(viscodem::detail::concat(
            cfg.where(), ": ", im.path("water_mass_fraction"), " = ", mo.water_mass_fraction,
            " applies to image_png only; the sieve-curve sample "
            "takes its water from its volume fractions"));
    for (const char* key : {"water_film_px", "water_film_seed"})
        if (im.has(key) && !(mo.water_mass_fraction > 0.0))
            throw input_error(viscodem::detail::concat(
                cfg.where(), ": ", im.path(key), " is used only with ",
                im.path("water_mass_fraction"), " > 0 (and image_png); set that, or leave it out"));
    const bool crop_given = mo.crop_x || mo.crop_y || mo.crop_width || mo.crop_height;
    if (!r.psd_csv.empty() && (r.quick || crop_given))
        throw input_error(viscodem::detail::concat(
            cfg.where(), ": ", cfg.path("quick"), " and the ", im.path("crop_*_px"),
            " keys apply to image_png only, not to psd_csv (the "
            "PSD sample is cut from its packing)"));
    if (r.quick && crop_given)
        throw input_error(viscodem::detail::concat(cfg.where(), ": ", cfg.path("quick"),
                                                   " = true and the ", im.path("crop_*_px"),
                                                   " keys both choose the crop: give one of them"));
    auto& ps = cfg.table("psd");
    r.psd.seed = std::uint64_t(
        ps.get_integer_in("seed", std::int64_t(r.psd.seed), 0, std::int64_t(1) << 53));
    r.psd.grains = ps.get_count("grains", r.psd.grains, 4, 40000);
    r.psd.aspect = ps.get_in("aspect", r.psd.aspect, 0.05, 20.0);
    r.psd.pixel_size = ps.get_in("pixel_size_m", r.psd.pixel_size, 1e-9, 1.0);
    r.psd.water_film_px = ps.get_in("water_film_px", r.psd.water_film_px, 1.0, 100.0);
    GrainShapeOptions& gs = r.psd.shapes;
    gs.count = ps.get_count("shapes", gs.count, 0, 1000);
    gs.aspect_min = ps.get_in("grain_aspect_min", gs.aspect_min, 0.05, 1.0);
    gs.aspect_max = ps.get_in("grain_aspect_max", gs.aspect_max, 0.05, 1.0);
    if (gs.aspect_min > gs.aspect_max)
        throw input_error(viscodem::detail::concat(
            cfg.where(), ": ", ps.path("grain_aspect_min"), " = ", gs.aspect_min, " exceeds ",
            ps.path("grain_aspect_max"), " = ", gs.aspect_max));
    gs.roughness = ps.get_in("grain_roughness", gs.roughness, 0.0, 0.15);
    gs.max_pebbles = int(ps.get_integer_in("grain_max_pebbles", gs.max_pebbles, 2, 64));
    gs.seed = std::uint64_t(
        ps.get_integer_in("shape_seed", std::int64_t(gs.seed), 0, std::int64_t(1) << 53));
    cfg.finish();

    m.validate();
    c.validate();
    r.psd.validate();
    if (!r.image_png.empty() && r.meta_json.empty())
        require_positive(
            viscodem::detail::concat(cfg.where(), ": pixel_size_m (needed without meta_json)"),
            r.pixel_size);
    return r;
}

/// The sample the config names.
inline OilSandSample build_sample(const RunConfig& r) {
    if (!r.psd_csv.empty()) {
        return sample_from_psd(read_sieve_csv(r.psd_csv), r.model, r.psd, r.micrograph);
    }
    MicrographInfo info;
    if (!r.meta_json.empty()) info = read_micrograph_json(r.meta_json);
    info.image = r.image_png;
    if (!r.labels_png.empty()) info.grain_labels = r.labels_png;
    if (r.pixel_size > 0.0) info.pixel_size = r.pixel_size;
    MicrographOptions o = r.micrograph;
    const RgbImage probe = read_png_rgb(info.image);
    if (r.quick) {
        const MicrographOptions qk = MicrographOptions::quick(probe.width, probe.height);
        o.crop_x = qk.crop_x;
        o.crop_y = qk.crop_y;
        o.crop_width = qk.crop_width;
        o.crop_height = qk.crop_height;
    }
    o.bitumen_radius_px = r.model.bitumen_disc_radius / info.pixel_size;
    o.quartz_density = r.model.quartz_density;
    o.bitumen_density = r.model.bitumen_density;
    o.thickness = r.model.thickness;
    return sample_from_image(info, o);
}

} // namespace viscodem::oilsand
