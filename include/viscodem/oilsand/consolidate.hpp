#pragma once
// Isotropic consolidation of an oil-sand sample to a target stress, the "prepare" stage.
//
// The micrograph sample starts with overlaps (quartz of different grains up to 0.05 r, bitumen up
// to 0.2 r): with quartz at 4e9 N/m, 0.05 r of a 10 um pebble is 2000 N, against about 10 N per
// contact at 100 kPa. They are discretisation artefacts, not a stress, so before loading:
//   1. quartz pebbles of different grains that overlap are shrunk (the larger of the pair) to
//      touching, and any pebble crossing the box edge is shrunk to touch it; masses are kept
//      (the sample keeps the image's mass; area fractions are reported from masses);
//   2. every bitumen contact (Burgers, bitumen-bitumen, -quartz, -water) starts engaged with its
//      initial overlap as its stress-free reference: bitumen is a continuum the overlapping
//      discs represent, so a film carries no force until it is deformed;
//   3. the four box walls are placed on the box and driven to the target, with local damping
//      alpha = 0.7 on the bodies: by default as stress-controlled platens with mass
//      (boundary/platen.hpp; the target ramps up over one bitumen Maxwell time), or with
//      control = servo by a PFC-style servo (gain alpha, velocity cap); stopped by
//      ConsolidationStop.
// So the run starts from zero force. A guard stops a run whose wall stress passes
// blow_up_factor x target (an instability_error naming the step); non-finite states are caught by
// the engine; the history CSV keeps every row written before.
//
// Time step: dt = safety x dt_crit. With mass_scaling, every mass and inertia is multiplied by
// one factor (uniform density scaling, capped at max_mass_scaling) so that relaxation_times
// bitumen relaxation times take about relaxation_steps steps (quasi-static consolidation does not
// depend on inertia). True masses are put back before the state is captured; the captured
// settings carry the test-stage time step safety x dt_crit with true masses.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/detect/broad_phase.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/io/box_history.hpp"
#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/measure/phase_area.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/sample.hpp"
#include "viscodem/simulation.hpp"
#include "viscodem/simulation/capillary_bridges.hpp"

namespace viscodem::oilsand {

using ConsolidationSim = Simulation<OilSandLaws, Leapfrog, StressPlatens, LocalDamping>;
using ServoConsolidationSim = Simulation<OilSandLaws, Leapfrog, Servo, LocalDamping>;
/// The flagship's test stage: the consolidated sample under haversine platen control.
using TestStageSim = Simulation<OilSandLaws, Leapfrog, Haversine, NoDamping>;

/// How the box walls are driven to the target stress.
enum class WallControl {
    platens, ///< StressPlatens (boundary/platen.hpp): walls with mass, the default
    servo    ///< Servo (boundary/servo.hpp): PFC's adaptive-gain velocity servo
};

inline WallControl parse_wall_control(const std::string& s) {
    if (s == "platens") return WallControl::platens;
    if (s == "servo") return WallControl::servo;
    throw input_error(viscodem::detail::concat(
        "consolidation control must be \"platens\" or \"servo\", got \"", s, "\""));
}

/// The bitumen's Maxwell time C_m / K_m and its slower relaxation time 1 / r1 (bitumen-quartz
/// normal contact) [s]: the consolidation ramps its target over the first and lasts a number of
/// the second.
struct BitumenTimes {
    double maxwell = 0.0, relaxation = 0.0;
};
inline BitumenTimes bitumen_times(const BitumenCalibration& cal) {
    const BurgersElement& e = cal.contacts.bitumen_quartz.normal;
    return {e.maxwell_viscosity / e.maxwell_stiffness, 1.0 / burgers::relaxation_rates(e).r1};
}

struct ConsolidationOptions {
    double target_stress = 1e5; ///< sigma_0 [Pa]: ASSUMED (docs/parameters.md)
    double safety_factor = 0.3; ///< dt / dt_crit
    double local_damping = 0.7; ///< PFC alpha, consolidation only
    WallControl control = WallControl::platens;
    double platen_mass = 0.0;    ///< [kg] per wall; 0: automatic (boundary/platen.hpp)
    double platen_damping = 0.7; ///< local damping alpha of the platens' own motion, [0, 1)
    double gain_factor = 0.5;    ///< servo alpha (control = servo)
    /// Wall speed cap [m/s] with true masses: impact stress rho c v stays < target. Under density
    /// scaling by f it becomes max_velocity / sqrt(f) (the same impact force).
    double max_velocity = 0.05;
    /// Platen speed cap [m/s] in the scaled run; 0: none (the platen's mass and damping bound
    /// its speed).
    double platen_max_velocity = 0.0;
    double tolerance = 0.005;    ///< every wall within this of the target
    double kinetic_ratio = 1e-4; ///< KE / stored energy
    std::size_t hold_steps = 50;
    std::size_t max_steps = 400000;
    bool mass_scaling = true;
    /// The run lasts at least relaxation_times relaxation times 1 / r1 of the bitumen at the
    /// run's temperature, the slower decay of a Burgers element held at a fixed deformation
    /// (burgers::relaxation_rates; ASSUMED 3: its stress has relaxed to e^-3 = 5 %). Not the
    /// Maxwell time C_m / K_m: the Kelvin unit makes the relaxation slower, 13 x at 10 degC
    /// with the shipped fit, and a sample held for a few Maxwell times still creeps ...
    double relaxation_times = 3.0;
    /// ... in about this many steps: uniform density scaling makes dt = n_tau tau_R / this.
    std::size_t relaxation_steps = 50000;
    /// Creep: the box's vertical and horizontal strains must have changed by at most this over
    /// the last relaxation time tau_R (ASSUMED 1e-3; 0: not checked). A bitumen-rich sample at
    /// 10 degC still flows after 3 tau_R, and a test started from it collapses.
    double creep_tolerance = 1e-3;
    double max_mass_scaling = 1e10; ///< cap on the uniform mass factor
    double blow_up_factor = 20.0;   ///< guard: wall stress above this x target stops
    std::string history_csv;        ///< BoxHistory path; empty: none
    std::size_t history_every = 100;
    RunGuardSettings guard{}; ///< the engine's run guard (simulation/run_guard.hpp)

