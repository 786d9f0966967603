// The run guard (simulation/run_guard.hpp): each check trips on a run that went wrong and names the
// step, the body or contact and the quantity; legitimate runs never trip it.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// The run_stopped_error that f throws (its step is -1 when it throws none).
struct Stopped {
    std::string what, subject, quantity;
    long step = -1;
    double value = 0.0;
};
template <class F>
Stopped stopped(F&& f) {
    try {
        f();
    } catch (const run_stopped_error& e) {
        return {e.what(), e.subject(), e.quantity(), long(e.step()), e.value()};
    }
    return {};
}
bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// ---- test-only laws: each stands for a bug a law could have --------------------------------

/// A spring whose force turns NaN once the overlap passes `at`; its state stays finite.
struct NaNForce {
    struct Params {
        double k = 1e4;
        double at = 1e-4;
    };
    struct State {
        double overlap = 0.0;
        template <class Archive>
        void serialize(Archive& ar) {
            ar("overlap", overlap);
        }
    };
    static void validate(const Params&) {}
    static double stiffness(const Params& p) { return p.k; }
    static double reach(const Params&, double, double) { return 0.0; }
    static ContactResponse<State> evaluate(const Params& p, const State&,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        if (k.overlap <= 0.0) return r;
        r.normal_force = k.overlap > p.at ? nan : p.k * k.overlap;
        r.state.overlap = k.overlap;
        return r;
    }
    static double stored_energy(const Params& p, const State&, const ContactKinematics& k) {
        return k.overlap > 0.0 ? 0.5 * p.k * k.overlap * k.overlap : 0.0;
    }
};

/// A spring whose history field turns NaN once the overlap passes `at`; its force stays finite.
struct NaNState : NaNForce {
    struct State {
        double memory = 0.0;
        template <class Archive>
        void serialize(Archive& ar) {
            ar("memory", memory);
        }
    };
    static ContactResponse<State> evaluate(const Params& p, const State&,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        if (k.overlap <= 0.0) return r;
        r.normal_force = p.k * k.overlap;
        r.state.memory = k.overlap > p.at ? nan : k.overlap;
        return r;
    }
    static double stored_energy(const Params& p, const State&, const ContactKinematics& k) {
        return k.overlap > 0.0 ? 0.5 * p.k * k.overlap * k.overlap : 0.0;
    }
};

/// A bonded spring-dashpot f = k u + c du/dt (u the overlap, in tension too within `reach`).
/// c < 0 pumps energy in; `honest` books c (du/dt)^2 dt as dissipated (negative then: work in),
/// a dishonest law books nothing. `stiffness_reported` < 1 under-reports k to the engine, as a
/// law whose stiffness() forgot a path would: dt_crit comes out too long.
struct Dashpot {
    struct Params {
        double k = 1e4, c = 0.0, reach = 1e-3;
        bool honest = true;
        double stiffness_reported = 1.0;
    };
    struct State {
        template <class Archive>
        void serialize(Archive&) {}
    };
    static void validate(const Params&) {}
    static double stiffness(const Params& p) { return p.stiffness_reported * p.k; }
    static double reach(const Params& p, double, double) { return p.reach; }
    static ContactResponse<State> evaluate(const Params& p, const State&,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        r.normal_force = p.k * k.overlap + p.c * k.overlap_rate;
        if (p.honest) r.dissipated = p.c * k.overlap_rate * k.overlap_rate * k.dt;
        return r;
    }
    static double stored_energy(const Params& p, const State&, const ContactKinematics& k) {
        return 0.5 * p.k * k.overlap * k.overlap;
    }
};

