#pragma once
// A scene from a TOML file (docs/user-guide.md, "Scenes without C++", lists every key):
//
//   const scene::Spec s = scene::read_scene("scene.toml");
//
// Every key carries its unit; every value is checked where it is read, and the error names the
// file, the key with its table path, the value and its line. Keys nobody reads are refused
// (Config::finish), with the nearest known key; keys of another law or stage type are unknown
// there too. A phase pair that occurs without a law is refused naming the pair and the discs
// that bring it. Needs toml++ (the component io).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "viscodem/io/config.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/scene/spec.hpp"

namespace viscodem::scene {

/// The most discs a sieve curve may give one group (a bound on memory, not on what runs well).
inline constexpr double max_discs = 1e7;

namespace detail {
using viscodem::detail::concat;

inline std::string at_line(const Config& c, const std::string& key) {
    const auto l = c.line(key);
    return l ? concat(c.path(key), ", line ", *l) : c.path(key);
}
inline std::string table_at(const Config& c, const std::string& name) {
    const auto l = c.header_line();
    return l ? concat(name, ", line ", *l) : name;
}

/// A required number in [lo, hi] (finite unless hi is infinite).
inline double number(Config& c, const std::string& key, double lo, double hi) {
    const double v = c.get<double>(key);
    if (!(v >= lo && v <= hi) || std::isnan(v) || (std::isinf(v) && !std::isinf(hi)))
        throw c.key_error(key, concat(c.path(key), " must be in [", lo, ", ", hi, "], got ", v));
    return v;
}
inline double positive(Config& c, const std::string& key) {
    const double v = c.get<double>(key);
    if (!(std::isfinite(v) && v > 0.0))
        throw c.key_error(key, concat(c.path(key), " must be > 0, got ", v));
    return v;
}
inline double non_negative(Config& c, const std::string& key, double fallback) {
    const double v = c.get_or(key, fallback);
    if (!(std::isfinite(v) && v >= 0.0))
        throw c.key_error(key, concat(c.path(key), " must be >= 0, got ", v));
    return v;
}
/// An optional fraction in [0, 1).
inline double below_one(Config& c, const std::string& key, double fallback) {
    const double v = c.get_or(key, fallback);
    if (!(v >= 0.0 && v < 1.0))
        throw c.key_error(key, concat(c.path(key), " must be in [0, 1), got ", v));
    return v;
}
/// One of `names`, by index.
template <class Names>
std::size_t choice(Config& c, const std::string& key, const Names& names,
                   std::optional<std::string> fallback = std::nullopt) {
    const std::string v = fallback ? c.get_or(key, *fallback) : c.get<std::string>(key);
    std::string list;
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (v == names[k]) return k;
        list += concat(k == 0 ? "" : k + 1 == names.size() ? " or " : ", ", names[k]);
    }
    throw c.key_error(key, concat(c.path(key), " must be ", list, ", got '", v, "'"));
}

inline Linear::Params read_linear(Config& t) {
    Linear::Params p;
    p.normal_stiffness = positive(t, "normal_stiffness_N_per_m");
    p.tangential_stiffness = non_negative(t, "tangential_stiffness_N_per_m", 0.0);
    p.friction = number(t, "friction", 0.0, std::numeric_limits<double>::infinity());
    p.normal_damping_ratio = below_one(t, "normal_damping_ratio", 0.0);
    p.tangential_damping_ratio = below_one(t, "tangential_damping_ratio", 0.0);
    p.no_tension = !t.get_or("tension", false);
    return p;
}

inline Burgers::Params read_burgers(Config& t) {
    Burgers::Params p;
    const auto element = [&](const std::string& side) {
        return BurgersElement{positive(t, side + "_maxwell_stiffness_N_per_m"),
                              positive(t, side + "_maxwell_viscosity_N_s_per_m"),
                              positive(t, side + "_kelvin_stiffness_N_per_m"),
                              positive(t, side + "_kelvin_viscosity_N_s_per_m")};
    };
    p.normal = element("normal");
    p.shear = element("shear");
    p.friction = number(t, "friction", 0.0, std::numeric_limits<double>::infinity());
    p.tension = t.get_or("tension", false);
    p.bond_gap = non_negative(t, "bond_gap_m", 0.0);
    if (p.bond_gap > 0.0 && !p.tension)
        throw t.key_error("bond_gap_m", concat(t.path("bond_gap_m"), " = ", p.bond_gap,
                                               " m needs tension = true (a bond carries tension)"));
    const std::array<std::string_view, 2> schemes = {"exact", "central"};
    p.scheme =
        choice(t, "scheme", schemes, "exact") == 0 ? BurgersScheme::exact : BurgersScheme::central;
    return p;
}

inline capillary::Params read_capillary(Config& t) {
    capillary::Params p;
    p.bridge_volume = positive(t, "bridge_volume_m3");
    p.surface_tension = positive(t, "surface_tension_N_per_m");
    p.contact_angle_deg = t.get_in("contact_angle_deg", 0.0, 0.0, 89.999);
    const std::array<std::string_view, 2> ruptures = {"lian", "willett"};
    p.rupture = choice(t, "rupture", ruptures, "lian") == 0 ? capillary::Rupture::lian
                                                            : capillary::Rupture::willett;
    p.viscosity = non_negative(t, "capillary_viscosity_Pa_s", 0.0);
    return p;
}

/// One [contacts.<pair>] table: its law and that law's keys (the only ones it may hold).
inline Law::Params read_law(Config& t) {
    const std::size_t k = choice(t, "law", law_names);
    Law::Params p;
    switch (k) {
    case 0:
        p = Law::make<Linear>(read_linear(t));
        break;
    case 1:
        p = Law::make<Burgers>(read_burgers(t));
        break;
    case 2:
        p = Law::make<Sum<Linear, Capillary<>>>({read_linear(t), read_capillary(t)});
        break;
    default:
        p = Law::make<Sum<Burgers, Capillary<>>>({read_burgers(t), read_capillary(t)});
        break;
    }
    try {
        Law::validate(p);
    } catch (const input_error& e) {
        throw t.key_error("law", concat(t.path("law"), " = '", law_names[k], "': ", e.what()));
    }
    return p;
}

inline DiscGroup read_discs(Config& g, const std::string& name, const Spec& s,
                            const std::filesystem::path& folder) {
    DiscGroup d;
    d.where = table_at(g, name);
    const std::string phase_name = g.get<std::string>("phase");
    if (const auto p = parse_phase(phase_name)) {
        d.phase = *p;
    } else {
        throw g.key_error(
            "phase",
            concat(g.path("phase"), " must be quartz, bitumen or water, got '", phase_name, "'"));
    }
    d.where = concat(d.where, " (", phase_name, ")");
    d.density = positive(g, "density_kg_per_m3");
    const bool listed = g.has("x_m") || g.has("y_m") || g.has("radius_m");
    const bool sieved = g.has("sieve_opening_mm") || g.has("percent_passing") || g.has("sieve_csv");
    if (listed == sieved)
        throw input_error(concat(s.source, ": ", d.where,
                                 ": give either a list (x_m, y_m, radius_m) or a sieve curve "
                                 "(sieve_opening_mm and percent_passing, or sieve_csv, with "
                                 "area_fraction), ",
                                 listed ? "not both" : "got neither"));
    if (listed) {
        const auto x = g.get<std::vector<double>>("x_m"), y = g.get<std::vector<double>>("y_m");
        const auto r = g.get<std::vector<double>>("radius_m");
        const auto vx = g.get_or("velocity_x_m_per_s", std::vector<double>(x.size(), 0.0));
        const auto vy = g.get_or("velocity_y_m_per_s", std::vector<double>(x.size(), 0.0));
        for (const char* key : {"y_m", "radius_m", "velocity_x_m_per_s", "velocity_y_m_per_s"}) {
            const std::size_t n = g.get_or(key, std::vector<double>(x.size())).size();
            if (n != x.size())
                throw g.key_error(key, concat(g.path(key), " has ", n, " values, x_m has ",
                                              x.size(), ": one per disc"));
        }
        if (x.empty()) throw g.key_error("x_m", concat(g.path("x_m"), " lists no disc"));
        for (std::size_t i = 0; i < x.size(); ++i) {
            const auto bad = [&](const char* key, double v, std::string_view why) {
                return g.key_error(key, concat(g.path(key), "[", i + 1, "] = ", v, ": ", why));
            };
            if (!(std::isfinite(r[i]) && r[i] > 0.0)) throw bad("radius_m", r[i], "must be > 0");
            for (const auto& [key, v] :
                 {std::pair{"velocity_x_m_per_s", vx[i]}, std::pair{"velocity_y_m_per_s", vy[i]}})
                if (!std::isfinite(v)) throw bad(key, v, "must be finite");
            const double lo = s.periodic ? 0.0 : r[i];
            const auto outside = [&](double c, double size) {
                return !(c >= lo && (s.periodic ? c < size : c <= size - r[i]));
            };
            const std::string_view where =
                s.periodic ? "must lie in the periodic cell" : "the disc must lie inside the box";
            if (outside(x[i], s.width)) throw bad("x_m", x[i], where);
            if (outside(y[i], s.height)) throw bad("y_m", y[i], where);
            d.listed.push_back({.center = {x[i], y[i]},
                                .radius = r[i],
                                .density = d.density,
                                .phase = d.phase,
                                .velocity = {vx[i], vy[i]}});
        }
        return d;
    }
    if (g.has("sieve_csv")) {
        if (g.has("sieve_opening_mm") || g.has("percent_passing"))
            throw g.key_error("sieve_csv", concat(g.path("sieve_csv"),
                                                  ": give the sieve curve once, as a file or as "
                                                  "sieve_opening_mm and percent_passing"));
        std::filesystem::path file = g.get<std::string>("sieve_csv");
        if (file.is_relative()) file = folder / file;
        try {
            d.sieve = read_sieve_csv(file.string());
        } catch (const input_error& e) {
            throw g.key_error("sieve_csv", concat(g.path("sieve_csv"), ": ", e.what()));
        }
    } else {
        SieveCurve c;
        c.opening = g.get<std::vector<double>>("sieve_opening_mm");
        for (double& o : c.opening) o *= 1e-3;
        c.passing = g.get<std::vector<double>>("percent_passing");
        d.sieve = c;
    }
    try {
        d.sieve->validate(g.path("sieve_opening_mm"));
    } catch (const input_error& e) {
        const std::string key = g.has("sieve_csv") ? "sieve_csv" : "percent_passing";
        throw g.key_error(key, e.what());
    }
    d.area_fraction = g.get<double>("area_fraction");
    if (!(d.area_fraction > 0.0 && d.area_fraction < 1.0))
        throw g.key_error("area_fraction", concat(g.path("area_fraction"),
                                                  " must be in (0, 1), got ", d.area_fraction));
    // No disc is below the smallest sieve: the count is at most this, checked before the
    // sizes are drawn (a sieve of nanometres in a metre box would fill the memory).
    const double smallest = d.sieve->opening.front();
    const double most =
        d.area_fraction * s.width * s.height / (std::numbers::pi / 4.0 * smallest * smallest);
    if (!(most <= max_discs))
        throw g.key_error("area_fraction", concat(g.path("area_fraction"), " = ", d.area_fraction,
                                                  " of the domain in discs down to ",
                                                  smallest * 1e3, " mm would be up to ", most,
                                                  " discs; a scene takes at most ", max_discs));
    return d;
}

inline Stage read_stage(Config& t, std::size_t index, const Spec& s) {
    Stage st;
    st.type = StageType(choice(t, "type", stage_type_names));
    const std::string type_name(stage_type_names[std::size_t(st.type)]);
    st.where = concat(table_at(t, concat("stages[", index, "]")), ", ", type_name);
    st.name = t.get_or("name", concat(index, "_", type_name));
    if (st.name.empty() || !std::all_of(st.name.begin(), st.name.end(), [](unsigned char c) {
            return std::isalnum(c) || c == '_' || c == '-';
        }))
        throw t.key_error("name", concat(t.path("name"), " must be letters, digits, _ or -, got '",
                                         st.name, "'"));
    // Without an interval: every 100 steps (with a fixed dt, as 100 dt).
    const double csv = s.output.csv_interval > 0.0 ? s.output.csv_interval : 100.0 * s.time_step;
    st.csv_interval = t.has("csv_interval_s") ? positive(t, "csv_interval_s") : csv;
    st.vtk_interval = non_negative(t, "vtk_interval_s", s.output.vtk_interval);
    const bool damped = st.type == StageType::pour || st.type == StageType::servo;
    st.local_damping = below_one(t, "local_damping", damped ? 0.7 : 0.0);
    const auto needs_box = [&] {
        if (s.periodic)
            throw t.key_error("type", concat(t.path("type"), " = '", type_name,
                                             "' needs the walls of a box; a periodic cell has "
                                             "none"));
    };
    switch (st.type) {
    case StageType::pour:
        needs_box();
        st.duration = positive(t, "duration_s");
        st.kinetic_energy_ratio = t.get_positive("kinetic_energy_ratio", st.kinetic_energy_ratio);
        if (s.gravity == Vec2{})
            throw t.key_error(
                "type", concat(t.path("type"), " = 'pour' needs gravity: gravity_m_per_s2 is 0"));
        break;
    case StageType::servo: {
        needs_box();
        st.stress = positive(t, "stress_Pa");
        st.duration = positive(t, "duration_s");
        st.tolerance = t.get_in("tolerance", st.tolerance, 1e-9, 0.5);
        st.settle_ratio = t.get_positive("settle_ratio", st.settle_ratio);
        st.max_wall_velocity = t.get_positive("max_wall_velocity_m_per_s", st.max_wall_velocity);
        st.platen_damping = below_one(t, "platen_damping", st.platen_damping);
        const auto walls =
            t.get_or("walls", std::vector<std::string>(wall_names.begin(), wall_names.end()));
        if (walls.empty()) throw t.key_error("walls", concat(t.path("walls"), " names no wall"));
        for (const std::string& w : walls) {
            const auto it = std::find(wall_names.begin(), wall_names.end(), w);
            if (it == wall_names.end())
                throw t.key_error("walls",
                                  concat(t.path("walls"),
                                         ": walls are bottom, right, top and left, got '", w, "'"));
            const auto k = std::size_t(it - wall_names.begin());
            if (std::find(st.walls.begin(), st.walls.end(), k) != st.walls.end())
                throw t.key_error("walls", concat(t.path("walls"), " names '", w, "' twice"));
            st.walls.push_back(k);
        }
        break;
    }
    case StageType::hold:
        st.duration = positive(t, "duration_s");
        break;
    case StageType::haversine:
        needs_box();
        st.seating_stress = number(t, "seating_stress_Pa", 0.0, 1e300);
        st.amplitude = positive(t, "amplitude_Pa");
        st.frequency = positive(t, "frequency_Hz");
        st.cycles = positive(t, "cycles");
        st.confining_stress = non_negative(t, "confining_stress_Pa", 0.0);
        st.platen_mass = non_negative(t, "platen_mass_kg", 0.0);
        st.duration = st.cycles / st.frequency;
        break;
    }
    return st;
}

/// time_step_s (fixed) or time_step_fraction (dt / dt_crit kept) with its optional
/// max_time_step_s and min_time_step_s: one of the two, each checked where it is read.
inline void read_time_step(Config& cfg, Spec& s) {
    const bool fixed = cfg.has("time_step_s"), automatic = cfg.has("time_step_fraction");
    if (fixed && automatic)
        throw cfg.key_error("time_step_fraction",
                            concat("give one of time_step_s (a fixed step) and time_step_fraction "
                                   "(dt kept at that fraction of dt_crit), not both"));
    if (!fixed && !automatic)
        throw input_error(concat(s.source, ": missing key 'time_step_s' (a fixed step [s]) or "
                                           "'time_step_fraction' (dt kept at that fraction of "
                                           "dt_crit)"));
    if (fixed) {
        for (const char* key : {"max_time_step_s", "min_time_step_s"})
            if (cfg.has(key))
                throw cfg.key_error(key, concat(key, " bounds an automatic step: it needs "
                                                     "time_step_fraction, not time_step_s"));
        s.time_step = positive(cfg, "time_step_s");
        s.time_step_line = cfg.line("time_step_s");
        return;
    }
    AutoTimeStep a;
    a.fraction = cfg.get<double>("time_step_fraction");
    if (!(a.fraction > 0.0 && a.fraction <= 1.0))
        throw cfg.key_error(
            "time_step_fraction",
            concat("time_step_fraction (dt / dt_crit) must be in (0, 1], got ", a.fraction));
    if (cfg.has("max_time_step_s")) a.max_step = positive(cfg, "max_time_step_s");
    if (cfg.has("min_time_step_s")) a.min_step = positive(cfg, "min_time_step_s");
    if (a.max_step > 0.0 && a.min_step > a.max_step)
        throw cfg.key_error("min_time_step_s", concat("min_time_step_s = ", a.min_step,
                                                      " is above max_time_step_s = ", a.max_step));
    s.auto_time_step = a;
    s.time_step_line = cfg.line("time_step_fraction");
}

} // namespace detail