    void validate() const {
        require_positive("consolidation target_stress_Pa", target_stress);
        require(safety_factor > 0.0 && safety_factor <= 1.0,
                viscodem::detail::concat("consolidation safety_factor must be in (0, 1], got ",
                                         safety_factor));
        require_in_range("consolidation local_damping", local_damping, 0.0, 1.0);
        require_positive("consolidation max_velocity_m_per_s", max_velocity);
        require_positive("consolidation tolerance", tolerance);
        require_positive("consolidation kinetic_ratio", kinetic_ratio);
        require(max_steps > 0, "consolidation max_steps must be > 0");
        require_non_negative("consolidation platen_mass_kg", platen_mass);
        require(platen_damping >= 0.0 && platen_damping < 1.0,
                viscodem::detail::concat("consolidation platen_damping must be in [0, 1), got ",
                                         platen_damping));
        require_non_negative("consolidation relaxation_times", relaxation_times);
        require_non_negative("consolidation creep_tolerance", creep_tolerance);
        require(relaxation_steps > 0, "consolidation relaxation_steps must be > 0");
        require(max_mass_scaling >= 1.0,
                viscodem::detail::concat("consolidation max_mass_scaling must be >= 1, got ",
                                         max_mass_scaling));
        require(blow_up_factor > 1.0, "consolidation blow_up_factor must be > 1");
        require(history_every > 0, "consolidation history_every must be > 0");
    }
};

struct ConsolidationResult {
    SampleData state;         ///< true masses; settings.time_step = test-stage step
    LawParameters laws;       ///< with the shared bridge volume
    double bridge_volume = 0; ///< [m^3]
    std::size_t bridges = 0;  ///< counted at the start
    std::size_t steps = 0;
    bool converged = false;
    double time_step = 0.0, dt_over_dt_crit = 0.0, test_time_step = 0.0;
    double mass_scaling_max = 1.0;   ///< the uniform mass factor (every body) of this stage
    double maxwell_time = 0.0;       ///< tau_M = C_m / K_m of the bitumen [s]
    double relaxation_time = 0.0;    ///< tau_R = 1 / r1 of the bitumen (>= tau_M) [s]
    double min_time = 0.0;           ///< relaxation_times x tau_R [s]
    double consolidation_time = 0.0; ///< simulated [s]
    /// Largest change of the box strains over the last tau_R at the end [-] (infinite when the
    /// run was shorter than tau_R).
    double creep_strain = std::numeric_limits<double>::infinity();
    double platen_mass = 0.0; ///< [kg] (bottom platen; 0 with the servo)
    std::size_t shrunk_pebbles = 0;
    double largest_shrink = 0.0; ///< fraction of the radius
    std::size_t burgers_references = 0;
    std::size_t dry_grain_contacts = 0; ///< grain pairs touching as built: no film
    /// bitumen_area() as built (before any overlap clean-up) and at the end [m^2].
    double bitumen_area_built = 0.0, bitumen_area_consolidated = 0.0;
    BoxStress wall_stress;
    double max_wall_stress = 0.0;       ///< overshoot: peak 200-step mean of the loading phase
    double max_wall_stress_later = 0.0; ///< peak 200-step mean after it (rearrangements)
    StressTensor contact_stress_tensor;
    BoxGeometry box;
    std::array<std::size_t, rule::count> contacts_by_rule{}; ///< touching (overlap > 0)
    double wall_seconds = 0.0;
};

namespace detail {
template <class F>
void for_each_rule_index(F&& f) {
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (f(std::integral_constant<std::size_t, R>{}), ...);
    }
    (std::make_index_sequence<rule::count>{});
}

inline std::array<double, rule::count> rule_stiffness(const LawParameters& laws) {
    std::array<double, rule::count> k{};
    for_each_rule_index([&](auto r) {
        constexpr std::size_t R = decltype(r)::value;
        using Law = typename std::tuple_element_t<R, OilSandLaws::rules>::law;
        k[R] = Law::stiffness(std::get<R>(laws));
    });
    return k;
}

/// Shrinks quartz pebbles of different bodies that overlap to touching, and pebbles crossing
/// the box edge to touching it. Returns (count, largest relative shrink).
inline std::pair<std::size_t, double> clean_overlaps(OilSandSample& s) {
    Assembly& a = s.assembly;
    double r_max = 0.0;
    for (double r : a.pebble_radius) r_max = std::max(r_max, r);
    const auto quartz = [&](std::uint32_t p) {
        return material(a.pebble_phase[p]) == phase::quartz;
    };
    // The shrinking depends on the order pairs are met in: the grid's order is fixed.
    CellGrid grid;
    if (r_max > 0.0) grid.build(a.pebble_position, 2.0 * r_max, quartz);
    std::vector<double> r0 = a.pebble_radius;
    for (std::uint32_t p = 0; p < a.pebble_count() && r_max > 0.0; ++p) {
        if (!quartz(p)) continue;
        grid.for_each_near(a.pebble_position[p], 2.0 * r_max, [&](std::uint32_t o) {
            if (o <= p || a.pebble_body[o] == a.pebble_body[p]) return;
            const double d = norm(a.pebble_position[o] - a.pebble_position[p]);
            double& rp = a.pebble_radius[p];
            double& ro = a.pebble_radius[o];
            const double ov = rp + ro - d;
            if (ov <= 0.0) return;
            double& big = rp >= ro ? rp : ro;
            big = std::max(0.05 * big, big - ov * (1.0 + 1e-9));
        });
    }
    for (std::uint32_t p = 0; p < a.pebble_count(); ++p) {
        const Vec2 x = a.pebble_position[p];
        const double edge =
            std::min({x.x - s.lower.x, x.y - s.lower.y, s.upper.x - x.x, s.upper.y - x.y});
        require(edge > 0.0,
                viscodem::detail::concat("pebble ", p, " has its centre outside the box"));
        a.pebble_radius[p] = std::min(a.pebble_radius[p], edge * (1.0 - 1e-9));
    }
    std::size_t n = 0;
    double worst = 0.0;
    for (std::size_t p = 0; p < r0.size(); ++p)
        if (a.pebble_radius[p] < r0[p]) {
            ++n;
            worst = std::max(worst, 1.0 - a.pebble_radius[p] / r0[p]);
        }
    return {n, worst};
}

/// What the as-built references set: bitumen contacts engaged at their overlap, grain pairs
/// marked dry.
struct AsBuiltReferences {
    std::size_t bitumen = 0;    ///< bitumen contacts engaged stress-free at their overlap
    std::size_t dry_grains = 0; ///< grain pairs touching as built (gap below the film's minimum)
};

/// Every bitumen contact that overlaps takes its present overlap as its stress-free reference,
/// and every bitumen disc the area it shares with its partners as its volume budget (the discs
/// stand for a continuum: a film carries no force until it is deformed, and it keeps the volume it
/// was built with). Every grain pair that touches as built (gap below the film's min_gap) is marked
/// dry: no bitumen between those grains.
template <class Sim>
AsBuiltReferences set_as_built_references(Sim& sim) {
    AsBuiltReferences n;
    const Assembly& a = sim.assembly();
    const auto overlap_of = [&](const auto& L, std::size_t k) {
        return a.pebble_radius[L.i[k]] + a.pebble_radius[L.j[k]] -
               norm(a.pebble_position[L.j[k]] - a.pebble_position[L.i[k]]);
    };
    const auto engage = [&](auto& L, auto&& burgers_state) {
        for (std::size_t k = 0; k < L.i.size(); ++k) {
            const double ov = overlap_of(L, k);
            if (ov <= 0.0) continue;
            Burgers::State& s = burgers_state(L.state[k]);
            s = {};
            s.overlap = ov;
            s.engaged = true;
            ++n.bitumen;
        }
    };
    const auto plain = [](Burgers::State& s) -> Burgers::State& { return s; };
    engage(sim.template contacts_mutable<rule::bitumen_bitumen>(), plain);
    engage(sim.template contacts_mutable<rule::bitumen_quartz>(), plain);
    engage(sim.template contacts_mutable<rule::bitumen_water>(),
           [](WetBurgers::State& s) -> Burgers::State& { return s.first; });
    std::vector<double> budget = sim.current_overlap_sums();
    for (std::size_t p = 0; p < budget.size(); ++p)
        if (a.pebble_phase[p] != phase::bitumen) budget[p] = -1.0;
    sim.set_overlap_budgets(std::move(budget));
    const auto mark_dry = [&](auto& L, double min_gap) {
        for (std::size_t k = 0; k < L.i.size(); ++k)
            if (overlap_of(L, k) > -min_gap) {
                SqueezeFilm::set_dry(L.state[k].second);
                ++n.dry_grains;
            }
    };
    mark_dry(sim.template contacts_mutable<rule::quartz_quartz>(),
             sim.template params<rule::quartz_quartz>().second.min_gap);
    mark_dry(sim.template contacts_mutable<rule::water_water>(),
             sim.template params<rule::water_water>().second.min_gap);
    mark_dry(sim.template contacts_mutable<rule::water_quartz>(),
             sim.template params<rule::water_quartz>().second.min_gap);
    sim.restore(sim.checkpoint());
    return n;
}
} // namespace detail