/// A spring whose own update is stable only up to `limit` [s], whatever the masses.
struct Limited {
    struct Params {
        double k = 1e4;
        double limit = 1e-4;
    };
    struct State {};
    static void validate(const Params&) {}
    static double reach(const Params&, double, double) { return 0.0; }
    static double stiffness(const Params& p) { return p.k; }
    static double time_step_limit(const Params& p) { return p.limit; }
    static ContactResponse<State> evaluate(const Params& p, const State&,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        if (k.overlap > 0.0) r.normal_force = p.k * k.overlap;
        return r;
    }
};
static_assert(HasTimeStepLimit<Limited> && !HasTimeStepLimit<Linear>);
static_assert(keeps_energy_books<Linear> && keeps_energy_books<Burgers>);

/// Two discs of radius r = 0.01 m, the second at distance 2 r - overlap, moving at v towards it.
Assembly pair(double overlap, Vec2 v = {}) {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 0.01, .density = 2650.0});
    a.add_disc({.center = {0.02 - overlap, 0.0}, .radius = 0.01, .density = 2650.0, .velocity = v});
    return a;
}

Settings every_step(double dt) {
    return {.time_step = dt, .log = nullptr, .guard = {.interval = 1}};
}
} // namespace

TEST_CASE("a NaN force of a law stops the run naming the contact, its rule and the step") {
    // Disc 1 approaches at 0.1 m/s; the force turns NaN beyond 1e-4 m of overlap.
    using Laws = ByPhase<Rule<phase::quartz, phase::quartz, NaNForce>>;
    Simulation<Laws> sim(pair(-1e-4, {-0.1, 0.0}), {NaNForce::Params{}}, every_step(1e-5));
    const Stopped s = stopped([&] { sim.run(10000); });
    CAPTURE(s.what);
    // 1e-4 m of gap and 1e-4 m of overlap at 0.1 m/s (the spring slows it a little): step ~200.
    CHECK(s.step > 190);
    CHECK(s.step < 230);
    CHECK(sim.step_count() == std::size_t(s.step));
    CHECK(has(s.subject, "rule 0 (quartz-quartz, "));
    CHECK(has(s.subject, "NaNForce)")); // the law's type, as the compiler names it
    CHECK(has(s.subject, "between pebble 0 (body 0, quartz) and pebble 1 (body 1, quartz)"));
    CHECK(s.quantity == "force on pebble 0 x [N]");
    CHECK(std::isnan(s.value));
    CHECK(has(s.what, detail::concat("run stopped at step ", s.step, " (t = ")));
    CHECK(has(s.what, "force on pebble 0 x [N] = nan"));
}

TEST_CASE("a NaN in a contact's state stops the run naming the contact and the field") {
    using Laws = ByPhase<Rule<phase::quartz, phase::quartz, NaNState>>;
    Simulation<Laws> sim(pair(-1e-4, {-0.1, 0.0}), {NaNState::Params{}}, every_step(1e-5));
    const Stopped s = stopped([&] { sim.run(10000); });
    CAPTURE(s.what);
    CHECK(s.step > 190);
    CHECK(s.step < 230);
    CHECK(has(s.subject, "NaNState)"));
    CHECK(has(s.subject, "pebble 0 (body 0, quartz) and pebble 1 (body 1, quartz)"));
    CHECK(s.quantity == "state memory");
    // At the default interval the run stops too, at the first check after the NaN appeared.
    Simulation<Laws> coarse(pair(-1e-4, {-0.1, 0.0}), {NaNState::Params{}},
                            {.time_step = 1e-5, .log = nullptr});
    const Stopped c = stopped([&] { coarse.run(10000); });
    CHECK(c.step % 64 == 0);
    CHECK(c.step >= s.step);
    CHECK(c.step < s.step + 64);
    CHECK(c.quantity == "state memory");
}

