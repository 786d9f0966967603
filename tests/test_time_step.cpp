// The automatic time step (Settings::auto_time_step, core/auto_time_step.hpp): dt follows
// fraction x dt_crit across neighbour rebuilds and mass changes; a free flight stays exact and an
// oscillator second order while dt changes (leapfrog's half-step velocities re-centred); the
// energy ledger of a damped pour closes as well as with a fixed step; the exact Burgers scheme
// follows its closed forms through the changes; bad settings are refused by name.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {

constexpr double g = 9.81;

/// Kinetic energy at the instant of the positions (leapfrog keeps v(n + 1/2)).
template <class Sim>
double kinetic_at_whole_steps(const Sim& sim) {
    const Assembly& a = sim.assembly();
    const double h = 0.5 * sim.time_step();
    double e = 0.0;
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        if (a.is_kinematic(b)) continue;
        const Vec2 v = a.body_velocity[b] - (h * a.body_inv_mass[b]) * a.body_force[b];
        const double w = a.body_angular_velocity[b] - h * a.body_inv_inertia[b] * a.body_torque[b];
        e += 0.5 * a.body_mass[b] * squared_norm(v) + 0.5 * a.body_inertia[b] * w * w;
    }
    return e;
}

/// 108 polydisperse quartz discs on a loose grid above the floor of a walled box.
Assembly pour_sample() {
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.03, 0.08});
    for (int j = 0; j < 12; ++j)
        for (int i = 0; i < 9; ++i)
            a.add_disc({.center = {(i + 0.5) * 3.2e-3 + 2e-4 * (j % 2 ? 1 : -1),
                                   (j + 0.5) * 3.2e-3 + 3e-3},
                        .radius = 1.0e-3 + 3e-4 * ((i * 7 + j * 3) % 5) / 5.0,
                        .density = 2650.0});
    return a;
}
const Linear::Params grains{.normal_stiffness = 1e6,
                            .tangential_stiffness = 5e5,
                            .friction = 0.5,
                            .normal_damping_ratio = 0.3};

struct PourResult {
    std::size_t steps = 0, dt_changes = 0;
    double lowest_ratio = 1e300, highest_ratio = 0.0; ///< dt / critical_time_step()
    double smallest_dt = 1e300, largest_dt = 0.0;
    double ledger_error = 0.0; ///< largest |energy balance| / the potential energy released
    double released = 0.0;     ///< potential energy released [J]
    double kinetic_end = 0.0;  ///< at the end / released
};

/// The pour for `t_end`; auto_fraction > 0: automatic, else fixed at fixed_fraction x the
/// critical step of the loose start.
PourResult pour(double auto_fraction, double fixed_fraction, double t_end) {
    Settings s{.gravity = {0.0, -g}, .threads = 1, .log = nullptr};
    if (auto_fraction > 0.0) {
        s.auto_time_step = AutoTimeStep{.fraction = auto_fraction};
    } else {
        Settings probe = s;
        probe.time_step = 1e-300;
        s.time_step = fixed_fraction *
                      Simulation<Linear>(pour_sample(), {grains}, probe).critical_time_step();
    }
    Simulation<Linear> sim(pour_sample(), {grains}, s);
    const double potential0 = sim.gravitational_potential();
    const double energy0 = kinetic_at_whole_steps(sim) + sim.stored_energy() + potential0;
    PourResult r;
    double last = sim.time_step(), worst = 0.0;
    sim.run_until(
        [&](const auto& m) {
            const auto& l = m.energy_ledger();
            const double balance = kinetic_at_whole_steps(m) + m.stored_energy() +
                                   m.gravitational_potential() + l.contact_dissipation +
                                   l.damping_dissipation - l.wall_work - energy0;
            worst = std::max(worst, std::fabs(balance));
            r.released = std::max(r.released, potential0 - m.gravitational_potential());
            if (m.time_step() != last) ++r.dt_changes;
            last = m.time_step();
            r.smallest_dt = std::min(r.smallest_dt, last);
            r.largest_dt = std::max(r.largest_dt, last);
            if (m.step_count() % 25 == 0) {
                const double ratio = m.time_step() / m.critical_time_step();
                r.lowest_ratio = std::min(r.lowest_ratio, ratio);
                r.highest_ratio = std::max(r.highest_ratio, ratio);
            }
            return m.time() >= t_end;
        },
        10'000'000);
    r.steps = sim.step_count();
    r.ledger_error = worst / r.released;
    r.kinetic_end = kinetic_at_whole_steps(sim) / r.released;
    return r;
}

