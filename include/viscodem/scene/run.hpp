#pragma once
// Building and running a scene (scene/spec.hpp): the assembly, the simulation, then each stage
// with its CSV rows and VTK snapshots.
//
//   scene::run_scene(spec, "out", &std::cout);
//
// writes into the folder:
//   <stage name>.csv  one row per csv interval of the stage and one at its end: time_s, step, the
//                     box walls' stresses (compression positive) and size, strains against the
//                     box at the stage's start, the contact (Love-Weber) stress over the box or
//                     cell, kinetic_energy_J, packing_fraction, contacts, time_step_s,
//                     dt_over_dt_crit; a servo or haversine stage adds its target_stress_Pa
//   summary.csv       one row per stage: how it ended and the state then
//   discs_initial.csv, discs_final.csv   every disc: phase, position, radius, mass, velocity
//   vtk/scene.pvd     snapshots for ParaView (io/vtk.hpp): the start, each stage's end, and
//                     every vtk interval
// A stage that fails (a servo that does not reach its stress in its duration) is reported as
// such in summary.csv and then thrown as scene::stage_error, after every file is written.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/vtk.hpp"
#include "viscodem/measure/porosity.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/sample/lattice.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/scene/spec.hpp"

namespace viscodem::scene {

/// A stage that did not do what it was asked (a servo that did not reach its stress).
class stage_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The box walls or the periodic cell, the listed discs, then the sieve-curve discs on a
/// lattice around them (sample/lattice.hpp). Each group draws its sizes with seed + its index.
inline Assembly build_assembly(const Spec& s) {
    using viscodem::detail::concat;
    Assembly a;
    a.thickness = s.thickness;
    if (s.periodic)
        a.domain = Domain::periodic({0.0, 0.0}, {s.width, s.height});
    else
        a.add_box_walls({0.0, 0.0}, {s.width, s.height});
    LatticeOptions lattice;
    lattice.gap = s.lattice_gap;
    lattice.seed = s.seed;
    lattice.periodic = s.periodic;
    for (const DiscGroup& g : s.discs)
        for (const DiscSpec& d : g.listed) {
            a.add_disc(d);
            lattice.obstacles.push_back({d.center, d.radius, d.phase});
        }
    std::vector<double> sizes;
    std::vector<const DiscGroup*> group;
    std::string where;
    for (std::size_t k = 0; k < s.discs.size(); ++k) {
        const DiscGroup& g = s.discs[k];
        if (!g.sieve) continue;
        const auto d = sizes_by_mass(*g.sieve, g.area_fraction * s.width * s.height,
                                     std::numbers::pi / 4.0, s.seed + k);
        if (d.empty())
            throw input_error(concat(s.source, ": ", g.where, ": area_fraction ", g.area_fraction,
                                     " is less than one disc of the sieve curve"));
        sizes.insert(sizes.end(), d.begin(), d.end());
        group.insert(group.end(), d.size(), &g);
        where += (where.empty() ? "" : "; ") + g.where;
    }
    std::vector<Vec2> at;
    try {
        at = lattice_positions(sizes, {0.0, 0.0}, {s.width, s.height}, lattice);
    } catch (const input_error& e) {
        throw input_error(concat(s.source, ": the discs of ", where, " do not fit: ", e.what()));
    }
    for (std::size_t i = 0; i < sizes.size(); ++i)
        a.add_disc({.center = at[i],
                    .radius = 0.5 * sizes[i],
                    .density = group[i]->density,
                    .phase = group[i]->phase});
    return a;
}

/// The scene's simulation. A fixed time step is checked against the critical one of a probe
/// first, so that the refusal names the key and its line, as are the automatic step's refusals
/// (below min_time_step_s, no finite step); the engine's other refusals (overlapping listed
/// discs) are prefixed with the file.
inline SceneSimulation make_simulation(const Spec& s, std::ostream* log = &std::clog) {
    using viscodem::detail::concat;
    if (const auto pair = uncovered_pair(s))
        throw input_error(concat(s.source, ": no law for the phase pair (",
                                 phase::name(pair->first), ", ", phase::name(pair->second), ")"));
    const std::string line = s.time_step_line ? concat(" (line ", *s.time_step_line, ")") : "";
    try {
        const Assembly a = build_assembly(s);
        const auto params = as_tuple(s.laws);
        Settings settings{.time_step = s.time_step,
                          .auto_time_step = s.auto_time_step,
                          .gravity = s.gravity,
                          .threads = s.threads,
                          .log = nullptr};
        if (s.auto_time_step) {
            settings.log = log;
            try {
                return SceneSimulation(a, params, settings);
            } catch (const input_error& e) {
                if (!std::string_view(e.what()).starts_with("automatic time step")) throw;
                throw input_error(concat(s.source, ": time_step_fraction = ",
                                         s.auto_time_step->fraction, ": ", e.what(), line));
            }
        }
        const double dt = s.time_step;
        settings.time_step = 1e-300;
        const double critical = SceneSimulation(a, params, settings).critical_time_step();
        if (dt > critical)
            throw input_error(
                concat(s.source, ": time_step_s = ", dt, " s is above the critical time step ",
                       critical, " s of this scene (dt/dt_crit = ", dt / critical,
                       "): reduce it, soften the contacts or make the discs heavier", line));
        settings.time_step = dt;
        settings.log = log;
        return SceneSimulation(a, params, settings);
    } catch (const input_error& e) {
        if (std::string_view(e.what()).starts_with(s.source)) throw;
        throw input_error(concat(s.source, ": ", e.what()));
    }
}

struct StageReport {
    std::string name;
    StageType type = StageType::hold;
    double start_time = 0.0, end_time = 0.0; ///< [s]
    std::size_t steps = 0;
    bool reached = true; ///< the stage's criterion was met (a pour that settled, a servo)
    std::string note;    ///< one line for the log
    double smallest_dt = 0.0, largest_dt = 0.0; ///< the time steps the stage took [s]
};

namespace detail {
using viscodem::detail::concat;

/// What a row shows of the state now.
struct Measures {
    BoxStress walls{};
    BoxGeometry box{};
    StressTensor contact{};
    double kinetic = 0.0, packing = 0.0;
    std::size_t contacts = 0;
};

template <class Sim>
Measures measure(const Sim& sim, const Spec& s) {
    const Assembly& a = sim.assembly();
    Measures m;
    double area = s.width * s.height;
    if (s.periodic) {
        double solid = 0.0;
        for (double r : a.pebble_radius) solid += std::numbers::pi * r * r;
        m.packing = solid / area;
    } else {
        m.walls = wall_stresses(a.walls, a.thickness);
        m.box = box_geometry(a.walls);
        area = m.box.area();
        const auto& f = s.output.packing_window;
        const RectangleRegion window{
            {m.box.x_left + f[0] * m.box.width(), m.box.y_bottom + f[1] * m.box.height()},
            {m.box.x_left + f[2] * m.box.width(), m.box.y_bottom + f[3] * m.box.height()}};
        m.packing = packing_fraction(a, window);
    }
    m.contact = contact_stress(sim, area);
    m.kinetic = a.kinetic_energy();
    m.contacts = sim.active_contacts();
    return m;
}

inline std::vector<std::string> state_columns(const Spec& s) {
    std::vector<std::string> c;
    if (!s.periodic)
        c = {"sigma_bottom_Pa", "sigma_right_Pa", "sigma_top_Pa",
             "sigma_left_Pa",   "width_m",        "height_m"};
    for (const char* name : {"contact_stress_xx_Pa", "contact_stress_yy_Pa", "contact_stress_xy_Pa",
                             "kinetic_energy_J", "packing_fraction"})
        c.push_back(name);
    return c;
}
inline std::vector<double> state_values(const Measures& m, const Spec& s) {
    std::vector<double> v;
    if (!s.periodic)
        v = {m.walls.bottom, m.walls.right, m.walls.top,
             m.walls.left,   m.box.width(), m.box.height()};
    for (double x :
         {m.contact.xx, m.contact.yy, 0.5 * (m.contact.xy + m.contact.yx), m.kinetic, m.packing})
        v.push_back(x);
    return v;
}

/// The observer of one stage: CSV rows and VTK snapshots at their intervals, and at the end. With
/// a fixed dt the intervals are whole numbers of steps; with an automatic one they are times (a
/// row at the first step that reaches each multiple of the interval), and a CSV interval of 0
/// is every 100 steps.
template <class Sim>
class StageRecorder {
public:
    StageRecorder(const Spec& s, const Stage& st, const std::filesystem::path& file, VtkWriter* vtk,
                  const Sim& sim, std::function<double(double)> target)
        : s_(s), target_(std::move(target)), vtk_(vtk), start_(sim.step_count()),
          start_time_(sim.time()), by_time_(s.auto_time_step.has_value()),
          every_(by_time_ ? 100 : steps(st.csv_interval, s.time_step)),
          vtk_every_(by_time_ || !(st.vtk_interval > 0.0) ? 0
                                                          : steps(st.vtk_interval, s.time_step)),
          csv_interval_(by_time_ ? st.csv_interval : 0.0),
          vtk_interval_(by_time_ ? st.vtk_interval : 0.0), next_csv_(csv_interval_),
          next_vtk_(vtk_interval_) {
        std::vector<std::string> c = {"time_s", "step"};
        const auto state = state_columns(s);
        c.insert(c.end(), state.begin(), state.end());
        if (!s.periodic) {
            c.insert(c.end(), {"strain_vertical", "strain_horizontal"});
            initial_ = box_geometry(sim.assembly().walls);
        }
        c.insert(c.end(), {"contacts", "time_step_s", "dt_over_dt_crit"});
        if (target_) c.push_back("target_stress_Pa");
        csv_ = CsvWriter(file.string(), c);
        row(sim);
    }
    void operator()(const Sim& sim) {
        const std::size_t n = sim.step_count() - start_;
        if (csv_interval_ > 0.0 ? due(next_csv_, csv_interval_, sim) : n % every_ == 0) row(sim);
        if (vtk_ && (vtk_interval_ > 0.0 ? due(next_vtk_, vtk_interval_, sim)
                                         : vtk_every_ && n % vtk_every_ == 0))
            vtk_->write(sim);
    }
    void end(const Sim& sim) {
        if (sim.step_count() != last_) row(sim);
        if (vtk_) vtk_->write(sim);
    }

private:
    static std::size_t steps(double interval, double dt) {
        return std::max<std::size_t>(1, std::size_t(std::llround(interval / dt)));
    }
    /// The stage's time has reached `next` (to half a step); moves it past the time now.
    bool due(double& next, double interval, const Sim& sim) const {
        const double elapsed = sim.time() - start_time_, half = 0.5 * sim.time_step();
        if (elapsed < next - half) return false;
        while (next <= elapsed + half) next += interval;
        return true;
    }
    void row(const Sim& sim) {
        const Measures m = measure(sim, s_);
        std::vector<double> v = {sim.time(), double(sim.step_count())};
        const auto state = state_values(m, s_);
        v.insert(v.end(), state.begin(), state.end());
        if (!s_.periodic) {
            const BoxStrain e = box_strain(initial_, m.box);
            v.insert(v.end(), {e.vertical, e.horizontal});
        }
        v.insert(v.end(),
                 {double(m.contacts), sim.time_step(), sim.time_step() / sim.critical_time_step()});
        if (target_) v.push_back(target_(sim.time()));
        csv_.row(v);
        last_ = sim.step_count();
    }