TEST_CASE("energy growing without input stops the run, naming the step and the numbers") {
    // Two bonded discs 1e-4 m out of balance: they oscillate (meff = 0.416 kg, k = 1e4 N/m,
    // period 0.0405 s). A dashpot of c = -1 N s/m pumps energy in at the rate |c| / meff = 2.4 /s.
    const auto make = [](double c, bool honest, double reported, double dt) {
        using Laws = ByPhase<Rule<phase::quartz, phase::quartz, Dashpot>>;
        return Simulation<Laws>(
            pair(1e-4), {Dashpot::Params{.c = c, .honest = honest, .stiffness_reported = reported}},
            every_step(dt));
    };
    SUBCASE("a law that makes energy and does not book it") {
        auto sim = make(-1.0, false, 1.0, 1e-4);
        const Stopped s = stopped([&] { sim.run(100000); });
        CAPTURE(s.what);
        CHECK(has(s.subject, "energy since step 1"));
        CHECK(s.quantity == "energy beyond what came in [J]");
        // E(t) = E0 exp(2.4 t) passes 2 E0 at t = 0.29 s = 2900 steps (it gains while it moves,
        // so it goes by steps).
        CHECK(s.step > 2600);
        CHECK(s.step < 3300);
        CHECK(s.value > 0.5 * 1e4 * 1e-8); // above E0 [J]
        CHECK(has(s.what, "more than energy_tolerance 1 of the turnover"));
        CHECK(has(s.what, "Energy grows without input"));
    }
    SUBCASE("the same law booking its work as negative dissipation runs on") {
        auto sim = make(-1.0, true, 1.0, 1e-4);
        CHECK(stopped([&] { sim.run(5000); }).step == -1);
        CHECK(sim.run_guard().energy_checks() > 4000);
        CHECK(sim.run_guard().largest_energy_ratio() < 1e-3);
    }
    SUBCASE("a time step above the true critical one (the law under-reports its stiffness)") {
        // stiffness() says k / 10: dt_crit = sqrt(I / (k_reported r^2)) = sqrt(m / 2 k_reported)
        // = 0.0204 s, the true leapfrog limit on the pair is 2 sqrt(meff / k) = 0.0129 s; dt =
        // 0.015 s passes the engine's refusal and blows up (energy x 10 per step).
        auto sim = make(0.0, true, 0.1, 0.015);
        const Stopped s = stopped([&] { sim.run(100000); });
        CAPTURE(s.what);
        CHECK(s.quantity == "energy beyond what came in [J]");
        CHECK(s.step > 0);
        CHECK(s.step < 200);
        CHECK(has(s.what, "an unstable time step (dt/dt_crit = "));
    }
}

TEST_CASE("masses lowered behind the engine's back stop the run at the next check") {
    // A disc held between two walls (2 k = 2e6 N/m, dt/dt_crit = 0.22); its mass written through
    // assembly() to 1e-4 of itself puts dt at 22 critical steps without a rebuild to see it.
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 0.01, .density = 2650.0});
    a.add_wall({.a = {-0.0099, 1.0}, .b = {-0.0099, -1.0}});
    a.add_wall({.a = {0.0099, -1.0}, .b = {0.0099, 1.0}});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e6}}, every_step(1e-4));
    const double dt_crit = sim.critical_time_step();
    sim.run(100);
    Assembly& m = sim.assembly();
    m.body_mass[0] *= 1e-4;
    m.body_inv_mass[0] *= 1e4;
    m.body_inertia[0] *= 1e-4;
    m.body_inv_inertia[0] *= 1e4;
    sim.run_guard().restart_books(); // does not hide the change from the time-step check
    const Stopped s = stopped([&] {
        for (int k = 0; k < 1000; ++k) sim.step();
    });
    CAPTURE(s.what);
    CHECK(s.step == 101); // the next check
    CHECK(s.subject == "body 0");
    CHECK(s.quantity == "time step / the body's critical time step");
    CHECK(s.value == rel_approx(1e-4 / (0.01 * dt_crit)).epsilon(1e-9));
    // Through the Simulation the same change is refused at once.
    Simulation<Linear> other(a, {Linear::Params{.normal_stiffness = 1e6}},
                             {.time_step = 1e-4, .log = nullptr});
    CHECK(
        has(error_of([&] { other.scale_body_masses({1e-4}); }), "is above the critical time step"));
}

