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
//   3. the four box walls are placed on the box; a servo (gain alpha, velocity cap) brings them
//      to the target with local damping alpha = 0.7, stopped by ConsolidationStop.
// So the run starts from zero force. A guard stops a run whose wall stress passes
// blow_up_factor x target (an instability_error naming the step); non-finite states are caught by
// the engine; the history CSV keeps every row written before.
//
// Time step: dt = safety x dt_crit. With mass_scaling, dt_crit is first raised by density
// scaling (PFC): every body whose own critical step sqrt(m / K) is below the quantile
// mass_scaling_quantile of all bodies gets its mass and inertia multiplied up to reach it
// (quasi-static consolidation does not depend on inertia). True masses are put back before the
// state is captured; the captured settings carry the test-stage time step safety x dt_crit
// with true masses.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "viscodem/boundary/servo.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/sample.hpp"
#include "viscodem/simulation.hpp"

namespace viscodem::oilsand {

using ConsolidationSim = Simulation<OilSandLaws, Leapfrog, Servo, LocalDamping>;
/// The flagship's test stage: the consolidated sample under haversine platen control.
using TestStageSim = Simulation<OilSandLaws, Leapfrog, Haversine, NoDamping>;

struct ConsolidationOptions {
    double target_stress = 1e5;  ///< sigma_0 [Pa]: ASSUMED (PHYSICS.md 9)
    double safety_factor = 0.3;  ///< dt / dt_crit
    double local_damping = 0.7;  ///< PFC alpha, consolidation only
    double gain_factor = 0.5;    ///< servo alpha
    double max_velocity = 0.02;  ///< servo cap [m/s]: impact stress rho c v stays << target
    double tolerance = 0.005;    ///< every wall within this of the target
    double kinetic_ratio = 1e-4; ///< KE / stored energy
    std::size_t hold_steps = 50;
    std::size_t max_steps = 400000;
    bool mass_scaling = true;
    double mass_scaling_quantile = 0.1; ///< fraction of bodies that may be scaled up
    double blow_up_factor = 20.0;       ///< guard: wall stress above this x target stops
    std::string history_csv;            ///< BoxHistory path; empty: none
    std::size_t history_every = 100;