/// A pair that keeps dt changing: a light disc resting on the floor and one dropped on it from
/// 2 mm, bouncing without loss. Whenever the upper one comes within the skin of the lower, the
/// lower has two candidate contacts and the critical step of the scene drops by sqrt(2).
void add_bouncing_pair(Assembly& a, double x, double r) {
    a.add_disc({.center = {x, r}, .radius = r, .density = 400.0});
    a.add_disc({.center = {x, 3.0 * r + 2e-3}, .radius = r, .density = 400.0});
}

} // namespace

TEST_CASE("automatic dt: fraction x dt_crit across the rebuilds of a pour; the ledger closes") {
    const double t_end = 0.4;
    const PourResult fixed = pour(0.0, 0.3, t_end);
    const PourResult a3 = pour(0.3, 0.0, t_end);
    const PourResult a15 = pour(0.15, 0.0, t_end);
    CAPTURE(fixed.highest_ratio);
    CAPTURE(a3.ledger_error);
    CAPTURE(a15.ledger_error);
    CAPTURE(fixed.ledger_error);
    // The motivation: a fixed step chosen at 0.3 of the loose start's dt_crit drifts far up as
    // the discs gather neighbours.
    CHECK(fixed.highest_ratio > 0.6);
    for (const PourResult* r : {&a3, &a15}) {
        // dt_crit changed (the pile packed), dt followed it, and dt/dt_crit stayed the fraction
        // (checked every 25 steps against a fresh critical_time_step()).
        CHECK(r->dt_changes >= 3);
        CHECK(r->largest_dt / r->smallest_dt > 2.0);
        CHECK(r->kinetic_end < 1e-5); // at rest
    }
    CHECK(a3.lowest_ratio == rel_approx(0.3).epsilon(1e-12));
    CHECK(a3.highest_ratio == rel_approx(0.3).epsilon(1e-12));
    CHECK(a15.lowest_ratio == rel_approx(0.15).epsilon(1e-12));
    CHECK(a15.highest_ratio == rel_approx(0.15).epsilon(1e-12));
    // The ledger: kinetic + stored + potential + dissipated - wall work stays at its start. What
    // is left is the dashpots' booking on the half-step velocity, first order in dt (measured:
    // 1.8 % of the released energy at 0.3, 0.9 % at 0.15; the fixed step, drifting to 0.87 of
    // dt_crit, 4.5 %): within 3 %, halving with the fraction, and below the fixed step's.
    CHECK(a3.ledger_error < 0.03);
    CHECK(a3.ledger_error / a15.ledger_error == rel_approx(2.0).epsilon(0.2));
    CHECK(a3.ledger_error < fixed.ledger_error);
}

