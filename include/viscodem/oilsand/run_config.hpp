#pragma once
// The oil-sand sample run read from a strict TOML config (docs/oil-sand-sample.md lists every
// key). Relative paths are resolved against the config file's folder. Exactly one of psd_csv and
// image_png; unknown keys are an error.
#include <filesystem>
#include <string>

#include "viscodem/io/config.hpp"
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
};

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
        throw input_error(detail::concat(cfg.where(),
                                         ": give exactly one of 'psd_csv' and "
                                         "'image_png' (got ",
                                         r.psd_csv.empty() ? "neither" : "both", ")"));
    r.pixel_size = cfg.get_or("pixel_size_m", 0.0);
    r.quick = cfg.get_or("quick", false);
    OilSandParameters& m = r.model;
    m.temperature_C = cfg.get_or("temperature_C", m.temperature_C);
    m.bitumen_disc_radius = cfg.get_or("bitumen_disc_radius_m", m.bitumen_disc_radius);
    m.dsr_csv = path("dsr_csv");
    if (m.dsr_csv.empty())
        throw input_error(detail::concat(cfg.where(), ": missing key 'dsr_csv'"));
    m.thickness = cfg.get_or("thickness_m", m.thickness);
    ConsolidationOptions& c = r.consolidation;
    c.target_stress = cfg.get_or("target_stress_Pa", c.target_stress);

    auto& q = cfg.table("quartz");
    m.quartz_normal_stiffness = q.get_or("normal_stiffness_N_per_m", m.quartz_normal_stiffness);
    m.quartz_stiffness_ratio = q.get_or("stiffness_ratio", m.quartz_stiffness_ratio);
    m.quartz_to_bitumen_stiffness =
        q.get_or("to_bitumen_stiffness_ratio", m.quartz_to_bitumen_stiffness);
    m.quartz_friction = q.get_or("friction", m.quartz_friction);
    m.quartz_damping_ratio = q.get_or("damping_ratio", m.quartz_damping_ratio);
    m.quartz_density = q.get_or("density_kg_per_m3", m.quartz_density);
    m.quartz_young_modulus = q.get_or("young_modulus_Pa", m.quartz_young_modulus);
    m.quartz_poisson_ratio = q.get_or("poisson_ratio", m.quartz_poisson_ratio);
    auto& w = cfg.table("wall");
    m.wall_normal_stiffness = w.get_or("normal_stiffness_N_per_m", m.wall_normal_stiffness);
    m.wall_damping_ratio = w.get_or("damping_ratio", m.wall_damping_ratio);
    auto& b = cfg.table("bitumen");
    m.reference_temperature_C = b.get_or("reference_temperature_C", m.reference_temperature_C);
    m.shift = calibrate::parse_shift_form(b.get_or<std::string>("shift", "arrhenius"));
    m.window = {b.get_or("window_lo_rad_s", m.window.lo_rad_s),
                b.get_or("window_hi_rad_s", m.window.hi_rad_s)};
    m.bitumen_poisson_ratio = b.get_or("poisson_ratio", m.bitumen_poisson_ratio);
    m.bitumen_friction = b.get_or("friction", m.bitumen_friction);
    m.bond_gap_ratio = b.get_or("bond_gap_ratio", m.bond_gap_ratio);
    m.bitumen_density = b.get_or("density_kg_per_m3", m.bitumen_density);
    const std::string scheme = b.get_or<std::string>("scheme", "central");
    if (scheme != "central" && scheme != "exact")
        throw input_error(detail::concat(cfg.where(),
                                         ": bitumen.scheme must be \"central\" or "
                                         "\"exact\", got \"",
                                         scheme, "\""));
    m.burgers_scheme = scheme == "exact" ? BurgersScheme::exact : BurgersScheme::central;
    auto& wa = cfg.table("water");
    m.surface_tension = wa.get_or("surface_tension_N_per_m", m.surface_tension);
    m.contact_angle_deg = wa.get_or("contact_angle_deg", m.contact_angle_deg);
    m.bridge_depth = wa.get_or("bridge_depth_m", m.bridge_depth);

    auto& s = cfg.table("consolidation");
    c.safety_factor = s.get_or("safety_factor", c.safety_factor);
    c.local_damping = s.get_or("local_damping", c.local_damping);
    c.gain_factor = s.get_or("gain_factor", c.gain_factor);
    c.max_velocity = s.get_or("max_velocity_m_per_s", c.max_velocity);
    c.tolerance = s.get_or("tolerance", c.tolerance);
    c.kinetic_ratio = s.get_or("kinetic_ratio", c.kinetic_ratio);
    c.hold_steps = std::size_t(s.get_or("hold_steps", std::int64_t(c.hold_steps)));
    c.max_steps = std::size_t(s.get_or("max_steps", std::int64_t(c.max_steps)));
    c.mass_scaling = s.get_or("mass_scaling", c.mass_scaling);
    c.relaxation_times = s.get_or("relaxation_times", c.relaxation_times);
    c.relaxation_steps =
        std::size_t(s.get_or("relaxation_steps", std::int64_t(c.relaxation_steps)));
    c.max_mass_scaling = s.get_or("max_mass_scaling", c.max_mass_scaling);
    c.control = parse_wall_control(s.get_or<std::string>("control", "platens"));
    c.platen_mass = s.get_or("platen_mass_kg", c.platen_mass);
    c.platen_damping = s.get_or("platen_damping", c.platen_damping);
    c.history_every = std::size_t(s.get_or("history_every", std::int64_t(c.history_every)));

    auto& im = cfg.table("micrograph");
    MicrographOptions& mo = r.micrograph;
    mo.quartz_fill.max_radius = im.get_or("quartz_max_radius_px", mo.quartz_fill.max_radius);
    mo.quartz_fill.min_radius = im.get_or("quartz_min_radius_px", mo.quartz_fill.min_radius);
    mo.quartz_fill.max_pebbles = im.get_or("quartz_max_pebbles", mo.quartz_fill.max_pebbles);
    mo.bitumen_min_fraction = im.get_or("bitumen_min_fraction", mo.bitumen_min_fraction);
    mo.bridge_gap_px = im.get_or("bridge_gap_px", mo.bridge_gap_px);
    mo.crop_x = im.get_or("crop_x_px", 0);
    mo.crop_y = im.get_or("crop_y_px", 0);
    mo.crop_width = im.get_or("crop_width_px", 0);
    mo.crop_height = im.get_or("crop_height_px", 0);
    auto& ps = cfg.table("psd");
    r.psd.seed = std::uint64_t(ps.get_or("seed", std::int64_t(r.psd.seed)));
    // Each [psd] key checked here by its own name (the options' own checks name their fields).
    const auto out_of_range = [&](const char* key, auto v, auto lo, auto hi) {
        return input_error(detail::concat(cfg.where(), ": ", ps.path(key), " must be in [", lo,
                                          ", ", hi, "], got ", v));
    };
    const auto psd_number = [&](const char* key, double fallback, double lo, double hi) {
        const double v = ps.get_or(key, fallback);
        if (!(v >= lo && v <= hi)) throw out_of_range(key, v, lo, hi);
        return v;
    };
    const auto psd_integer = [&](const char* key, std::int64_t fallback, std::int64_t lo,
                                 std::int64_t hi) {
        const std::int64_t v = ps.get_or(key, fallback);
        if (v < lo || v > hi) throw out_of_range(key, v, lo, hi);
        return v;
    };
    r.psd.grains = std::size_t(psd_integer("grains", std::int64_t(r.psd.grains), 4, 40000));
    r.psd.aspect = psd_number("aspect", r.psd.aspect, 0.05, 20.0);
    r.psd.pixel_size = psd_number("pixel_size_m", r.psd.pixel_size, 1e-9, 1.0);
    r.psd.water_film_px = psd_number("water_film_px", r.psd.water_film_px, 1.0, 100.0);
    GrainShapeOptions& gs = r.psd.shapes;
    gs.count = std::size_t(psd_integer("shapes", std::int64_t(gs.count), 0, 1000));
    gs.aspect_min = psd_number("grain_aspect_min", gs.aspect_min, 0.05, 1.0);
    gs.aspect_max = psd_number("grain_aspect_max", gs.aspect_max, 0.05, 1.0);
    if (gs.aspect_min > gs.aspect_max)
        throw input_error(detail::concat(cfg.where(), ": ", ps.path("grain_aspect_min"), " = ",
                                         gs.aspect_min, " exceeds ", ps.path("grain_aspect_max"),
                                         " = ", gs.aspect_max));
    gs.roughness = psd_number("grain_roughness", gs.roughness, 0.0, 0.15);
    gs.max_pebbles = int(psd_integer("grain_max_pebbles", gs.max_pebbles, 2, 64));
    gs.seed = std::uint64_t(ps.get_or("shape_seed", std::int64_t(gs.seed)));
    cfg.finish();
    if (!r.psd_csv.empty() &&
        (r.quick || mo.crop_x || mo.crop_y || mo.crop_width || mo.crop_height))
        throw input_error(detail::concat(cfg.where(), ": ", cfg.path("quick"), " and the ",
                                         im.path("crop_*_px"),
                                         " keys apply to image_png only, not to psd_csv (the "
                                         "PSD sample is cut from its packing)"));

    m.validate();
    c.validate();
    r.psd.validate();
    require(r.pixel_size >= 0.0, detail::concat("pixel_size_m must be > 0, got ", r.pixel_size));
    if (!r.image_png.empty() && r.meta_json.empty())
        require_positive(detail::concat(cfg.where(), ": pixel_size_m (needed without meta_json)"),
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