TEST_CASE("a body through a wall stops the run naming the body, its position and the bounds") {
    // A disc 2 mm from the right wall of a closed box at 10 m/s crosses it in one step of 1 ms.
    const auto run = [](double speed, std::size_t steps) {
        Assembly a;
        a.add_box_walls({0.0, 0.0}, {0.1, 0.1});
        a.add_disc({.center = {0.05, 0.05}, .radius = 1e-3, .density = 2650.0});
        a.add_disc(
            {.center = {0.098, 0.05}, .radius = 1e-3, .density = 2650.0, .velocity = {speed, 0.0}});
        Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e3}}, every_step(1e-3));
        return stopped([&] { sim.run(steps); });
    };
    const Stopped s = run(10.0, 10);
    CAPTURE(s.what);
    CHECK(s.step == 1);
    CHECK(s.subject == "body 1");
    CHECK(s.quantity == "position x [m]");
    CHECK(s.value == rel_approx(0.108).epsilon(1e-12));
    CHECK(has(s.what, "it left the domain: at (0.108, 0.05) m it lies 0.008 m beyond the closed "
                      "walls' bounding box [0, 0.1] m in x, more than its extent 0.001 m"));
    // At 0.1 m/s it bounces off the wall instead.
    CHECK(run(0.1, 2000).step == -1);
}

TEST_CASE("open boxes bound bodies only where the domain says so") {
    // Two walls of a box (a floor and one side) do not enclose: a disc flying off is free.
    const auto run = [](bool bounded) {
        Assembly a;
        a.add_wall({.a = {0.0, 0.0}, .b = {0.1, 0.0}});
        a.add_wall({.a = {0.1, 0.0}, .b = {0.1, 0.1}});
        if (bounded) {
            a.domain.lower = {-1.0, -1.0};
            a.domain.upper = {1.0, 1.0};
        }
        a.add_disc(
            {.center = {0.05, 0.05}, .radius = 1e-3, .density = 2650.0, .velocity = {-10.0, 0.0}});
        Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e3}}, every_step(1e-3));
        return stopped([&] { sim.run(200); });
    };
    CHECK(run(false).step == -1);
    // A closed obstacle (a box below the disc) encloses nothing: the disc falls past it freely.
    {
        Assembly a;
        a.add_box_walls({0.0, -0.1}, {0.02, -0.08});
        a.add_disc({.center = {0.05, 0.05}, .radius = 1e-3, .density = 2650.0});
        Simulation<Linear> sim(
            a, {Linear::Params{.normal_stiffness = 1e3}},
            {.time_step = 1e-3, .gravity = {0.0, -9.81}, .log = nullptr, .guard = {.interval = 1}});
        CHECK(stopped([&] { sim.run(500); }).step == -1);
        CHECK(sim.assembly().body_position[0].y < -1.0);
    }
    const Stopped s = run(true);
    CAPTURE(s.what);
    CHECK(s.step == 106); // x = 0.05 - 0.01 n < -1.001
    CHECK(has(s.what, "beyond the domain bounds [-1, 1] m in x"));
}