    const Spec& s_;
    std::function<double(double)> target_;
    VtkWriter* vtk_;
    CsvWriter csv_;
    std::size_t start_;
    double start_time_;
    bool by_time_;
    std::size_t every_, vtk_every_, last_ = std::size_t(-1);
    double csv_interval_, vtk_interval_, next_csv_, next_vtk_;
    BoxGeometry initial_{};
};

/// The stiffest wall contact of the scene [N/m] and its normal dashpot with the heaviest disc
/// [N s/m]: what the platens are sized with (boundary/platen.hpp).
template <class Sim>
std::pair<double, double> wall_contact(const Sim& sim, const Spec& s) {
    double heaviest = 0.0, k = 0.0, c = 0.0;
    for (double m : sim.assembly().body_mass) heaviest = std::max(heaviest, m);
    for (PhaseId p : disc_phases) {
        const Law::Params& law = s.laws[rule_of(p, phase::wall)];
        if (!Law::is_set(law)) continue;
        const double kw = Law::stiffness(law);
        k = std::max(k, kw);
        c = std::max(c, 2.0 * Law::damping_ratio(law, heaviest) * std::sqrt(heaviest * kw));
    }
    return {k, c};
}

/// The platens of a servo stage are within tolerance and the bodies settled, `needed` checks
/// (one per `every` steps) in a row.
struct ServoDone {
    const Stage& st;
    std::size_t every = 10, needed = 5, count = 0, held = 0;
    template <class Sim>
    bool operator()(const Sim& sim) {
        if (++count % every) return false;
        const Assembly& a = sim.assembly();
        bool ok = true;
        for (std::size_t w : st.walls)
            ok = ok && std::fabs(a.walls[w].normal_stress(a.thickness) - st.stress) <=
                           st.tolerance * st.stress;
        if (ok) {
            double reference = sim.stored_energy();
            if (!(reference > 0.0)) reference = sim.energy_ledger().wall_work;
            ok = a.kinetic_energy() <= st.settle_ratio * reference;
        }
        held = ok ? held + 1 : 0;
        return held >= needed;
    }
};

inline std::size_t steps_for(double duration, double dt) {
    return std::max<std::size_t>(1, std::size_t(std::ceil(duration / dt - 1e-9)));
}

/// How a stage of `duration` ends on time: with a fixed dt after steps_for(duration, dt) steps;
/// with an automatic one at the first step that reaches start + duration (to half a step), the
/// step count unbounded.
struct StageClock {
    double end_time;
    std::size_t most_steps;
    bool by_time;
    template <class Sim>
    bool over(const Sim& sim) const {
        return by_time && sim.time() >= end_time - 0.5 * sim.time_step();
    }
};
inline StageClock stage_clock(const Spec& s, double start, double duration) {
    if (s.auto_time_step) return {start + duration, std::numeric_limits<std::size_t>::max(), true};
    return {start + duration, steps_for(duration, s.time_step), false};
}

/// Runs a stage that ends on time only (hold, haversine).
template <class Sim, class... Obs>
void run_for(Sim& sim, const StageClock& clock, Obs&... obs) {
    if (clock.by_time)
        sim.run_until([&](const Sim& m) { return clock.over(m); }, clock.most_steps, obs...);
    else
        sim.run(clock.most_steps, obs...);
}

/// Runs one stage on `sim` (its boundary and damping set here).
template <class Sim>
StageReport run_stage(Sim& sim, const Spec& s, const Stage& st, const std::filesystem::path& out,
                      VtkWriter* vtk) {
    StageReport r;
    r.name = st.name;
    r.type = st.type;
    r.start_time = sim.time();
    const std::size_t start = sim.step_count();
    for (Wall& w : sim.assembly().walls) w.velocity = {}; // a platen's velocity is its state
    sim.damping() = LocalDamping{st.local_damping};
    sim.boundary().hold();
    const auto [k_wall, c_wall] = wall_contact(sim, s);
    const auto csv = out / (st.name + ".csv");
    const double t0 = sim.time();
    const StageClock clock = stage_clock(s, t0, st.duration);
    const std::size_t most = clock.most_steps;
    r.smallest_dt = r.largest_dt = sim.time_step();
    const auto track = [&r](const Sim& m) {
        r.smallest_dt = std::min(r.smallest_dt, m.time_step());
        r.largest_dt = std::max(r.largest_dt, m.time_step());
    };
    switch (st.type) {
    case StageType::pour: {
        const double potential = sim.gravitational_potential();
        std::size_t count = 0;
        const auto settled = [&](const Sim& m) {
            const double drop = potential - m.gravitational_potential();
            return drop > 0.0 && m.assembly().kinetic_energy() <= st.kinetic_energy_ratio * drop;
        };
        StageRecorder<Sim> rec(s, st, csv, vtk, sim, nullptr);
        sim.run_until(
            [&](const Sim& m) { return (++count % 20 == 0 && settled(m)) || clock.over(m); }, most,
            rec, track);
        const double drop = potential - sim.gravitational_potential();
        r.reached = settled(sim);
        r.note = concat(r.reached ? "settled" : "not settled by duration_s", ": kinetic energy ",
                        sim.assembly().kinetic_energy(), " J, ", drop,
                        " J of potential energy released (kinetic_energy_ratio ",
                        st.kinetic_energy_ratio, ")");
        break;
    }
    case StageType::servo: {
        sim.boundary().set(StressPlatens(st.stress, {.damping = st.platen_damping,
                                                     .contact_stiffness = k_wall,
                                                     .contact_dashpot = c_wall,
                                                     .max_velocity = st.max_wall_velocity,
                                                     .walls = st.walls}));
        const double target = st.stress;
        StageRecorder<Sim> rec(s, st, csv, vtk, sim, [target](double) { return target; });
        ServoDone done{st};
        sim.run_until([&](const Sim& m) { return done(m) || clock.over(m); }, most, rec, track);
        r.reached = done.held >= done.needed;
        std::string stresses;
        const Assembly& a = sim.assembly();
        for (std::size_t w : st.walls)
            stresses += concat(stresses.empty() ? "" : ", ", wall_names[w], " ",
                               a.walls[w].normal_stress(a.thickness) + 0.0, " Pa"); // not -0
        r.note = concat(r.reached ? "reached " : "did not reach ", st.stress, " Pa within ",
                        100.0 * st.tolerance, " % and settled", r.reached ? "" : " in duration_s",
                        ": ", stresses);
        break;
    }
    case StageType::hold: {
        StageRecorder<Sim> rec(s, st, csv, vtk, sim, nullptr);
        run_for(sim, clock, rec, track);
        r.note = concat("held ", st.duration, " s");
        break;
    }
    case StageType::haversine: {
        const HaversineStress h{st.seating_stress, st.amplitude, st.frequency, t0};
        const PlatenSettings ps{
            .mass = st.platen_mass, .contact_stiffness = k_wall, .contact_dashpot = c_wall};
        if (st.confining_stress > 0.0)
            sim.boundary().set(triaxial_platens(h, st.confining_stress, ps));
        else
            sim.boundary().set(haversine_platens(h, ps));
        StageRecorder<Sim> rec(s, st, csv, vtk, sim, h);
        run_for(sim, clock, rec, track);
        r.note = concat(st.cycles, " cycle(s) of ", st.seating_stress, " + ", st.amplitude,
                        " Pa at ", st.frequency, " Hz on the top platen, the sides ",
                        st.confining_stress > 0.0 ? concat("at ", st.confining_stress, " Pa")
                                                  : std::string("fixed"));
        break;
    }
    }
    sim.boundary().hold();
    r.end_time = sim.time();
    r.steps = sim.step_count() - start;
    return r;
}

/// A number as CsvWriter writes it (12 significant digits).
inline std::string text(double v) {
    std::ostringstream os;
    os.precision(12);
    os << v;
    return os.str();
}

template <class Sim>
void write_discs(const Sim& sim, const std::filesystem::path& file) {
    const Assembly& a = sim.assembly();
    CsvWriter csv(file.string(), {"body", "phase", "x_m", "y_m", "radius_m", "mass_kg",
                                  "velocity_x_m_per_s", "velocity_y_m_per_s"});
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        const std::size_t p = a.body_first_pebble[b];
        std::vector<std::string> row = {concat(b), phase::name(a.pebble_phase[p])};
        for (double v : {a.body_position[b].x, a.body_position[b].y, a.pebble_radius[p],
                         a.body_mass[b], a.body_velocity[b].x, a.body_velocity[b].y})
            row.push_back(text(v));
        csv.text_row(row);
    }
}
} // namespace detail

