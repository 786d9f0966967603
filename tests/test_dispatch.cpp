// Law composition (Sum) and per-phase-pair dispatch (ByPhase), and the invariants every law keeps.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <vector>

#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/capillary.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/contact/sum.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
constexpr double r = 1.0e-3; // [m]

Capillary<>::Params water(double viscosity = 0.0) {
    return {.bridge_volume = 1e-11,
            .surface_tension = 0.0728,
            .contact_angle_deg = 10.0,
            .viscosity = viscosity};
}
Linear::Params spring(double k) {
    return {.normal_stiffness = k,
            .tangential_stiffness = 0.5 * k,
            .friction = 0.4,
            .normal_damping = 5.0};
}

// Parameters every invariant test runs with, one set per law.
template <class Law>
typename Law::Params params_for();
template <>
Linear::Params params_for<Linear>() {
    return spring(1e5);
}
template <>
Capillary<>::Params params_for<Capillary<>>() {
    return water(1e-3);
}
template <>
Capillary<capillary::Soulie>::Params params_for<Capillary<capillary::Soulie>>() {
    auto p = water(1e-3);
    p.rupture = capillary::Rupture::willett;
    return p;
}
template <>
Sum<Linear, Capillary<>>::Params params_for<Sum<Linear, Capillary<>>>() {
    return {spring(1e5), water(1e-3)};
}

bool is_fresh(const Linear::State& s) {
    return s.tangential_spring_force == 0.0;
}
bool is_fresh(const Capillary<>::State& s) {
    return !s.bridge;
}
bool is_fresh(const Sum<Linear, Capillary<>>::State& s) {
    return is_fresh(s.first) && is_fresh(s.second);
}

double rel(double a, double b) {
    return std::fabs(a - b) / std::fabs(b);
}
} // namespace

static_assert(check_contact_law<Sum<Linear, Capillary<>>>());
static_assert(ContactLaw<Sum<Sum<Linear, Capillary<>>, Linear>>);
static_assert(HasStoredEnergy<Sum<Capillary<>, Linear>>);
static_assert(!HasStoredEnergy<Sum<Capillary<>, Capillary<>>>);

TEST_CASE_TEMPLATE("invariants every law keeps: no force beyond reach, dissipation >= 0, a fresh "
                   "state after separation",
                   Law, Linear, Capillary<>, Capillary<capillary::Soulie>,
                   Sum<Linear, Capillary<>>) {
    const auto p = params_for<Law>();
    const double reach = Law::reach(p, r, r);
    // Pebble 1 (kinematic) slides past pebble 0 (held) with a tangential velocity, is pressed in,
    // pulled out beyond reach, then stays there.
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 2650.0});
    a.add_disc({.center = {2.0 * r + 0.5 * reach + 1e-6, 0.0}, .radius = r, .density = 2650.0});
    a.make_kinematic(0);
    a.make_kinematic(1);
    const double dt = 1e-6;
    Simulation<Law> sim(a, {p}, {.time_step = dt, .log = nullptr});
    const auto move = [&](double vx, double vy, int steps) {
        sim.assembly().body_velocity[1] = {vx, vy};
        for (int s = 0; s < steps; ++s) {
            const double before = sim.energy_ledger().contact_dissipation;
            sim.step();
            CHECK(sim.energy_ledger().contact_dissipation >= before);
        }
    };
    const double in = 0.5 * reach + 1e-6 + 2e-6; // travel to an overlap of 2 um
    move(-in / (200 * dt), 0.01, 200);
    const auto& L = sim.template contacts<0>();
    REQUIRE(L.i.size() == 1);
    CHECK(sim.active_contacts() == 1);
    CHECK(sim.assembly().body_force[0].x != 0.0); // it acts when pressed in
    const double out = 2e-6 + reach + 1e-5;       // to 10 um beyond reach
    move(out / (300 * dt), -0.01, 300);
    move(0.0, 0.0, 3);
    CHECK(sim.energy_ledger().contact_dissipation > 0.0);
    REQUIRE(L.i.size() == 1); // still a candidate (within reach + skin) ...
    CHECK(sim.active_contacts() == 0);
    CHECK(sim.assembly().body_force[0].x == 0.0); // ... but it does nothing
    CHECK(sim.assembly().body_force[0].y == 0.0);
    CHECK(sim.assembly().body_torque[0] == 0.0);
    CHECK(is_fresh(L.state[0]));
}