TEST_CASE("a law's own step limit holds between kinematic bodies, and when parameters change") {
    using Laws = ByPhase<Rule<phase::quartz, phase::quartz, Limited>>;
    const auto kinematic_pair = [] {
        Assembly a = pair(1e-4);
        a.make_kinematic(0);
        a.make_kinematic(1);
        a.body_velocity[1] = {-1e-3, 0.0};
        return a;
    };
    // No dynamic body: no critical step from masses (infinite), only the law's.
    const std::string refused = error_of([&] {
        Simulation<Laws> sim(kinematic_pair(), {Limited::Params{.limit = 1e-4}},
                             {.time_step = 2e-4, .log = nullptr});
    });
    CAPTURE(refused);
    CHECK(has(refused, "time_step 0.0002 s is above the step limit of rule 0 (quartz-quartz, "));
    CHECK(has(refused, "Limited): the law's own update is stable up to 0.0001 s"));
    Simulation<Laws> sim(kinematic_pair(), {Limited::Params{.limit = 1e-4}},
                         {.time_step = 5e-5, .log = nullptr});
    sim.run(100);
    sim.params<0>().limit = 1e-5; // changed within a run
    const Stopped s = stopped([&] {
        for (int k = 0; k < 200; ++k) sim.step();
    });
    CAPTURE(s.what);
    CHECK(s.step == 128);
    CHECK(has(s.subject, "rule 0 (quartz-quartz, "));
    CHECK(has(s.subject, "Limited)"));
    CHECK(s.quantity == "time step / law's step limit");
    CHECK(s.value == rel_approx(5.0).epsilon(1e-12));
    // A law no pair of the present phases reaches does not limit the step.
    using Two = ByPhase<Rule<phase::quartz, phase::quartz, Linear>,
                        Rule<phase::bitumen, phase::any, Limited>>;
    CHECK(error_of([&] {
              Simulation<Two> q(
                  pair(0.0),
                  {Linear::Params{.normal_stiffness = 1e4}, Limited::Params{.limit = 1e-9}},
                  {.time_step = 1e-5, .log = nullptr});
          }).empty());
}

TEST_CASE("a contact with a kinematic body counts in the dynamic body's critical step") {
    // Disc 0 kinematic, disc 1 dynamic (m = 0.8325 kg) touching it: k = 1e6 N/m gives
    // dt_crit = sqrt(m / k) = 9.12e-4 s... through the contact, rotation: sqrt(I / (k r^2)) =
    // sqrt(m / (2 k)) = 6.45e-4 s.
    Assembly a = pair(1e-5);
    a.make_kinematic(0);
    const Linear::Params p{.normal_stiffness = 1e6, .tangential_stiffness = 1e6};
    Simulation<Linear> probe(a, {p}, {.time_step = 1e-9, .log = nullptr});
    CHECK(probe.critical_time_step() == rel_approx(6.4517e-4).epsilon(1e-4));
    CHECK(has(error_of([&] { Simulation<Linear> s(a, {p}, {.time_step = 7e-4, .log = nullptr}); }),
              "is above the critical time step"));
}