/// Builds the scene, runs its stages in order and writes the files listed above into `out`.
/// `print` gets one line per stage (null: none). Throws stage_error after writing everything
/// when a stage failed; the stages after it are not run.
inline std::vector<StageReport> run_scene(const Spec& s, const std::filesystem::path& out,
                                          std::ostream* print = nullptr,
                                          std::ostream* log = &std::clog) {
    using viscodem::detail::concat;
    SceneSimulation sim = make_simulation(s, log);
    std::filesystem::create_directories(out);
    std::optional<VtkWriter> vtk;
    if (s.output.vtk) {
        vtk.emplace(out / "vtk", "scene", 1, s.output.vtk_format);
        vtk->write(sim);
    }
    detail::write_discs(sim, out / "discs_initial.csv");
    std::vector<std::string> columns = {"stage",      "type",  "name",   "start_time_s",
                                        "end_time_s", "steps", "reached"};
    const auto state = detail::state_columns(s);
    columns.insert(columns.end(), state.begin(), state.end());
    CsvWriter summary((out / "summary.csv").string(), columns);
    std::vector<StageReport> reports;
    for (std::size_t k = 0; k < s.stages.size(); ++k) {
        const Stage& st = s.stages[k];
        StageReport r;
        try {
            r = detail::run_stage(sim, s, st, out, vtk ? &*vtk : nullptr);
        } catch (const input_error& e) {
            detail::write_discs(sim, out / "discs_final.csv");
            throw input_error(concat(s.source, ": ", st.where, ": ", e.what()));
        } catch (const instability_error& e) {
            detail::write_discs(sim, out / "discs_final.csv");
            throw instability_error(concat(s.source, ": ", st.where, ": ", e.what()));
        }
        std::vector<std::string> row = {concat(k + 1),
                                        std::string(stage_type_names[std::size_t(st.type)]),
                                        st.name,
                                        detail::text(r.start_time),
                                        detail::text(r.end_time),
                                        concat(r.steps),
                                        r.reached ? "1" : "0"};
        for (double v : detail::state_values(detail::measure(sim, s), s))
            row.push_back(detail::text(v));
        summary.text_row(row);
        if (print)
            *print << "stage " << k + 1 << " (" << st.name << "): " << r.steps
                   << " steps to t = " << r.end_time << " s, " << r.note
                   << (s.auto_time_step
                           ? concat("; dt ", r.smallest_dt, " to ", r.largest_dt,
                                    " s (time_step_fraction ", s.auto_time_step->fraction, ")")
                           : std::string())
                   << "\n";
        reports.push_back(r);
        if (!r.reached && st.type == StageType::servo) {
            detail::write_discs(sim, out / "discs_final.csv");
            throw stage_error(concat(s.source, ": ", st.where, ": ", r.note));
        }
    }
    detail::write_discs(sim, out / "discs_final.csv");
    return reports;
}

} // namespace viscodem::scene
