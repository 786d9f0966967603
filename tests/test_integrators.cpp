// The three integrators on a smooth problem: a disc pressed between two walls is a harmonic
// oscillator of stiffness 2k. Halving dt shows each scheme's order.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <numbers>
#include <type_traits>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/integrate/odeint.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
const double r = 0.01, rho = 2650.0, k = 1e6, v0 = 0.01;
const double m = rho * std::numbers::pi * r * r;
const double omega = std::sqrt(2.0 * k / m);

// Starts at the equilibrium with speed v0 (zero force there, so a half-step velocity is v0 to
// second order and leapfrog keeps its order); exact x(t) = v0 / omega sin(omega t). Measured at
// a zero crossing, where the phase error (the leading one) shows.
template <class Integrator>
double position_error(int steps_per_period) {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = rho, .velocity = {v0, 0.0}});
    a.add_wall({.a = {-0.99 * r, 1.0}, .b = {-0.99 * r, -1.0}});
    a.add_wall({.a = {0.99 * r, -1.0}, .b = {0.99 * r, 1.0}});
    const double period = 2.0 * std::numbers::pi / omega;
    const double dt = period / steps_per_period;
    Simulation<Linear, Integrator> sim(a,
                                       {Linear::Params{.normal_stiffness = k, .no_tension = false}},
                                       {.time_step = dt, .log = nullptr});
    const int steps = static_cast<int>(1.5 * steps_per_period);
    sim.run(steps);
    const double t = steps * dt;
    return std::fabs(sim.assembly().body_position[0].x - v0 / omega * std::sin(omega * t)) /
           (v0 / omega);
}

template <class Integrator>
double observed_order(int n) {
    return std::log2(position_error<Integrator>(n) / position_error<Integrator>(2 * n));
}
} // namespace

TEST_CASE("Leapfrog and velocity Verlet are second order, Odeint<runge_kutta4> fourth") {
    CHECK(observed_order<Leapfrog>(64) == rel_approx(2.0).epsilon(0.1));
    CHECK(observed_order<VelocityVerlet>(64) == rel_approx(2.0).epsilon(0.1));
    CHECK(observed_order<Odeint<>>(32) == rel_approx(4.0).epsilon(0.1));
}

TEST_CASE("the three integrators agree within their error on the same problem") {
    const double lf = position_error<Leapfrog>(256);
    const double vv = position_error<VelocityVerlet>(256);
    const double rk = position_error<Odeint<>>(256);
    CHECK(lf < 2e-3);
    CHECK(vv < 2e-3);
    CHECK(rk < 1e-6);
}

// What the policy concepts say of the library's own policies (integrate/integrator_policy.hpp,
// boundary/boundary_policy.hpp), where a later edit could silently change it.
static_assert(MultiStageIntegrator<Odeint<>>);
static_assert(!MultiStageIntegrator<Leapfrog> && !MultiStageIntegrator<VelocityVerlet>);
static_assert(ReusesBodyForces<VelocityVerlet> && !ReusesBodyForces<Leapfrog>);
static_assert(!ReusesBodyForces<Odeint<>>);
static_assert(SelfIntegratingBoundary<StressPlatens>);
static_assert(!SelfIntegratingBoundary<Servo> && !SelfIntegratingBoundary<Haversine>);
static_assert(!SelfIntegratingBoundary<PrescribedWalls>);
// Odeint with a servo (a controller, not an equation of motion) is a valid composition; with
// StressPlatens it is refused at compile time (tests/compile_fail/odeint_with_platens.cpp).
static_assert(std::is_class_v<Simulation<Linear, Odeint<>, Servo>>);

TEST_CASE("Odeint refuses mass rescaling at construction, naming the setting and the integrator") {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = rho});
    const Linear::Params p{.normal_stiffness = k};
    const Settings rescaled{.time_step = 1e-6, .log = nullptr, .mass_rescaling_safety = 0.5};
    CHECK_THROWS_WITH_AS((Simulation<Linear, Odeint<>>(a, {p}, rescaled)),
                         doctest::Contains("mass_rescaling_safety = 0.5 cannot be used with the "
                                           "integrator 'Boost.odeint'"),
                         input_error);
    // The same settings with a single-stage integrator, and Odeint without rescaling, run.
    Simulation<Linear, Leapfrog> leapfrog(a, {p}, rescaled);
    leapfrog.run(2);
    CHECK(leapfrog.step_count() == 2);
    Simulation<Linear, Odeint<>> plain(a, {p}, {.time_step = 1e-6, .log = nullptr});
    plain.run(2);
    CHECK(plain.step_count() == 2);
}