/// Area [m^2] covered by bitumen discs and by no quartz pebble (dry or wet): the room the
/// bitumen takes, its overlaps with itself and with the grains left out. Counted on a grid of a
/// twentieth of the smallest bitumen radius over the pebbles' bounding box (phase_area.hpp).
inline double bitumen_area(const Assembly& a) {
    double r_min = std::numeric_limits<double>::infinity();
    Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Vec2 hi = -1.0 * lo;
    for (std::size_t p = 0; p < a.pebble_count(); ++p) {
        const double r = a.pebble_radius[p];
        if (a.pebble_phase[p] == phase::bitumen) r_min = std::min(r_min, r);
        lo = {std::min(lo.x, a.pebble_position[p].x - r),
              std::min(lo.y, a.pebble_position[p].y - r)};
        hi = {std::max(hi.x, a.pebble_position[p].x + r),
              std::max(hi.y, a.pebble_position[p].y + r)};
    }
    if (!std::isfinite(r_min)) return 0.0;
    return covered_area(
        a, lo, hi, r_min / 20.0, [](PhaseId p) { return p == phase::bitumen; },
        [](PhaseId p) { return p != phase::bitumen; });
}

/// Signed relative change (after - before) / before; 0 when before is 0.
inline double relative_change(double before, double after) {
    return before > 0.0 ? (after - before) / before : 0.0;
}