TEST_CASE("automatic dt: a free flight stays exact while dt changes (half steps re-centred)") {
    // Under constant acceleration the variable-step central difference is exact, so every
    // change of dt must leave the flight on its parabola to round-off. Left un-centred, each
    // change would shift the velocity by g (dt_new - dt_old) / 2: here about 1e-5 m/s, 1e-6 m
    // of height after the flight, 1e4 times the tolerance.
    const auto flight = [](auto integrator, bool half_steps) {
        using Sim = Simulation<Linear, decltype(integrator)>;
        const double r = 1e-3;
        Assembly a;
        a.add_box_walls({0.0, 0.0}, {0.05, 0.6});
        add_bouncing_pair(a, 0.04, r);
        const Vec2 x0{0.01, 0.05}, v0{0.01, 2.0};
        a.add_disc({.center = x0, .radius = r, .density = 2650.0, .velocity = v0});
        Sim sim(a, {Linear::Params{.normal_stiffness = 1e5}},
                {.auto_time_step = AutoTimeStep{.fraction = 0.25},
                 .gravity = {0.0, -g},
                 .threads = 1,
                 .log = nullptr,
                 .guard = {.interval = 1}},
                integrator);
        const double h0 = sim.time_step();
        double worst = 0.0, last = h0;
        std::size_t changes = 0;
        const auto watch = [&](const Sim& s) {
            const double t = s.time();
            // Leapfrog takes the given velocity as v(h0 / 2), velocity Verlet as v(0).
            const double y =
                x0.y + v0.y * t - g * (0.5 * t * t - (half_steps ? 0.5 * h0 * t : 0.0));
            const Vec2 p = s.assembly().body_position[2];
            worst = std::max({worst, std::fabs(p.y - y), std::fabs(p.x - (x0.x + v0.x * t))});
            if (s.time_step() != last) ++changes;
            last = s.time_step();
        };
        // Up and nearly back (0.4 s), the bouncing pair changing dt at rebuilds; in between the
        // pair's masses change twice, which sets a new dt at once (scale_body_masses).
        sim.run_until([&](const Sim& s) { return s.time() >= 0.15; }, 1'000'000, watch);
        const std::vector<double> heavier{1.7, 1.7, 1.0}, lighter{0.5, 0.5, 1.0};
        sim.scale_body_masses(heavier);
        CHECK(sim.time_step() == rel_approx(0.25 * sim.critical_time_step()).epsilon(1e-12));
        sim.run_until([&](const Sim& s) { return s.time() >= 0.25; }, 1'000'000, watch);
        sim.scale_body_masses(lighter);
        CHECK(sim.time_step() == rel_approx(0.25 * sim.critical_time_step()).epsilon(1e-12));
        sim.run_until([&](const Sim& s) { return s.time() >= 0.4; }, 1'000'000, watch);
        CAPTURE(changes);
        CHECK(changes >= 8);
        CHECK(worst < 1e-10); // [m], over a flight of 0.2 m
    };
    SUBCASE("leapfrog") {
        flight(Leapfrog{}, true);
    }
    SUBCASE("velocity Verlet") {
        flight(VelocityVerlet{}, false);
    }
}

TEST_CASE("automatic dt: an oscillator stays second order while others change dt") {
    // A disc resting on the floor oscillates on its contact spring about its equilibrium (it
    // never leaves the floor): y = y_eq + A cos(w t). A bouncing pair elsewhere changes dt at
    // its rebuilds; the oscillator's error must still fall as dt^2 (leapfrog's phase error).
    const auto error = [](double fraction, std::size_t& changes) {
        const double r = 1e-3, k = 1e5;
        Assembly a;
        a.add_box_walls({0.0, 0.0}, {0.04, 0.04});
        a.add_disc({.center = {0.01, r}, .radius = r, .density = 2650.0});
        add_bouncing_pair(a, 0.03, r);
        const double m = a.body_mass[0], w = std::sqrt(k / m);
        const double y_eq = r - m * g / k, amp = 0.5 * m * g / k;
        a.body_position[0].y = y_eq + amp;
        Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = k}},
                               {.auto_time_step = AutoTimeStep{.fraction = fraction},
                                .gravity = {0.0, -g},
                                .threads = 1,
                                .log = nullptr,
                                .guard = {.interval = 1}});
        // v(dt/2) of a start at rest, so that the start adds no first-order error.
        sim.assembly().body_velocity[0].y = -w * w * amp * 0.5 * sim.time_step();
        double worst = 0.0, last = sim.time_step();
        changes = 0;
        sim.run_until(
            [&](const auto& s) {
                const double y = y_eq + amp * std::cos(w * s.time());
                worst = std::max(worst, std::fabs(s.assembly().body_position[0].y - y) / amp);
                if (s.time_step() != last) ++changes;
                last = s.time_step();
                return s.time() >= 0.3;
            },
            1'000'000);
        return worst;
    };
    std::size_t c1 = 0, c2 = 0;
    const double e1 = error(0.2, c1), e2 = error(0.1, c2);
    CAPTURE(e1);
    CAPTURE(e2);
    CHECK(c1 >= 8);
    CHECK(c2 >= 8);
    CHECK(e2 < 0.05);
    CHECK(std::log2(e1 / e2) == rel_approx(2.0).epsilon(0.1));
}