TEST_CASE("legitimate runs keep their energy books and never trip the guard") {
    SUBCASE("300 discs settle in a box under gravity with local damping (leapfrog)") {
        Assembly a;
        a.add_box_walls({0.0, 0.0}, {0.06, 0.2});
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 15; ++i)
                a.add_disc({.center = {(i + 0.5) * 0.004, (j + 0.5) * 0.004 + 0.01},
                            .radius = 1.2e-3 + 0.6e-3 * u(rng),
                            .density = 2650.0,
                            .velocity = {0.05 * (u(rng) - 0.5), 0.0}});
        const Linear::Params p{.normal_stiffness = 1e5,
                               .tangential_stiffness = 5e4,
                               .friction = 0.5,
                               .normal_damping_ratio = 0.2};
        Simulation<Linear, Leapfrog, PrescribedWalls, LocalDamping> sim(
            a, {p},
            {.time_step = 2e-5, .gravity = {0.0, -9.81}, .log = nullptr, .guard = {.interval = 1}},
            {}, {}, LocalDamping{0.3});
        CHECK(stopped([&] { sim.run(20000); }).step == -1);
        MESSAGE("settling: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().energy_checks() > 19000);
        CHECK(sim.run_guard().largest_energy_ratio() < 0.01);
    }
    SUBCASE("a disc bouncing without loss on another under gravity (leapfrog)") {
        // The books open at the first step, when the pair holds no energy; at the top of each
        // bounce the net work of gravity since then is back near 0. The turnover counts that
        // work both ways (it was once the net, nearly 0 there, against which the leapfrog's
        // whole-step energy swing tripped the check at 9.5 x its tolerance).
        Assembly a;
        const double r = 1e-3;
        a.add_box_walls({-0.01, 0.0}, {0.01, 0.02});
        a.add_disc({.center = {0.0, r}, .radius = r, .density = 400.0});
        a.add_disc({.center = {0.0, 3.0 * r + 2e-3}, .radius = r, .density = 400.0});
        const Linear::Params p{.normal_stiffness = 1e3};
        Simulation<Linear> probe(a, {p}, {.time_step = 1e-9, .log = nullptr});
        Simulation<Linear> sim(a, {p},
                               {.time_step = 0.3 * probe.critical_time_step(),
                                .gravity = {0.0, -9.81},
                                .log = nullptr,
                                .guard = {.interval = 1}});
        CHECK(stopped([&] { sim.run(std::size_t(0.4 / sim.time_step())); }).step == -1);
        MESSAGE("bounce: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.01);
    }
    SUBCASE("400 discs collide in a periodic box without damping (velocity Verlet)") {
        Assembly a;
        a.domain = Domain::periodic({0.0, 0.0}, {0.1, 0.1});
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int i = 0; i < 20; ++i)
            for (int j = 0; j < 20; ++j)
                a.add_disc({.center = {(i + 0.5) * 0.005, (j + 0.5) * 0.005},
                            .radius = 1.5e-3 + 0.8e-3 * u(rng),
                            .density = 2650.0,
                            .velocity = {0.5 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5)}});
        Simulation<Linear, VelocityVerlet> sim(a, {Linear::Params{.normal_stiffness = 1e5}},
                                               every_step(2e-5));
        CHECK(stopped([&] { sim.run(10000); }).step == -1);
        MESSAGE("periodic gas: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.01);
    }
    SUBCASE("an undamped bonded pair at 0.95 of the critical step (leapfrog's energy swing)") {
        // Leapfrog conserves m v(n-1/2) v(n+1/2) / 2 + k u^2 / 2, so the energy at whole steps
        // swings above it by up to (omega dt)^2 / 4 of the pair's energy: omega = sqrt(2 k / m),
        // and the engine's critical step of a disc, sqrt(m / 2 k) (its rotation), makes omega dt
        // = 0.95 here, a swing of at most 0.226.
        using Laws = ByPhase<Rule<phase::quartz, phase::quartz, Dashpot>>;
        Simulation<Laws> probe(pair(1e-4), {Dashpot::Params{}},
                               {.time_step = 1e-9, .log = nullptr});
        Simulation<Laws> sim(pair(1e-4), {Dashpot::Params{}},
                             every_step(0.95 * probe.critical_time_step()));
        CHECK(stopped([&] { sim.run(20000); }).step == -1);
        MESSAGE("bonded pair at 0.95 dt_crit: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.226);
        CHECK(sim.run_guard().largest_energy_ratio() > 0.02); // the swing is there
    }
    SUBCASE("a kinematic disc pushes a damped row of discs (its work booked)") {
        Assembly a;
        for (int k = 0; k < 6; ++k)
            a.add_disc({.center = {0.0201 * k, 0.0}, .radius = 0.01, .density = 2650.0});
        a.make_kinematic(0);
        a.body_velocity[0] = {0.05, 0.0};
        const Linear::Params p{.normal_stiffness = 1e5, .normal_damping_ratio = 0.3};
        Simulation<Linear> sim(a, {p}, every_step(1e-4));
        CHECK(stopped([&] { sim.run(4000); }).step == -1);
        MESSAGE("kinematic push: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 1e-3);
    }
    SUBCASE("a wall at constant speed meets a damped row at rest (nothing stored before)") {
        // A damped contact's first step books c v^2 dt of dissipation, of which the bodies feel
        // about half (the dashpot lags by half a step): had the books credited dissipation, a
        // third of the then small turnover would have read as energy from nowhere.
        Assembly a;
        for (int k = 0; k < 6; ++k)
            a.add_disc({.center = {0.0201 * k, 0.0}, .radius = 0.01, .density = 2650.0});
        a.add_wall({.a = {-0.0102, 1.0}, .b = {-0.0102, -1.0}, .velocity = {0.05, 0.0}});
        const Linear::Params p{.normal_stiffness = 1e5, .normal_damping_ratio = 0.9};
        Simulation<Linear> sim(a, {p}, every_step(1e-4));
        CHECK(stopped([&] { sim.run(4000); }).step == -1);
        MESSAGE("wall into a damped row: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 1e-3);
    }
    SUBCASE("damped head-on collisions near the critical step") {
        Assembly a;
        for (int k = 0; k < 4; ++k)
            a.add_disc({.center = {0.03 * k, 0.0},
                        .radius = 0.01,
                        .density = 2650.0,
                        .velocity = {k % 2 ? -0.3 : 0.3, 0.0}});
        const Linear::Params p{.normal_stiffness = 1e5, .normal_damping_ratio = 0.9};
        // The probe's step counts one undamped contact per disc; a damped one (ratio 0.9)
        // shortens it by sqrt(1 + 0.81) - 0.9 = 0.445: in contact dt is 0.9 of critical.
        Simulation<Linear> probe(a, {p}, {.time_step = 1e-9, .log = nullptr});
        Simulation<Linear> sim(a, {p}, every_step(0.4 * probe.critical_time_step()));
        double closest = 0.0; // the largest dt / dt_crit of the run
        CHECK(stopped([&] {
                  sim.run(4000, [&](const auto& s) {
                      closest = std::max(closest, s.time_step() / s.critical_time_step());
                  });
              }).step == -1);
        CHECK(closest > 0.85);
        MESSAGE("damped collisions at 0.9 dt_crit: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 1e-3);
    }
    SUBCASE("a block slides down an incline (friction, tangential dashpot: slip booked)") {
        // The rotation held (inverse inertia 0), a disc slides at g (sin - mu cos): the slider
        // carries the spring's force, so the books close (with the limit, the dashpot's share
        // was booked twice and the run tripped at step 448).
        const double r = 0.01, g = 9.81, th = 30.0 * std::numbers::pi / 180.0;
        Assembly a;
        const double m = 2650.0 * std::numbers::pi * r * r;
        a.add_disc(
            {.center = {0.0, r - m * g * std::cos(th) / 1e6}, .radius = r, .density = 2650.0});
        a.body_inv_inertia[0] = 0.0;
        a.add_wall({.a = {-10.0, 0.0}, .b = {10.0, 0.0}});
        const Linear::Params p{.normal_stiffness = 1e6,
                               .tangential_stiffness = 5e5,
                               .friction = 0.3,
                               .normal_damping_ratio = 0.5,
                               .tangential_damping_ratio = 0.5};
        Simulation<Linear> sim(a, {p},
                               {.time_step = 1e-5,
                                .gravity = {g * std::sin(th), -g * std::cos(th)},
                                .log = nullptr,
                                .guard = {.interval = 1}});
        const auto energy = [&] {
            return sim.assembly().kinetic_energy() + sim.stored_energy() +
                   sim.energy_ledger().contact_dissipation + sim.gravitational_potential();
        };
        sim.run(1);
        const double e0 = energy(), x0 = sim.assembly().body_position[0].x;
        CHECK(stopped([&] { sim.run(40000); }).step == -1);
        MESSAGE("sliding block: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.01);
        // The ledger closes: kinetic + potential + stored + dissipated stays what it was.
        const double gravity_work = m * g * std::sin(th) * (sim.assembly().body_position[0].x - x0);
        MESSAGE("sliding block: energy balance ", (energy() - e0) / gravity_work,
                " of gravity's work");
        CHECK(std::fabs(energy() - e0) < 1e-4 * gravity_work);
    }
    SUBCASE("damped platens consolidate a packing to rest (local damping 0.7)") {
        // Near rest the velocities can flip every step under heavy local damping; the contacts'
        // dashpots then book dissipation the bodies do not see (cookbook_biaxial's consolidation
        // booked three times its walls' work), which is why the books credit none.
        std::vector<double> sizes;
        for (int g = 0; g < 200; ++g) sizes.push_back(1.6e-3 + 0.8e-3 * ((g * 37) % 200) / 200.0);
        const Linear::Params grains{
            .normal_stiffness = 1e7, .tangential_stiffness = 5e6, .normal_damping_ratio = 0.3};
        const Linear::Params walls{.normal_stiffness = 1e7, .normal_damping_ratio = 0.3};
        const PlatenSettings platens{.damping = 0.7, .contact_stiffness = 1e7, .max_velocity = 0.2};
        Simulation<ByPhase<Rule<phase::quartz, phase::quartz, Linear>,
                           Rule<phase::any, phase::wall, Linear>>,
                   Leapfrog, StressPlatens, LocalDamping>
            sim(pack_grains(sizes, nullptr, {.porosity = 0.2, .aspect = 2.0, .seed = 5}).assembly,
                {grains, walls}, every_step(3e-6), {}, isotropic_platens(1e4, platens),
                LocalDamping{0.7});
        CHECK(stopped([&] { sim.run(40000); }).step == -1);
        MESSAGE("platen consolidation: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.1);
    }
    SUBCASE("a servo wall compresses Burgers discs (wall work, viscous dissipation)") {
        Assembly a;
        const double r = 1e-3;
        for (int i = 0; i < 10; ++i)
            for (int j = 0; j < 10; ++j)
                a.add_disc({.center = {(2 * i + 1) * r, (2 * j + 1) * r},
                            .radius = r,
                            .density = 1000.0,
                            .phase = phase::bitumen});
        a.add_box_walls({0.0, 0.0}, {0.02, 0.02});
        const BurgersElement e{1e5, 1e2, 1e5, 1e1};
        using Laws = ByPhase<Rule<phase::bitumen, phase::bitumen, Burgers>,
                             Rule<phase::bitumen, phase::wall, Linear>>;
        Simulation<Laws, Leapfrog, Servo> sim(
            a,
            {Burgers::Params{.normal = e, .shear = e, .friction = 0.5},
             Linear::Params{.normal_stiffness = 1e5}},
            every_step(1e-5), {}, Servo({.target_stress = 1e4, .max_velocity = 0.05}));
        CHECK(stopped([&] { sim.run(20000); }).step == -1);
        MESSAGE("servo on Burgers discs: largest share of energy beyond what came in ",
                sim.run_guard().largest_energy_ratio());
        CHECK(sim.run_guard().largest_energy_ratio() < 0.01);
    }
}

TEST_CASE("the guard's settings are checked and 0 switches the checks off") {
    CHECK(has(error_of([&] {
                  Simulation<Linear> s(
                      pair(0.0), {Linear::Params{.normal_stiffness = 1e4}},
                      {.time_step = 1e-5, .log = nullptr, .guard = {.energy_tolerance = 0.0}});
              }),
              "run guard energy_tolerance must be > 0 (infinity: no energy check), got 0"));
    CHECK(has(error_of([&] {
                  Simulation<Linear> s(
                      pair(0.0), {Linear::Params{.normal_stiffness = 1e4}},
                      {.time_step = 1e-5, .log = nullptr, .guard = {.escape_margin = -1.0}});
              }),
              "run guard escape_margin [m] must be >= 0"));
    using Laws = ByPhase<Rule<phase::quartz, phase::quartz, NaNState>>;
    Simulation<Laws> off(pair(-1e-4, {-0.1, 0.0}), {NaNState::Params{}},
                         {.time_step = 1e-5, .log = nullptr, .guard = {.interval = 0}});
    CHECK(stopped([&] { off.run(1000); }).step == -1);
}