/// Touching contacts (overlap > 0) per rule.
template <class Sim>
std::array<std::size_t, rule::count> contacts_by_rule(const Sim& sim) {
    std::array<std::size_t, rule::count> n{};
    sim.for_each_contact([&](const ContactView& c) {
        if (c.overlap > 0.0) ++n[c.rule];
    });
    return n;
}

namespace detail {
inline void multiply_masses(Assembly& a, double f) {
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        a.body_mass[b] *= f;
        a.body_inertia[b] *= f;
        a.body_inv_mass[b] = 1.0 / a.body_mass[b];
        a.body_inv_inertia[b] = 1.0 / a.body_inertia[b];
    }
}

/// A box-strain sample of the creep test.
struct StrainSample {
    double t = 0.0, vertical = 0.0, horizontal = 0.0;
    template <class Archive>
    void serialize(Archive& ar) {
        ar("t", t);
        ar("vertical", vertical);
        ar("horizontal", horizontal);
    }
};

/// What the consolidation loop carries from step to step beside the simulation. It goes into
/// each checkpoint, so that a resumed run judges, stops and writes as the uninterrupted one.
struct ConsolidationProgress {
    std::size_t steps = 0; ///< steps run
    bool finished = false; ///< the stop condition held, or max_steps were run
    std::size_t held = 0;  ///< consecutive steps settled
    std::size_t creep_counter = 0;
    std::deque<StrainSample> strains;
    double creep_strain = std::numeric_limits<double>::infinity();
    std::deque<std::array<double, 4>> recent; ///< the last 200 steps' wall stresses
    std::array<double, 4> recent_sum{};
    double peak = 0.0, later_peak = 0.0;
    std::array<double, 4> window_sum{};
    std::size_t window_steps = 0;
    std::uint64_t history_bytes = 0; ///< BoxHistory::bytes() at the checkpoint