TEST_CASE("Sum is exactly the sum of its laws: forces, states, dissipation, stiffness, reach") {
    using S = Sum<Linear, Capillary<>>;
    const S::Params p{spring(1e5), water(1e-3)};
    S::State s{};
    Linear::State sl{};
    Capillary<>::State sc{};
    ContactKinematics k;
    k.radius_i = r;
    k.radius_j = 1.3 * r;
    k.dt = 1e-6;
    k.effective_mass = 1e-3;
    const double reach = S::reach(p, k.radius_i, k.radius_j);
    CHECK(reach == Capillary<>::reach(p.second, k.radius_i, k.radius_j));
    CHECK(S::stiffness(p) == Linear::stiffness(p.first) + Capillary<>::stiffness(p.second));
    // springs in parallel: the stiffness of two laws is the sum, not the larger one
    CHECK(Sum<Linear, Linear>::stiffness({spring(1e5), spring(3e5)}) == 4e5);
    // approach from beyond reach, press in, slide, pull out past rupture
    for (int n = 0; n < 400; ++n) {
        const double phase = n / 400.0;
        k.overlap = -1.2 * reach + 2.0 * reach * std::sin(3.14159 * phase) + 1e-6 * phase;
        k.overlap_rate = 0.01 * std::cos(3.14159 * phase);
        k.tangential_velocity = 0.02 * std::sin(7.0 * phase);
        CAPTURE(n);
        const auto rs = S::evaluate(p, s, k);
        // What the engine would do with each law alone: evaluate it only within its reach.
        const bool in_l = k.overlap > -Linear::reach(p.first, k.radius_i, k.radius_j);
        const bool in_c = k.overlap > -Capillary<>::reach(p.second, k.radius_i, k.radius_j);
        const auto rl = in_l ? Linear::evaluate(p.first, sl, k) : ContactResponse<Linear::State>{};
        const auto rc =
            in_c ? Capillary<>::evaluate(p.second, sc, k) : ContactResponse<Capillary<>::State>{};
        CHECK(rs.normal_force == rl.normal_force + rc.normal_force);
        CHECK(rs.tangential_force == rl.tangential_force + rc.tangential_force);
        CHECK(rs.dissipated == rl.dissipated + rc.dissipated);
        CHECK(rs.state.first.tangential_spring_force == rl.state.tangential_spring_force);
        CHECK(rs.state.second.bridge == rc.state.bridge);
        CHECK(S::stored_energy(p, rs.state, k) ==
              (in_l ? Linear::stored_energy(p.first, rl.state, k) : 0.0));
        s = rs.state;
        sl = rl.state;
        sc = rc.state;
    }
    CHECK_THROWS_WITH_AS(S::validate({spring(1e5), {}}), doctest::Contains("bridge_volume"),
                         input_error);
    CHECK_THROWS_WITH_AS(S::validate({Linear::Params{}, water()}),
                         doctest::Contains("normal_stiffness"), input_error);
}

namespace {
using Rules =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>,
            Rule<phase::water, phase::any, Sum<Linear, Capillary<>>>,
            Rule<phase::bitumen, phase::any, Linear>, Rule<phase::quartz, phase::wall, Linear>>;
Rules::params_type rule_params() {
    return {spring(1e6), {spring(2e6), water()}, spring(3e6), spring(4e6)};
}
} // namespace

TEST_CASE("dispatch is symmetric: (a, b) and (b, a) go to the same rule") {
    for (int x = 0; x < phase::max_phases; ++x)
        for (int y = 0; y < phase::max_phases; ++y) {
            CAPTURE(x);
            CAPTURE(y);
            CHECK(Rules::rule_for(PhaseId(x), PhaseId(y)) ==
                  Rules::rule_for(PhaseId(y), PhaseId(x)));
            CHECK(Rules::table[x * phase::max_phases + y] ==
                  Rules::table[y * phase::max_phases + x]);
        }
    static_assert(Rules::rule_for(phase::quartz, phase::quartz) == 0);
    static_assert(Rules::rule_for(phase::water, phase::quartz) == 1);
    static_assert(Rules::rule_for(phase::bitumen, phase::water) == 1); // first match wins
    static_assert(Rules::rule_for(phase::wall, phase::bitumen) == 2);
    static_assert(Rules::rule_for(phase::wall, phase::quartz) == 3);
    static_assert(Rules::rule_for(phase::wall, phase::wall) == -1); // never needed

    // In the engine: the same pair with its pebbles in either order, same rule, same force.
    std::array<double, 2> force{};
    for (int order = 0; order < 2; ++order) {
        Assembly a;
        const PhaseId first = order == 0 ? phase::quartz : phase::water;
        const PhaseId second = order == 0 ? phase::water : phase::quartz;
        a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 2650.0, .phase = first});
        a.add_disc(
            {.center = {2.0 * r - 1e-6, 0.0}, .radius = r, .density = 2650.0, .phase = second});
        a.make_kinematic(0);
        a.make_kinematic(1);
        Simulation<Rules> sim(a, rule_params(), {.time_step = 1e-7, .log = nullptr});
        sim.step();
        CHECK(sim.active_contacts<1>() == 1);
        CHECK(sim.active_contacts() == 1);
        force[order] = sim.assembly().body_force[0].x;
    }
    CHECK(force[0] == force[1]);
    CHECK(force[0] < 0.0); // the 1 um spring (2 N) beats the bridge (0.45 mN)
}