/// Reads the scene of `cfg` and refuses every key it did not read (cfg.finish()). Relative
/// paths in it (sieve_csv) are taken from `folder`.
inline Spec read_scene(Config& cfg, const std::filesystem::path& folder = {}) {
    using namespace detail;
    Spec s;
    s.source = cfg.where();
    read_time_step(cfg, s);
    const auto g = cfg.get_or("gravity_m_per_s2", std::vector<double>{0.0, 0.0});
    if (g.size() != 2 || !std::isfinite(g[0]) || !std::isfinite(g[1]))
        throw cfg.key_error("gravity_m_per_s2",
                            concat("gravity_m_per_s2 must be two finite numbers [x, y], got ",
                                   g.size(), " values"));
    s.gravity = {g[0], g[1]};
    s.thickness = cfg.get_positive("thickness_m", s.thickness);
    s.threads = int(cfg.get_integer_in("threads", s.threads, 0, 4096));
    s.seed = std::uint64_t(cfg.get_integer_in("seed", std::int64_t(s.seed), 0,
                                              std::numeric_limits<std::int64_t>::max()));
    s.lattice_gap = cfg.get_in("lattice_gap", s.lattice_gap, 1e-6, 10.0);

    if (cfg.has("box") == cfg.has("periodic"))
        throw input_error(concat(s.source, ": give one of [box] and [periodic] (the domain), ",
                                 cfg.has("box") ? "not both" : "got neither"));
    s.periodic = cfg.has("periodic");
    const std::string domain = s.periodic ? "periodic" : "box";
    Config& d = cfg.table(domain);
    s.width = positive(d, "width_m");
    s.height = positive(d, "height_m");
    s.domain_where =
        concat("the walls of [box]", cfg.line("box") ? concat(", line ", *cfg.line("box")) : "");

    Config& out = cfg.table("output");
    s.output.csv_interval = out.has("csv_interval_s") ? positive(out, "csv_interval_s") : 0.0;
    s.output.vtk_interval = non_negative(out, "vtk_interval_s", 0.0);
    s.output.vtk = out.get_or("vtk", true);
    const std::array<std::string_view, 2> formats = {"binary", "ascii"};
    s.output.vtk_format =
        choice(out, "vtk_format", formats, "binary") == 0 ? VtkFormat::binary : VtkFormat::ascii;
    if (out.has("packing_window")) {
        if (s.periodic)
            throw out.key_error("packing_window", concat(out.path("packing_window"),
                                                         ": a periodic cell is measured whole"));
        const auto w = out.get<std::vector<double>>("packing_window");
        if (w.size() != 4 || !(w[0] >= 0.0 && w[0] < w[2] && w[2] <= 1.0) ||
            !(w[1] >= 0.0 && w[1] < w[3] && w[3] <= 1.0))
            throw out.key_error("packing_window",
                                concat(out.path("packing_window"),
                                       " must be [x0, y0, x1, y1], fractions of the box with "
                                       "0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1"));
        s.output.packing_window = {w[0], w[1], w[2], w[3]};
    }

    const auto groups = cfg.tables("discs");
    if (groups.empty()) throw input_error(concat(s.source, ": no discs: add a [[discs]] table"));
    for (std::size_t k = 0; k < groups.size(); ++k)
        s.discs.push_back(read_discs(*groups[k], concat("discs[", k + 1, "]"), s, folder));

    Config& contacts = cfg.table("contacts");
    for (PhaseId a : disc_phases)
        for (PhaseId b : {phase::quartz, phase::bitumen, phase::water, phase::wall}) {
            if (b != phase::wall && b < a) continue;
            const std::string ab = concat(phase::name(a), "_", phase::name(b));
            const std::string ba = concat(phase::name(b), "_", phase::name(a));
            if (contacts.has(ab) && a != b && contacts.has(ba))
                throw contacts.key_error(ba, concat("[", contacts.path(ab), "] and [",
                                                    contacts.path(ba),
                                                    "] are the same phase pair: give it once"));
            const std::string key = contacts.has(ab) ? ab : contacts.has(ba) ? ba : "";
            if (key.empty()) continue;
            if (b == phase::wall && s.periodic)
                throw contacts.key_error(
                    key, concat("[", contacts.path(key), "]: a periodic cell has no walls"));
            const std::size_t r = rule_of(a, b);
            s.laws[r] = read_law(contacts.table(key));
            s.law_where[r] = at_line(contacts, key);
        }

    const auto stages = cfg.tables("stages");
    if (stages.empty())
        throw input_error(concat(s.source, ": no stages: add a [[stages]] table (type = \"pour\", "
                                           "\"servo\", \"hold\" or \"haversine\")"));
    for (std::size_t k = 0; k < stages.size(); ++k) {
        s.stages.push_back(read_stage(*stages[k], k + 1, s));
        for (std::size_t j = 0; j < k; ++j)
            if (s.stages[j].name == s.stages[k].name)
                throw stages[k]->key_error("name",
                                           concat(stages[k]->path("name"), " = '", s.stages[k].name,
                                                  "' is the name of ", s.stages[j].where, " too"));
    }
    cfg.finish();

    if (const auto pair = uncovered_pair(s)) {
        const auto [a, b] = *pair;
        throw input_error(concat(s.source, ": no law for the phase pair (", phase::name(a), ", ",
                                 phase::name(b), "): add a table [contacts.", phase::name(a), "_",
                                 phase::name(b), "] with a law (", where_phase(s, a),
                                 a == b ? "" : concat("; ", where_phase(s, b)), ")"));
    }
    return s;
}

inline Spec read_scene(const std::string& path) {
    Config cfg = Config::load(path);
    return read_scene(cfg, std::filesystem::path(path).parent_path());
}

} // namespace viscodem::scene
