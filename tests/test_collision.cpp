// Binary collisions against the closed form of the linear spring-dashpot oscillator.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <functional>
#include <numbers>

#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
struct Outcome {
    double duration = 0.0;    // [s]
    double restitution = 0.0; // [-]
};

// Two equal discs approach head-on; the contact is timed from first to last active step.
// `prepare` runs on the built simulation before the first step.
template <class Integrator>
Outcome collide(double beta, double dt, bool against_wall,
                const std::function<void(Simulation<Linear, Integrator>&)>& prepare = {}) {
    const double r = 0.01, rho = 2650.0, v0 = 0.1;
    Assembly a;
    a.add_disc({.center = {-r - 1e-4, 0.0}, .radius = r, .density = rho, .velocity = {v0, 0.0}});
    if (against_wall)
        a.add_wall({.a = {0.0, -1.0}, .b = {0.0, 1.0}});
    else
        a.add_disc(
            {.center = {r + 1e-4, 0.0}, .radius = r, .density = rho, .velocity = {-v0, 0.0}});
    Linear::Params p{.normal_stiffness = 1e6, .normal_damping_ratio = beta, .no_tension = false};
    Simulation<Linear, Integrator> sim(a, {p}, {.time_step = dt, .log = nullptr});
    if (prepare) prepare(sim);
    double t_first = -1.0, t_last = -1.0;
    while (sim.time() < 0.05) {
        sim.step();
        if (sim.active_contacts() > 0) {
            if (t_first < 0.0) t_first = sim.time();
            t_last = sim.time();
        } else if (t_first >= 0.0) {
            break;
        }
    }
    const auto& b = sim.assembly().body_velocity;
    const double v_after = against_wall ? -b[0].x : (b[1].x - b[0].x) / 2.0;
    return {t_last - t_first + dt, v_after / v0};
}

double closed_form_duration(double k, double m, double beta) {
    return std::numbers::pi / (std::sqrt(k / m) * std::sqrt(1.0 - beta * beta));
}
double closed_form_restitution(double beta) {
    return std::exp(-beta * std::numbers::pi / std::sqrt(1.0 - beta * beta));
}
} // namespace

TEST_CASE("head-on collision: restitution and duration match the damped oscillator (0.5 %)") {
    const double m = 2650.0 * std::numbers::pi * 1e-4; // disc of r = 1 cm, t = 1 m
    for (double beta : {0.0, 0.1, 0.3}) {
        CAPTURE(beta);
        const double tc = closed_form_duration(1e6, m / 2.0, beta);
        const Outcome o = collide<Leapfrog>(beta, tc / 2000.0, false);
        CHECK(o.duration == rel_approx(tc).epsilon(0.005));
        CHECK(o.restitution == rel_approx(closed_form_restitution(beta)).epsilon(0.005));
    }
}

TEST_CASE("disc against a wall: restitution and duration with m* = m (0.5 %)") {
    const double m = 2650.0 * std::numbers::pi * 1e-4;
    for (double beta : {0.0, 0.2}) {
        CAPTURE(beta);
        const double tc = closed_form_duration(1e6, m, beta);
        const Outcome o = collide<VelocityVerlet>(beta, tc / 2000.0, true);
        CHECK(o.duration == rel_approx(tc).epsilon(0.005));
        CHECK(o.restitution == rel_approx(closed_form_restitution(beta)).epsilon(0.005));
    }
}

TEST_CASE("density scaling through the simulation keeps the dashpots' damping ratio (0.5 %)") {
    // The masses are scaled by f in the built model: the pair's dashpot must follow the new
    // effective mass, so the restitution stays beta's and the contact lasts as long as the
    // oscillator of mass f m / 2. With the old effective mass the damping ratio would be
    // beta / sqrt(f) (the restitution 0.91 instead of 0.37 here).
    const double m = 2650.0 * std::numbers::pi * 1e-4, beta = 0.3, f = 100.0;
    const double tc = closed_form_duration(1e6, f * m / 2.0, beta);
    const Outcome o =
        collide<Leapfrog>(beta, tc / 2000.0, false, [&](Simulation<Linear, Leapfrog>& sim) {
            CHECK_THROWS_WITH_AS(sim.scale_body_masses({f}),
                                 "scale_body_masses: 1 factors for 2 bodies", input_error);
            CHECK_THROWS_WITH_AS(
                sim.scale_body_masses({f, 0.0}),
                "scale_body_masses: factor for body 1 must be positive and finite, got 0",
                input_error);
            sim.scale_body_masses({f, f});
            CHECK(sim.assembly().body_mass[1] == rel_approx(f * m).epsilon(1e-12));
            CHECK(sim.assembly().body_inv_inertia[0] * sim.assembly().body_inertia[0] ==
                  rel_approx(1.0).epsilon(1e-12));
        });
    CHECK(o.duration == rel_approx(tc).epsilon(0.005));
    CHECK(o.restitution == rel_approx(closed_form_restitution(beta)).epsilon(0.005));
}