TEST_CASE("a three-phase assembly with walls: every contact is handled by the law its rule "
          "names") {
    // A row of held discs on a bottom wall, each pressed 1 um into the wall and its neighbour:
    //   Q0 Q1 W2 B3 B4 Q5   (quartz, water, bitumen)
    // pairs: Q0-Q1 rule 0; Q1-W2, W2-B3 rule 1 (water first); B3-B4, B4-Q5 rule 2;
    // walls: W2 rule 1; B3, B4 rule 2; Q0, Q1, Q5 rule 3.
    const double d = 1e-6;
    const std::array<PhaseId, 6> phases = {phase::quartz,  phase::quartz,  phase::water,
                                           phase::bitumen, phase::bitumen, phase::quartz};
    Assembly a;
    for (std::size_t n = 0; n < phases.size(); ++n)
        a.add_disc({.center = {(2.0 * r - d) * double(n), r - d},
                    .radius = r,
                    .density = 2650.0,
                    .phase = phases[n]});
    for (std::size_t b = 0; b < a.body_count(); ++b) a.make_kinematic(b);
    a.add_wall({.a = {-1.0, 0.0}, .b = {1.0, 0.0}});
    // A far, free quartz disc that touches nothing keeps a body without contacts in the run.
    a.add_disc({.center = {0.0, 0.1}, .radius = r, .density = 2650.0});
    Simulation<Rules> sim(a, rule_params(), {.time_step = 1e-7, .log = nullptr});
    sim.step();
    CHECK(sim.active_contacts<0>() == 1);
    CHECK(sim.active_contacts<1>() == 3);
    CHECK(sim.active_contacts<2>() == 4);
    CHECK(sim.active_contacts<3>() == 3);
    CHECK(sim.active_contacts() == 11);
    CHECK(sim.contacts<1>().i.size() == 2);
    CHECK(sim.contacts<1>().wall_pebble.size() == 1);
    CHECK(sim.contacts<3>().i.empty()); // quartz-wall law holds no pebble pairs

    // Forces on chosen contacts: |normal force| = k d, minus the bridge for water contacts.
    const double bridge = Capillary<>::bridge_force(water(), 0.0, r, r, 1.0);
    const double bridge_wall = Capillary<>::bridge_force(water(), 0.0, r, 0.0, 1.0);
    CHECK(rel(bridge, 2.0 * std::numbers::pi * r * 0.0728 *
                          std::cos(10.0 * std::numbers::pi / 180.0)) <= 1e-12);
    int checked = 0;
    sim.for_each_contact([&](const ContactView& c) {
        const double fn = -dot(c.force_on_i, c.normal); // repulsive positive
        CAPTURE(c.rule);
        CAPTURE(c.i);
        CAPTURE(c.j);
        // The overlaps are d to rounding of the positions (1e-19 m): 1e-9 relative.
        if (!c.is_wall && c.i == 0 && c.j == 1) {
            CHECK(c.rule == 0);
            CHECK(rel(fn, 1e6 * c.overlap) <= 1e-12);
            CHECK(rel(fn, 1e6 * d) <= 1e-9);
            ++checked;
        }
        if (!c.is_wall && c.i == 1 && c.j == 2) {
            CHECK(c.rule == 1);
            CHECK(rel(fn, 2e6 * c.overlap - bridge) <= 1e-12);
            ++checked;
        }
        if (!c.is_wall && c.i == 3 && c.j == 4) {
            CHECK(c.rule == 2);
            CHECK(rel(fn, 3e6 * c.overlap) <= 1e-12);
            ++checked;
        }
        if (c.is_wall && c.i == 2) {
            CHECK(c.rule == 1);
            CHECK(rel(fn, 2e6 * c.overlap - bridge_wall) <= 1e-12);
            ++checked;
        }
        if (c.is_wall && c.i == 5) {
            CHECK(c.rule == 3);
            CHECK(rel(fn, 4e6 * c.overlap) <= 1e-12);
            CHECK(rel(fn, 4e6 * d) <= 1e-9);
            ++checked;
        }
    });
    CHECK(checked == 5);
    // The wall carries the sum of its contacts, each by its own law.
    const double expected_wall = (4e6 * 3 + 2e6 + 3e6 * 2) * d - bridge_wall;
    CHECK(rel(-sim.assembly().walls[0].force.y, expected_wall) <= 1e-9);
    CHECK(sim.assembly().walls[0].contact_count == 6);
}

TEST_CASE("a phase pair no rule covers is refused at run time naming the pair") {
    // ByPhase checks the pairs its rules name at compile time (tests/compile_fail); a pebble of a
    // phase no rule names is caught when the simulation is built.
    using QuartzOnly = ByPhase<Rule<phase::quartz, phase::quartz, Linear>>;
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 2650.0});
    a.add_disc({.center = {0.1, 0.0}, .radius = r, .density = 2650.0, .phase = phase::water});
    CHECK_THROWS_WITH_AS(
        Simulation<QuartzOnly>(a, {spring(1e6)}, {.time_step = 1e-7, .log = nullptr}),
        doctest::Contains("no contact rule covers the phase pair (quartz 0, water 2)"),
        input_error);
}