    template <class Archive>
    void serialize(Archive& ar) {
        ar("steps", steps);
        ar("finished", finished);
        ar("held", held);
        ar("creep_counter", creep_counter);
        ar("strains", strains);
        ar("creep_strain", creep_strain);
        ar("recent", recent);
        ar("recent_sum", recent_sum);
        ar("peak", peak);
        ar("later_peak", later_peak);
        ar("window_sum", window_sum);
        ar("window_steps", window_steps);
        ar("history_bytes", history_bytes);
    }
};

inline constexpr const char* progress_record = "consolidation";
inline constexpr const char* history_record = "consolidation_history";

/// Runs the consolidation stage of `sim` (any boundary control) and fills `out`, with
/// checkpoints as `ck` asks. With ck.resume and a checkpoint on disk, `sim` (built as for a
/// fresh run) goes on from it: everything before the loop is computed again from the inputs, as
/// it was.
template <class Sim>
void run_consolidation(Sim& sim, const ConsolidationOptions& o, ConsolidationResult& out,
                       const CheckpointOptions& ck = {}) {
    const AsBuiltReferences refs = set_as_built_references(sim);
    out.burgers_references = refs.bitumen;
    out.dry_grain_contacts = refs.dry_grains;
    out.dt_over_dt_crit = out.time_step / sim.critical_time_step();
    // Settled: every wall within tolerance of the target, the box strains changed by at most
    // creep_tolerance over the last tau_R, and the kinetic energy the bodies would have with
    // their true masses (KE / f) below kinetic_ratio x the stored energy, for hold_steps steps,
    // and the bitumen had min_time to relax. With true masses: the bitumen
    // matrix creeps at a steady rate under the load (a Maxwell fluid), and the scaled kinetic
    // energy of that creep, f times the true one, says nothing about inertia.
    const double t_end = sim.time() + out.min_time;
    const double tol = o.tolerance * o.target_stress;
    ConsolidationProgress g;
    // Creep: box strains sampled every 100 steps; the change since the oldest sample that is
    // still at least tau_R back.
    const BoxGeometry box0 = box_geometry(sim.assembly().walls);
    const auto track_creep = [&](const Sim& s) {
        if (g.creep_counter++ % 100 != 0) return;
        const BoxGeometry b = box_geometry(s.assembly().walls);
        const StrainSample now{s.time(), (box0.height() - b.height()) / box0.height(),
                               (box0.width() - b.width()) / box0.width()};
        g.strains.push_back(now);
        while (g.strains.size() > 1 && now.t - g.strains[1].t >= out.relaxation_time)
            g.strains.pop_front();
        const StrainSample& back = g.strains.front();
        if (now.t - back.t >= out.relaxation_time)
            g.creep_strain = std::max(std::fabs(now.vertical - back.vertical),
                                      std::fabs(now.horizontal - back.horizontal));
    };
    // The walls are judged on their stress averaged over the last 200 steps: behind stiff
    // quartz contacts (9.5e10 N/m) single steps jitter by a percent as pebbles rattle, which is
    // not the sample being off target.
    constexpr std::size_t mean_window = 200;
    const auto settled = [&](const Sim& s) {
        const auto& as = s.assembly();
        const BoxStress w = wall_stresses(as.walls, as.thickness);
        const std::array<double, 4> now{w.bottom, w.right, w.top, w.left};
        g.recent.push_back(now);
        for (std::size_t k = 0; k < 4; ++k) g.recent_sum[k] += now[k];
        if (g.recent.size() > mean_window) {
            for (std::size_t k = 0; k < 4; ++k) g.recent_sum[k] -= g.recent.front()[k];
            g.recent.pop_front();
        }
        for (double sum : g.recent_sum)
            if (!(std::fabs(sum / double(g.recent.size()) - o.target_stress) <= tol)) return false;
        if (o.creep_tolerance > 0.0 && !(g.creep_strain <= o.creep_tolerance)) return false;
        return as.kinetic_energy() / out.mass_scaling_max <= o.kinetic_ratio * s.stored_energy();
    };
    auto done = [&](const Sim& s) {
        track_creep(s);
        g.held = settled(s) ? g.held + 1 : 0;
        return g.held >= o.hold_steps && s.time() >= t_end;
    };
    // The overshoot is judged on 200-step means of each wall's stress: single-step spikes are
    // pebbles rattling against the stiff wall contacts, not the platens overshooting. It is the
    // platens' step response: the peak until one ramp time after the target is reached; later
    // peaks are rearrangements of the creeping sample under a held stress, reported apart.
    constexpr std::size_t window = 200;
    const double limit = o.blow_up_factor * o.target_stress;
    auto guard = [&](const Sim& s) {
        const BoxStress w = wall_stresses(s.assembly().walls, s.assembly().thickness);
        const std::array<double, 4> now{w.bottom, w.right, w.top, w.left};
        for (std::size_t k = 0; k < 4; ++k) g.window_sum[k] += now[k];
        if (++g.window_steps == window) {
            double& p_now = s.time() <= 2.0 * out.maxwell_time ? g.peak : g.later_peak;
            for (double sum : g.window_sum) p_now = std::max(p_now, sum / double(window));
            g.window_sum = {};
            g.window_steps = 0;
        }
        for (double v : now) {
            if (!std::isfinite(v) || v > limit)
                throw instability_error(viscodem::detail::concat(
                    "consolidation blew up at step ", s.step_count(), " (t = ", s.time(),
                    " s): a wall stress is ", v, " Pa, above ", o.blow_up_factor, " x the target ",
                    o.target_stress, " Pa; dt/dt_crit = ", out.dt_over_dt_crit,
                    ". Lower safety_factor (with control = \"servo\" also max_velocity_m_per_s)."));
        }
    };

    // Resumed: the simulation, this loop's state and the history file as they were at the
    // checkpoint; what the stopped run did after it is done again.
    const std::optional<SampleData> saved = load_checkpoint(ck);
    if (saved) {
        resume(sim, *saved);
        if (!get_record(*saved, progress_record, g))
            throw input_error(viscodem::detail::concat("checkpoint '", ck.path,
                                                       "' holds no consolidation record"));
    }
    std::optional<BoxHistory> history;
    if (!o.history_csv.empty()) {
        if (saved) {
            history.emplace(o.history_csv, o.history_every, BoxWalls{}, CsvResume{g.history_bytes});
            if (!get_record(*saved, history_record, *history))
                throw input_error(viscodem::detail::concat(
                    "checkpoint '", ck.path, "' holds no consolidation history record"));
        } else {
            history.emplace(o.history_csv, o.history_every);
        }
    }
    CheckpointSchedule schedule(ck);
    schedule.resumed_at(g.steps);
    const auto take_checkpoint = [&] {
        if (history) g.history_bytes = history->bytes();
        SampleData d = capture(sim);
        put_record(d, progress_record, g);
        if (history) put_record(d, history_record, *history);
        write_checkpoint(ck, std::move(d));
        schedule.written(g.steps);
    };
    // Checkpoints are taken here, after the step's observers and its stop test: a resumed run
    // starts with the next step. The last one marks the loop finished, so that a run killed
    // after it only redoes what follows the loop.
    const auto stop = [&](const Sim& s) {
        const bool settled_now = done(s);
        ++g.steps;
        if (settled_now || g.steps >= o.max_steps) {
            g.finished = true;
            if (ck.enabled()) take_checkpoint();
        } else if (schedule.due(g.steps)) {
            take_checkpoint();
        }
        return settled_now;
    };
    const std::size_t left = g.finished ? 0 : o.max_steps - g.steps;
    if (history)
        sim.run_until(stop, left, guard, *history);
    else
        sim.run_until(stop, left, guard);
    out.steps = g.steps;
    out.creep_strain = g.creep_strain;
    out.converged = g.held >= o.hold_steps && sim.time() >= t_end;
    out.consolidation_time = out.steps * out.time_step;
    out.max_wall_stress = g.peak;
    out.max_wall_stress_later = g.later_peak;
    const Assembly& fin = sim.assembly();
    out.wall_stress = wall_stresses(fin.walls, fin.thickness);
    out.box = box_geometry(fin.walls);
    out.contact_stress_tensor = contact_stress(sim, out.box.area());
    out.contacts_by_rule = contacts_by_rule(sim);
}
} // namespace detail