namespace {
constexpr BurgersElement element{1e6, 5e5, 4e5, 2e4}; // K_m, C_m, K_k, C_k (docs/burgers.md)
using BurgersScene =
    ByPhase<Rule<phase::bitumen, phase::bitumen, Burgers>,
            Rule<phase::bitumen, phase::wall, Burgers>, Rule<phase::quartz, phase::any, Linear>>;
} // namespace

TEST_CASE("automatic dt: exact Burgers relaxation and creep follow the closed forms") {
    // One scene, three parts: (1) two kinematic bitumen discs, pressed together by u0 over the
    // first step and then held: the contact force relaxes as u0 G(t) for a step spread over the
    // first dt (1e-6); (2) a bitumen disc resting on the floor under its weight F = m g creeps
    // as F J(t), up to its inertia (local damping takes the ringing of the sudden load); (3) a
    // light quartz disc whose mass is halved and restored every 10 ms, so that dt changes
    // 39 times within the run and the exact scheme's coefficients, cached per dt, must follow.
    const double r = 1e-3, u0 = 1e-5, m_creep = 0.0025;
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.04, 0.04});
    a.add_disc({.center = {0.01, 0.02}, .radius = r, .density = 1000.0, .phase = phase::bitumen});
    a.add_disc({.center = {0.01 + 2.0 * r, 0.02},
                .radius = r,
                .density = 1000.0,
                .phase = phase::bitumen});
    a.make_kinematic(0);
    a.make_kinematic(1);
    a.add_disc({.center = {0.02, r},
                .radius = r,
                .density = m_creep / (std::numbers::pi * r * r),
                .phase = phase::bitumen});
    a.add_disc({.center = {0.03, r}, .radius = r, .density = 1000.0});
    const Burgers::Params bitumen{
        .normal = element, .shear = element, .scheme = BurgersScheme::exact};
    using Sim = Simulation<BurgersScene, Leapfrog, PrescribedWalls, LocalDamping>;
    Sim sim(a, {bitumen, bitumen, Linear::Params{.normal_stiffness = 1e6}},
            {.auto_time_step = AutoTimeStep{.fraction = 0.3},
             .gravity = {0.0, -g},
             .threads = 1,
             .log = nullptr},
            {}, {}, LocalDamping{0.7});
    const double h0 = sim.time_step();
    sim.assembly().body_velocity[1] = {-u0 / h0, 0.0};
    sim.step();
    sim.assembly().body_velocity[1] = {};
    const double force = m_creep * g;
    double worst_relax = 0.0, worst_creep = 0.0, last = sim.time_step();
    std::size_t changes = 0;
    const auto watch = [&](const Sim& s) {
        const double relax = burgers::ramp_relaxation(element, u0, h0, s.time());
        worst_relax =
            std::max(worst_relax, std::fabs(-s.assembly().body_force[0].x - relax) / relax);
        if (s.time() >= 0.05) {
            const double creep = force * burgers::creep_compliance(element, s.time());
            const double u = r - s.assembly().body_position[2].y;
            worst_creep = std::max(worst_creep, std::fabs(u - creep) / creep);
        }
        if (s.time_step() != last) ++changes;
        last = s.time_step();
    };
    for (int k = 1; k <= 40; ++k) {
        sim.run_until([&](const Sim& s) { return s.time() >= 0.01 * k; }, 1'000'000, watch);
        sim.scale_body_masses({1.0, 1.0, 1.0, k % 2 ? 0.5 : 2.0});
    }
    CAPTURE(worst_relax);
    CAPTURE(worst_creep);
    CHECK(changes >= 39);
    CHECK(worst_relax < 1e-6);
    // The creep's own floor here is its inertia (measured: 1.4e-3 with a fixed dt of 2e-6 s,
    // 1.2e-3 with the automatic one): within 2e-3 from 50 ms to 0.4 s.
    CHECK(worst_creep < 2e-3);
}