    void validate() const {
        require_positive("consolidation target_stress_Pa", target_stress);
        require(safety_factor > 0.0 && safety_factor <= 1.0,
                detail::concat("consolidation safety_factor must be in (0, 1], got ",
                               safety_factor));
        require_in_range("consolidation local_damping", local_damping, 0.0, 1.0);
        require_positive("consolidation max_velocity_m_per_s", max_velocity);
        require_positive("consolidation tolerance", tolerance);
        require_positive("consolidation kinetic_ratio", kinetic_ratio);
        require(max_steps > 0, "consolidation max_steps must be > 0");
        require_in_range("consolidation mass_scaling_quantile", mass_scaling_quantile, 0.0, 1.0);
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
    double mass_scaling_max = 1.0;   ///< largest body mass factor
    double mass_scaling_total = 1.0; ///< scaled total mass / true total mass
    std::size_t scaled_bodies = 0;
    std::size_t shrunk_pebbles = 0;
    double largest_shrink = 0.0; ///< fraction of the radius
    std::size_t burgers_references = 0;
    BoxStress wall_stress;
    double max_wall_stress = 0.0;
    StressTensor contact_stress_tensor;
    BoxGeometry box;
    std::array<std::size_t, rule::count> contacts_by_rule{}; ///< touching (overlap > 0)
    double wall_seconds = 0.0;
};

namespace internal {
template <class F>
void for_each_rule_index(F&& f) {
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (f(std::integral_constant<std::size_t, R>{}), ...);
    }(std::make_index_sequence<rule::count>{});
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
    viscodem::detail::DiscGrid grid{2.0 * r_max, {}};
    for (std::uint32_t p = 0; p < a.pebble_count(); ++p)
        if (material(a.pebble_phase[p]) == phase::quartz) grid.insert(a.pebble_position[p], p);
    std::vector<double> r0 = a.pebble_radius;
    for (std::uint32_t p = 0; p < a.pebble_count(); ++p) {
        if (material(a.pebble_phase[p]) != phase::quartz) continue;
        grid.near(a.pebble_position[p], 2.0 * r_max, [&](std::uint32_t o) {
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
        require(edge > 0.0, viscodem::detail::concat("pebble ", p, " has its centre outside the box"));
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

/// Per body sqrt(m / K_t) and sqrt(I / K_r) as the engine computes them; bodies without
/// contacts count one contact of the stiffest rule.
template <class Sim>
std::vector<double> body_critical_steps(const Sim& sim, const std::array<double, rule::count>& k) {
    const Assembly& a = sim.assembly();
    const std::size_t nb = a.body_count();
    std::vector<double> kt(nb, 0.0), kr(nb, 0.0);
    sim.for_each_contact([&](const ContactView& c) {
        const double kk = k[c.rule];
        const auto add = [&](std::uint32_t p) {
            const auto b = a.pebble_body[p];
            const Vec2 arm = c.point - (a.pebble_position[p] - a.pebble_offset[p]);
            kt[b] += kk;
            kr[b] += kk * squared_norm(arm);
        };
        add(c.i);
        if (!c.is_wall) add(c.j);
    });
    const double k_max = *std::max_element(k.begin(), k.end());
    std::vector<double> dt(nb, std::numeric_limits<double>::infinity());
    for (std::size_t b = 0; b < nb; ++b) {
        if (kt[b] == 0.0) {
            double arm = 0.0;
            for (auto p = a.body_first_pebble[b]; p < a.body_first_pebble[b] + a.body_pebble_count[b];
                 ++p)
                arm = std::max(arm, norm(a.pebble_local[p]) + a.pebble_radius[p]);
            kt[b] = k_max;
            kr[b] = k_max * arm * arm;
        }
        dt[b] = std::sqrt(a.body_mass[b] / kt[b]);
        if (kr[b] > 0.0) dt[b] = std::min(dt[b], std::sqrt(a.body_inertia[b] / kr[b]));
    }
    return dt;
}

/// Every engaged-able Burgers contact takes its present overlap as its stress-free reference.
template <class Sim>
std::size_t set_burgers_references(Sim& sim) {
    std::size_t n = 0;
    const Assembly& a = sim.assembly();
    const auto engage = [&](auto& L, auto&& burgers_state) {
        for (std::size_t k = 0; k < L.i.size(); ++k) {
            const double ov = a.pebble_radius[L.i[k]] + a.pebble_radius[L.j[k]] -
                              norm(a.pebble_position[L.j[k]] - a.pebble_position[L.i[k]]);
            if (ov <= 0.0) continue;
            Burgers::State& s = burgers_state(L.state[k]);
            s = {};
            s.overlap = ov;
            s.engaged = true;
            ++n;
        }
    };
    const auto plain = [](Burgers::State& s) -> Burgers::State& { return s; };
    engage(sim.template contacts_mutable<rule::bitumen_bitumen>(), plain);
    engage(sim.template contacts_mutable<rule::bitumen_quartz>(), plain);
    engage(sim.template contacts_mutable<rule::bitumen_water>(),
           [](WetBurgers::State& s) -> Burgers::State& { return s.first; });
    sim.restore(sim.checkpoint());
    return n;
}
} // namespace internal

/// Touching contacts (overlap > 0) per rule.
template <class Sim>
std::array<std::size_t, rule::count> contacts_by_rule(const Sim& sim) {
    std::array<std::size_t, rule::count> n{};
    sim.for_each_contact([&](const ContactView& c) {
        if (c.overlap > 0.0) ++n[c.rule];
    });
    return n;
}

/// Consolidates `sample` (see the header comment); throws instability_error on a blow-up.
inline ConsolidationResult consolidate(OilSandSample sample, const OilSandParameters& p,
                                       const BitumenCalibration& cal,
                                       const ConsolidationOptions& o) {
    o.validate();
    const auto t0 = std::chrono::steady_clock::now();
    ConsolidationResult out;
    std::tie(out.shrunk_pebbles, out.largest_shrink) = internal::clean_overlaps(sample);
    Assembly a = std::move(sample.assembly);
    a.walls.clear();
    a.add_box_walls(sample.lower, sample.upper);

    // Probe: the contacts and bridges as built, with a provisional bridge volume.
    const double water = sample.water_volume > 0.0 ? sample.water_volume : 1e-30;
    LawParameters laws =
        law_parameters(p, cal, water / double(std::max<std::size_t>(1, sample.candidate_bridges)));
    const Settings probe_settings{.time_step = 1e-300, .max_initial_overlap = 0.2, .log = nullptr};
    std::vector<double> dt_body;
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
        dt_body = internal::body_critical_steps(probe, internal::rule_stiffness(laws));
    }

    // Density scaling.
    const std::vector<double> true_mass = a.body_mass, true_inertia = a.body_inertia;
    std::vector<double> sorted = dt_body;
    std::sort(sorted.begin(), sorted.end());
    double dt_ref = sorted.front();
    if (o.mass_scaling) {
        dt_ref = sorted[std::min(sorted.size() - 1,
                                 std::size_t(o.mass_scaling_quantile * double(sorted.size())))];
        double total = 0.0, scaled = 0.0;
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            total += a.body_mass[b];
            if (dt_body[b] < dt_ref) {
                const double f = (dt_ref / dt_body[b]) * (dt_ref / dt_body[b]);
                a.body_mass[b] *= f;
                a.body_inertia[b] *= f;
                a.body_inv_mass[b] = 1.0 / a.body_mass[b];
                a.body_inv_inertia[b] = 1.0 / a.body_inertia[b];
                out.mass_scaling_max = std::max(out.mass_scaling_max, f);
                ++out.scaled_bodies;
            }
            scaled += a.body_mass[b];
        }
        out.mass_scaling_total = scaled / total;
    }
    out.time_step = o.safety_factor * dt_ref;

    // The wall dashpot of a contact with a body of the median mass, for the servo gain.
    std::vector<double> masses = a.body_mass;
    std::nth_element(masses.begin(), masses.begin() + masses.size() / 2, masses.end());
    const double m_med = masses[masses.size() / 2];
    const double dashpot = 2.0 * p.wall_damping_ratio * std::sqrt(m_med * p.wall_stiffness());

    ConsolidationSim sim(std::move(a), laws,
                         {.time_step = out.time_step, .max_initial_overlap = 0.2, .log = nullptr},
                         {},
                         Servo({.target_stress = o.target_stress,
                                .gain_factor = o.gain_factor,
                                .max_velocity = o.max_velocity,
                                .wall_contact_dashpot = dashpot}),
                         LocalDamping{o.local_damping});
    out.burgers_references = internal::set_burgers_references(sim);
    out.dt_over_dt_crit = out.time_step / sim.critical_time_step();

    ConsolidationStop stop({.target_stress = o.target_stress,
                            .tolerance = o.tolerance,
                            .kinetic_ratio = o.kinetic_ratio,
                            .hold_steps = o.hold_steps});
    double peak = 0.0;
    const double limit = o.blow_up_factor * o.target_stress;
    auto guard = [&](const ConsolidationSim& s) {
        const BoxStress w = wall_stresses(s.assembly().walls, s.assembly().thickness);
        for (double v : {w.bottom, w.right, w.top, w.left}) {
            peak = std::max(peak, v);
            if (!std::isfinite(v) || v > limit)
                throw instability_error(viscodem::detail::concat(
                    "consolidation blew up at step ", s.step_count(), " (t = ", s.time(),
                    " s): a wall stress is ", v, " Pa, above ", o.blow_up_factor,
                    " x the target ", o.target_stress, " Pa; dt/dt_crit = ", out.dt_over_dt_crit,
                    ". Lower safety_factor or max_velocity_m_per_s."));
        }
    };
    if (!o.history_csv.empty()) {
        BoxHistory history(o.history_csv, o.history_every);
        out.steps = sim.run_until(stop, o.max_steps, guard, history);
    } else {
        out.steps = sim.run_until(stop, o.max_steps, guard);
    }
    out.converged = out.steps < o.max_steps || stop.settled(sim);
    out.max_wall_stress = peak;
    const Assembly& fin = sim.assembly();
    out.wall_stress = wall_stresses(fin.walls, fin.thickness);
    out.box = box_geometry(fin.walls);
    out.contact_stress_tensor = contact_stress(sim, out.box.area());
    out.contacts_by_rule = contacts_by_rule(sim);

    // True masses back; the test stage's step from them.
    Assembly& as = sim.assembly();
    for (std::size_t b = 0; b < as.body_count(); ++b) {
        as.body_mass[b] = true_mass[b];
        as.body_inertia[b] = true_inertia[b];
        as.body_inv_mass[b] = 1.0 / true_mass[b];
        as.body_inv_inertia[b] = 1.0 / true_inertia[b];
    }
    out.test_time_step = o.safety_factor * sim.critical_time_step();
    out.state = capture(sim);
    out.state.settings.time_step = out.test_time_step;
    out.laws = laws;
    out.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

/// Area fractions of the consolidated assembly over the box: quartz and bitumen from the body
/// masses (mass / (rho t)), water from the water volume, air the rest.
inline PhaseFractions assembly_fractions(const Assembly& a, const BoxGeometry& box,
                                         const OilSandParameters& p, double water_volume) {
    double q = 0.0, b = 0.0;
    for (std::size_t k = 0; k < a.body_count(); ++k) {
        const bool bitumen = a.pebble_phase[a.body_first_pebble[k]] == phase::bitumen;
        (bitumen ? b : q) +=
            a.body_mass[k] / ((bitumen ? p.bitumen_density : p.quartz_density) * a.thickness);
    }
    const double area = box.area();
    const double w = water_volume / a.thickness;
    return {q / area, b / area, w / area, 1.0 - (q + b + w) / area};
}

} // namespace viscodem::oilsand