/// Consolidates `sample` (see the header comment); throws instability_error on a blow-up.
/// `checkpoint`: checkpoints of the run (path empty: none); with resume, the run goes on from
/// the checkpoint where there is one, and its history file with it.
inline ConsolidationResult consolidate(OilSandSample sample, const OilSandParameters& given,
                                       const BitumenCalibration& cal, const ConsolidationOptions& o,
                                       const CheckpointOptions& checkpoint = {}) {
    const OilSandParameters p = resolved(given, cal);
    o.validate();
    checkpoint.validate();
    const auto t0 = std::chrono::steady_clock::now();
    ConsolidationResult out;
    out.bitumen_area_built = bitumen_area(sample.assembly);
    std::tie(out.shrunk_pebbles, out.largest_shrink) = detail::clean_overlaps(sample);
    Assembly a = std::move(sample.assembly);
    a.walls.clear();
    a.add_box_walls(sample.lower, sample.upper);

    // Probe: the contacts and bridges as built, with a provisional bridge volume.
    const double water =
        sample.water_volume > 0.0 ? sample.water_volume * p.bridge_depth / p.thickness : 1e-30;
    LawParameters laws =
        law_parameters(p, cal, water / double(std::max<std::size_t>(1, sample.candidate_bridges)));
    const Settings probe_settings{.time_step = 1e-300, .max_initial_overlap = 0.2, .log = nullptr};
    double dt_crit = 0.0;
    {
        Simulation<OilSandLaws> probe(a, laws, probe_settings);
        out.bridges = capillary::count_bridges<rule::water_water>(probe) +
                      capillary::count_bridges<rule::water_quartz>(probe) +
                      capillary::count_bridges<rule::bitumen_water>(probe);
        out.bridge_volume = water / double(std::max<std::size_t>(1, out.bridges));
    }
    set_bridge_volume(laws, out.bridge_volume);
    {
        // The engine's critical step counts every contact within reach, bridges included.
        const Simulation<OilSandLaws> probe(a, laws, probe_settings);
        dt_crit = probe.critical_time_step();
    }

    // Uniform density scaling: n_tau relaxation times in relaxation_steps steps.
    const BitumenTimes times = bitumen_times(cal);
    out.maxwell_time = times.maxwell;
    out.relaxation_time = times.relaxation;
    out.min_time = o.relaxation_times * out.relaxation_time;
    const double dt_true = o.safety_factor * dt_crit;
    if (o.mass_scaling) {
        const double want = out.min_time / double(o.relaxation_steps);
        out.mass_scaling_max =
            std::clamp((want / dt_true) * (want / dt_true), 1.0, o.max_mass_scaling);
    }
    const std::vector<double> true_mass = a.body_mass, true_inertia = a.body_inertia;
    detail::multiply_masses(a, out.mass_scaling_max);
    out.time_step = dt_true * std::sqrt(out.mass_scaling_max);

    const Settings settings{
        .time_step = out.time_step, .max_initial_overlap = 0.2, .log = nullptr, .guard = o.guard};
    // The wall velocity cap keeps its impact stress (~ v sqrt(k m)) under density scaling.
    const double cap = o.max_velocity / std::sqrt(out.mass_scaling_max);
    const auto finish = [&](auto& sim) {
        detail::run_consolidation(sim, o, out, checkpoint);
        // True masses back; the test stage's step from them.
        Assembly& as = sim.assembly();
        for (std::size_t b = 0; b < as.body_count(); ++b) {
            as.body_mass[b] = true_mass[b];
            as.body_inertia[b] = true_inertia[b];
            as.body_inv_mass[b] = 1.0 / true_mass[b];
            as.body_inv_inertia[b] = 1.0 / true_inertia[b];
        }
        for (auto& w : as.walls) w.velocity = {};
        out.bitumen_area_consolidated = bitumen_area(as);
        out.test_time_step = o.safety_factor * sim.critical_time_step();
        out.state = capture(sim);
        out.state.settings.time_step = out.test_time_step;
        // Bitumen discs squeezed past 0.2 r are the bitumen's deformation: let the next stage
        // take the sample as it is.
        double worst = 0.0;
        sim.for_each_contact([&](const ContactView& c) {
            const double r = c.is_wall ? as.pebble_radius[c.i]
                                       : std::min(as.pebble_radius[c.i], as.pebble_radius[c.j]);
            worst = std::max(worst, c.overlap / r);
        });
        out.state.settings.max_initial_overlap =
            std::max(out.state.settings.max_initial_overlap, 1.01 * worst);
    };
    if (o.control == WallControl::platens) {
        // The automatic platen mass is sized for four times a full row of median pebbles along
        // the longer side: the wall meets a whole row at once in the first steps (they touch
        // the box edge), and the factor is margin on that count.
        std::vector<double> radii = a.pebble_radius;
        std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
        const double row =
            std::ceil(std::max(sample.upper.x - sample.lower.x, sample.upper.y - sample.lower.y) /
                      (2.0 * radii[radii.size() / 2]));
        const double m_max = *std::max_element(a.body_mass.begin(), a.body_mass.end());
        const double dashpot_max =
            2.0 * p.wall_damping_ratio * std::sqrt(m_max * p.wall_stiffness());
        ConsolidationSim sim(
            std::move(a), laws, settings, {},
            // The target rises linearly over one Maxwell time: a sudden full load makes the
            // light platens overshoot it by more than 5 %.
            StressPlatens(StressPlatens::StressHistory(
                              [target = o.target_stress, ramp = out.maxwell_time](double t) {
                                  return target * std::min(1.0, std::max(t, 1e-3 * ramp) / ramp);
                              }),
                          {.mass = o.platen_mass,
                           .damping = o.platen_damping,
                           .contact_stiffness = p.wall_stiffness(),
                           .contact_dashpot = dashpot_max,
                           .min_contacts = std::size_t(4.0 * row),
                           .max_velocity = o.platen_max_velocity}),
            LocalDamping{o.local_damping});
        finish(sim);
        out.platen_mass = sim.boundary().mass(0);
    } else {
        // The wall dashpot of a contact with a body of the median mass, for the servo gain.
        std::vector<double> masses = a.body_mass;
        std::nth_element(masses.begin(), masses.begin() + masses.size() / 2, masses.end());
        const double m_med = masses[masses.size() / 2];
        const double dashpot = 2.0 * p.wall_damping_ratio * std::sqrt(m_med * p.wall_stiffness());
        ServoConsolidationSim sim(std::move(a), laws, settings, {},
                                  Servo({.target_stress = o.target_stress,
                                         .gain_factor = o.gain_factor,
                                         .max_velocity = cap,
                                         .wall_contact_dashpot = dashpot}),
                                  LocalDamping{o.local_damping});
        finish(sim);
    }
    out.laws = laws;
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

/// Area fractions of the consolidated assembly over the box: quartz and bitumen from the body
/// masses (mass / (rho t)), water from the water volume, air the rest. film_volume: the part of
/// the water in films that the bitumen discs overlie (OilSandSample::water_film_volume), taken
/// out of the bitumen.
inline PhaseFractions assembly_fractions(const Assembly& a, const BoxGeometry& box,
                                         const OilSandParameters& p, double water_volume,
                                         double film_volume = 0.0) {
    double q = 0.0, b = 0.0;
    for (std::size_t k = 0; k < a.body_count(); ++k) {
        const bool bitumen = a.pebble_phase[a.body_first_pebble[k]] == phase::bitumen;
        (bitumen ? b : q) +=
            a.body_mass[k] / ((bitumen ? p.bitumen_density : p.quartz_density) * a.thickness);
    }
    const double area = box.area();
    const double w = water_volume / a.thickness;
    b -= film_volume / a.thickness;
    return {q / area, b / area, w / area, 1.0 - (q + b + w) / area};
}

} // namespace viscodem::oilsand