TEST_CASE("automatic dt: bad settings are refused by name") {
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.01, 0.01});
    a.add_disc({.center = {0.005, 0.002}, .radius = 1e-3, .density = 2650.0});
    const Linear::Params p{.normal_stiffness = 1e6};
    const auto build = [&](Settings s) {
        s.log = nullptr;
        return error_of([&] { Simulation<Linear> sim(a, {p}, s); });
    };
    for (double bad : {0.0, -0.3, 1.5, std::nan("")}) {
        CAPTURE(bad);
        CHECK_MESSAGE(build({.auto_time_step = AutoTimeStep{.fraction = bad}})
                              .find("auto_time_step.fraction (dt / dt_crit) must be in (0, 1]") !=
                          std::string::npos,
                      "fraction");
    }
    CHECK(build({.auto_time_step = AutoTimeStep{.fraction = 1.5}}).find("got 1.5") !=
          std::string::npos);
    CHECK(build({.auto_time_step = AutoTimeStep{.max_step = -1e-6}})
              .find("auto_time_step.max_step [s] must be >= 0") != std::string::npos);
    CHECK(build({.auto_time_step = AutoTimeStep{.max_step = 1e-6, .min_step = 2e-6}})
              .find("min_step = 2e-06 s is above max_step = 1e-06 s") != std::string::npos);
    CHECK(build({.auto_time_step = AutoTimeStep{}, .mass_rescaling_safety = 0.5})
              .find("mass_rescaling_safety = 0.5") != std::string::npos);
    // The disc's critical step is sqrt(m / k) / sqrt(2) = 6.45e-5 s: 0.3 of it is below 1e-4.
    CHECK(build({.auto_time_step = AutoTimeStep{.min_step = 1e-4}})
              .find("is below auto_time_step.min_step = 0.0001 s") != std::string::npos);
    // Without auto_time_step the fixed step is still required.
    CHECK(build({}).find("time_step [s]") != std::string::npos);

    // A good one: the cap holds, and a fixed time_step given beside it is replaced.
    Simulation<Linear> capped(a, {p},
                              {.time_step = 1.0,
                               .auto_time_step = AutoTimeStep{.fraction = 1.0, .max_step = 1e-5},
                               .log = nullptr});
    CHECK(capped.time_step() == 1e-5);

    // Nothing dynamic: no finite critical step, so a cap is needed.
    Assembly still = a;
    still.make_kinematic(0);
    CHECK(error_of([&] {
              Simulation<Linear> sim(still, {p},
                                     {.auto_time_step = AutoTimeStep{}, .log = nullptr});
          }).find("set auto_time_step.max_step") != std::string::npos);
    Simulation<Linear> kinematic(
        still, {p}, {.auto_time_step = AutoTimeStep{.max_step = 2e-5}, .log = nullptr});
    CHECK(kinematic.time_step() == 2e-5);
}

TEST_CASE("automatic dt: a rebuild that would go below min_step stops the run by name") {
    // The pour's dt_crit halves as the pile packs: a floor between the two stops it.
    Settings probe{.time_step = 1e-300, .log = nullptr};
    const double loose = Simulation<Linear>(pour_sample(), {grains}, probe).critical_time_step();
    Simulation<Linear> sim(
        pour_sample(), {grains},
        {.auto_time_step = AutoTimeStep{.fraction = 0.3, .min_step = 0.2 * loose},
         .gravity = {0.0, -g},
         .threads = 1,
         .log = nullptr});
    std::string what;
    try {
        sim.run(200'000);
    } catch (const instability_error& e) {
        what = e.what();
    }
    CAPTURE(what);
    CHECK(what.find("automatic time step at the neighbour rebuild at step ") != std::string::npos);
    CHECK(what.find("is below auto_time_step.min_step") != std::string::npos);
    CHECK(sim.time_step() >= 0.2 * loose);
}
