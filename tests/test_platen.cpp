// Stress-controlled walls with mass (boundary/platen.hpp): the static equilibrium of a platen on
// one linear contact, its undamped oscillation at sqrt(K / m_p), isotropic consolidation of a
// linear and of a Burgers sample, haversine tracking and the refusal of bad settings.
#include <doctest/doctest.h>

#include "approx.hpp"
#include "loose_sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
using doctest::Contains;

namespace {

constexpr double sigma0 = 1e5; // [Pa] (the consolidation stress of docs/parameters.md, ASSUMED)
constexpr double r_max = 1e-3; // [m]
constexpr double rho = 2650.0; // quartz [kg/m^3]

using test_samples::check_consolidated;
using test_samples::ConsolidationOutcome;
using test_samples::creeping_quartz_pairs;
using test_samples::loose_sample;

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;

// One kinematic disc of radius r at the origin under a horizontal platen (normal -y) whose
// underside is at height y: overlap r - y.
Assembly disc_under_platen(double r, double y, double width, double thickness = 1.0) {
    Assembly a;
    a.thickness = thickness; // before the disc: its mass is computed when it is added
    const auto b = a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = rho});
    a.make_kinematic(b);
    a.add_wall({.a = {0.5 * width, y}, .b = {-0.5 * width, y}});
    return a;
}

template <class Sim>
void check_box_closed(const Sim& sim) {
    const auto& w = sim.assembly().walls;
    const BoxGeometry g = box_geometry(w);
    CHECK(std::min(w[0].a.x, w[0].b.x) == g.x_left);
    CHECK(std::max(w[0].a.x, w[0].b.x) == g.x_right);
    CHECK(std::min(w[1].a.y, w[1].b.y) == g.y_bottom);
    CHECK(std::max(w[1].a.y, w[1].b.y) == g.y_top);
}

} // namespace

TEST_CASE("a damped platen on one linear contact settles at F = sigma L t") {
    // Static equilibrium: k delta = sigma L t, so delta = sigma L t / k; the wall's force is the
    // contact force. L = 2 mm, t = 0.5 m: F = 100 N, delta = 1e-5 m = 0.01 r.
    const double r = 1e-3, L = 2e-3, k = 1e7, dt = 1e-7;
    Assembly a = disc_under_platen(r, r, L, 0.5);
    Simulation<Linear, Leapfrog, StressPlatens> sim(
        a, {Linear::Params{.normal_stiffness = k}}, {.time_step = dt, .log = nullptr}, {},
        StressPlatens(
            sigma0,
            {.damping = 0.7, .contact_stiffness = k, .walls = {0}, .keep_box_closed = false}));
    sim.run(3000);
    const Wall& w = sim.assembly().walls[0];
    const double F = sigma0 * L * a.thickness;
    CHECK(w.normal() == Vec2{0.0, -1.0});
    CHECK(-dot(w.force, w.normal()) == rel_approx(F).epsilon(1e-6));
    CHECK(w.normal_stress(a.thickness) == rel_approx(sigma0).epsilon(1e-6));
    CHECK(r - w.a.y == rel_approx(F / k).epsilon(1e-6));
    // Automatic mass: (2 dt)^2 K_c with one contact.
    CHECK(sim.boundary().mass(0) == rel_approx(4.0 * dt * dt * k).epsilon(1e-12));
}

TEST_CASE("an undamped platen on a spring oscillates at omega = sqrt(K / m_p)") {
    // Released at half the equilibrium overlap, it swings between delta/2 and 3 delta/2 (always
    // in contact) about delta = F / k. Leapfrog's discrete frequency differs from omega by
    // (omega dt)^2 / 24 = 4e-5 at omega dt = 0.03.
    const double r = 1e-3, L = 2e-3, k = 1e7, m = 1e-3, dt = 3e-7;
    const double F = sigma0 * L, delta = F / k, omega = std::sqrt(k / m);
    Simulation<Linear, Leapfrog, StressPlatens> sim(
        disc_under_platen(r, r - 0.5 * delta, L), {Linear::Params{.normal_stiffness = k}},
        {.time_step = dt, .log = nullptr}, {},
        StressPlatens(sigma0, {.mass = m, .walls = {0}, .keep_box_closed = false}));
    std::vector<double> up; // times the platen crosses the equilibrium moving down
    double prev = -0.5 * delta, min_x = 1.0, max_x = -1.0;
    const double y_eq = r - delta;
    sim.run(std::size_t(12.0 * 2.0 * std::numbers::pi / omega / dt), [&](const auto& s) {
        const double x = y_eq - s.assembly().walls[0].a.y; // > 0: deeper than equilibrium
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
        if (prev < 0.0 && x >= 0.0) up.push_back(s.time() - dt * x / (x - prev));
        prev = x;
    });
    REQUIRE(up.size() >= 10);
    const double period = (up.back() - up.front()) / double(up.size() - 1);
    MESSAGE("platen period ", period, " s, 2 pi / omega ", 2.0 * std::numbers::pi / omega,
            " s, swing ", min_x / delta, " .. ", max_x / delta, " delta");
    CHECK(period == rel_approx(2.0 * std::numbers::pi / omega).epsilon(0.005));
    CHECK(max_x == rel_approx(0.5 * delta).epsilon(0.01));
    CHECK(min_x == rel_approx(-0.5 * delta).epsilon(0.01));
}

TEST_CASE("a fixed-mass platen above its critical step 2 sqrt(m_p / K_c) stops the run") {
    // One degree of freedom (the disc is kinematic): leapfrog is stable for omega dt < 2. Just
    // below, a platen released 1 % off its equilibrium swings boundedly, by the discrete
    // oscillator's amplitude 1 / sqrt(1 - (omega dt / 2)^2) = 7.09 x that offset (which also
    // shows the first step waits for the first force evaluation: a kick with the load
    // unopposed would throw it off by (omega dt)^2 = 3.9 equilibrium overlaps); just above,
    // the run stops at its first step with contacts, naming the platen, before a value grows.
    const double r = 1e-3, L = 2e-3, k = 1e7, dt = 1e-6;
    const double F = sigma0 * L, delta = F / k;
    const auto run = [&](double omega_dt, std::size_t steps) {
        const double m = k * dt * dt / (omega_dt * omega_dt);
        Simulation<Linear, Leapfrog, StressPlatens> sim(
            disc_under_platen(r, r - 0.99 * delta, L), {Linear::Params{.normal_stiffness = k}},
            {.time_step = dt, .log = nullptr}, {},
            StressPlatens(sigma0, {.mass = m, .walls = {0}, .keep_box_closed = false}));
        double swing = 0.0;
        sim.run(steps, [&](const auto& s) {
            swing = std::max(swing, std::fabs(r - delta - s.assembly().walls[0].a.y));
        });
        return swing;
    };
    CHECK(run(1.98, 5000) == rel_approx(0.01 * delta / std::sqrt(1.0 - 0.99 * 0.99)).epsilon(0.01));
    try {
        run(2.02, 5000);
        FAIL("a platen above its critical step ran on");
    } catch (const run_stopped_error& e) {
        CHECK(e.step() == 1);
        CHECK(e.subject() == "platen on wall 0");
        CHECK(e.quantity() == "dt^2 K_c / m_p");
        CHECK(e.value() == rel_approx(2.02 * 2.02).epsilon(1e-12));
        CHECK(std::string(e.what()).find("above its critical step 2 sqrt(m_p / K_c)") !=
              std::string::npos);
    }
}

TEST_CASE("platens consolidate a linear sample to the target (0.5 %), no overshoot > 5 %") {
    const double dt = 5e-6; // as test_servo.cpp
    const Linear::Params quartz{.normal_stiffness = 1e7,
                                .tangential_stiffness = 5e6,
                                .friction = 0.5,
                                .normal_damping_ratio = 0.3};
    const Linear::Params wall{.normal_stiffness = 1e7, .normal_damping_ratio = 0.3};
    Simulation<Laws, Leapfrog, StressPlatens, LocalDamping> sim(
        loose_sample(18, 17, 7), {quartz, wall}, {.time_step = dt, .log = nullptr}, {},
        isotropic_platens(sigma0, {.damping = 0.7, .contact_stiffness = 1e7, .max_velocity = 0.2}),
        LocalDamping{0.7});
    const ConsolidationOutcome o = test_samples::consolidate(sim, sigma0, 60000);
    MESSAGE("linear: ", o.steps, " steps, max wall stress ", o.max_wall_stress / sigma0,
            " sigma0, walls ", o.final_stress.bottom, " ", o.final_stress.right, " ",
            o.final_stress.top, " ", o.final_stress.left, ", contact xx ", o.contact.xx, " yy ",
            o.contact.yy, ", platen mass ", sim.boundary().mass(0), " kg");
    check_consolidated(o, sigma0, false);
    check_box_closed(sim);
    // Test_servo.cpp's servo needs about 10 000 steps for this sample.
    CHECK(o.steps < 10000);
}

TEST_CASE("platens consolidate a soft Burgers sample behind stiff wall contacts") {
    // The oil-sand situation: wall contacts 1e9 N/m, 100x the sample's Maxwell spring (1e7 N/m),
    // flow time C_m / K_m = 0.1 s, retardation 1 ms. The servo moves alpha dF / K_c per step
    // where dF / K_sample is needed (~200 steps per 1 % of the error here); the platen's period
    // is 2 pi sqrt(K_c / K_sample) steps.
    using BurgersLaws =
        ByPhase<Rule<phase::quartz, phase::quartz, Burgers>, Rule<phase::any, phase::wall, Linear>>;
    const Burgers::Params b = creeping_quartz_pairs();
    const double k_wall = 1e9, dt = 5e-7; // 0.2 sqrt(m / k_wall) for the lightest disc
    const Linear::Params wall{.normal_stiffness = k_wall, .normal_damping_ratio = 0.3};
    Simulation<BurgersLaws, Leapfrog, StressPlatens, LocalDamping> sim(
        loose_sample(18, 17, 5), {b, wall}, {.time_step = dt, .log = nullptr}, {},
        isotropic_platens(sigma0,
                          {.damping = 0.7, .contact_stiffness = k_wall, .max_velocity = 0.2}),
        LocalDamping{0.7});
    const ConsolidationOutcome o = test_samples::consolidate(sim, sigma0, 60000);
    MESSAGE("Burgers: ", o.steps, " steps (", o.steps * dt, " s), max wall stress ",
            o.max_wall_stress / sigma0, " sigma0, walls ", o.final_stress.bottom, " ",
            o.final_stress.right, " ", o.final_stress.top, " ", o.final_stress.left,
            ", contact xx ", o.contact.xx, " yy ", o.contact.yy, ", platen mass ",
            sim.boundary().mass(0), " kg");
    check_consolidated(o, sigma0, false);
    check_box_closed(sim);
}

TEST_CASE("a haversine platen tracks sigma_c + sigma_0 (1 - cos 2 pi f (t - t0)) / 2") {
    const HaversineStress h{
        .seating_stress = 5e3, .amplitude = 5e4, .frequency = 20.0, .start_time = 0.01};
    CHECK(h(0.0) == 5e3);
    CHECK(h(0.01 + 0.025) == rel_approx(5.5e4).epsilon(1e-14));
    CHECK(h(0.01 + 0.0125) == rel_approx(3e4).epsilon(1e-12));

    const double dt = 5e-6;
    const Linear::Params quartz{.normal_stiffness = 1e7,
                                .tangential_stiffness = 5e6,
                                .friction = 0.5,
                                .normal_damping_ratio = 0.1};
    const Linear::Params wall{.normal_stiffness = 1e7, .normal_damping_ratio = 0.1};
    Simulation<Laws, Leapfrog, StressPlatens, LocalDamping> prep(
        loose_sample(18, 17, 11), {quartz, wall}, {.time_step = dt, .log = nullptr}, {},
        isotropic_platens(sigma0, {.damping = 0.7, .contact_stiffness = 1e7, .max_velocity = 0.2}),
        LocalDamping{0.7});
    REQUIRE(test_samples::consolidate(prep, sigma0, 60000).stopped);

    // The test stage: the top platen under the haversine, no platen damping, no body damping.
    HaversineStress pulse = h;
    pulse.seating_stress = sigma0;
    pulse.start_time = prep.time();
    const SampleData stage = capture(prep);
    Simulation<Laws, Leapfrog, StressPlatens> sim(
        stage.assembly, {quartz, wall}, stage.settings, {},
        haversine_platens(pulse, {.mass = prep.boundary().mass(2)}));
    restore(sim, stage);
    const auto& walls = sim.assembly().walls;
    const Vec2 bottom0 = walls[0].a, right0 = walls[1].a, left0 = walls[3].a;
    double worst = 0.0, peak = 0.0;
    const std::size_t per_cycle = std::size_t(std::lround(1.0 / (pulse.frequency * dt)));
    sim.run(2 * per_cycle, [&](const auto& s) {
        const double got = s.assembly().walls[2].normal_stress(1.0);
        worst = std::max(worst, std::fabs(got - s.boundary().stress(s.time())));
        peak = std::max(peak, got);
    });
    MESSAGE("haversine platen: worst tracking error ", worst / pulse.amplitude,
            " of the amplitude, peak ", peak, " Pa, platen mass ", sim.boundary().mass(0), " kg");
    CHECK(worst <= 0.02 * pulse.amplitude);
    CHECK(peak == rel_approx(sigma0 + pulse.amplitude).epsilon(0.02));
    CHECK(walls[0].a == bottom0);
    CHECK(walls[1].a.x == right0.x);
    CHECK(walls[3].a.x == left0.x);
    CHECK(std::max(walls[1].a.y, walls[1].b.y) == walls[2].a.y);
}

TEST_CASE("bad platen settings are refused with named errors") {
    CHECK_THROWS_WITH_AS(StressPlatens(sigma0, {.mass = -1.0}), Contains("platen mass"),
                         input_error);
    CHECK_THROWS_WITH_AS(StressPlatens(sigma0, {.mass = 1.0, .damping = 1.0}),
                         Contains("platen damping alpha must be in [0, 1), got 1"), input_error);
    CHECK_THROWS_WITH_AS(StressPlatens(sigma0, {.mass = 1.0, .damping = -0.1}),
                         Contains("platen damping"), input_error);
    CHECK_THROWS_WITH_AS(StressPlatens(sigma0, {.mass = 0.0}),
                         Contains("contact_stiffness [N/m] must be > 0 for the automatic mass"),
                         input_error);
    CHECK_THROWS_WITH_AS(StressPlatens(0.0, {.mass = 1.0}), Contains("platen stress [Pa]"),
                         input_error);
    CHECK_THROWS_WITH_AS(StressPlatens(sigma0, {.mass = 1.0, .walls = {}}),
                         Contains("at least one wall"), input_error);
    CHECK_THROWS_WITH_AS(haversine_platens({.amplitude = 0.0, .frequency = 10.0}, {.mass = 1.0}),
                         Contains("haversine amplitude"), input_error);
    CHECK_THROWS_WITH_AS(haversine_platens({.amplitude = -1.0, .frequency = 10.0}, {.mass = 1.0}),
                         Contains("haversine amplitude"), input_error);
    CHECK_THROWS_WITH_AS(haversine_platens({.amplitude = 1e4, .frequency = 0.0}, {.mass = 1.0}),
                         Contains("haversine frequency"), input_error);
    CHECK_THROWS_WITH_AS(haversine_platens({.amplitude = 1e4, .frequency = -5.0}, {.mass = 1.0}),
                         Contains("haversine frequency"), input_error);
    std::vector<Wall> walls{{.a = {0, 0}, .b = {1, 0}}, {.a = {1, 0}, .b = {1, 1}}};
    StressPlatens p(sigma0, {.mass = 1.0, .walls = {0, 3}, .keep_box_closed = false});
    CHECK_THROWS_WITH_AS(p(walls, StepInfo{0.0, 1e-6, 1.0, 0}),
                         Contains("platen wall index 3 is not below the wall count 2"),
                         input_error);
    StressPlatens twice(sigma0, {.mass = 1.0, .walls = {1, 1}, .keep_box_closed = false});
    CHECK_THROWS_WITH_AS(twice(walls, StepInfo{0.0, 1e-6, 1.0, 0}),
                         Contains("platen wall 1 is listed twice"), input_error);
}

TEST_CASE("triaxial platens: the top cycles, the sides hold the confining stress") {
    // An empty box (no contacts): each platen accelerates under its own target alone. The first
    // step waits for the engine's first force evaluation (a fresh wall carries no force); the
    // second gives v = dt sigma L t / m along its normal, with the top's haversine at t = dt and
    // the sides' confining stress.
    std::vector<Wall> walls;
    {
        Assembly a;
        a.add_box_walls({0.0, 0.0}, {2.0, 1.0});
        walls = a.walls;
    }
    const BoxWalls box{};
    const double dt = 1e-3, m = 2.0;
    const HaversineStress top{.seating_stress = 3e3, .amplitude = 1e3, .frequency = 1.0};
    StressPlatens p = triaxial_platens(top, 5e3, {.mass = m, .box = box, .keep_box_closed = false});
    p(walls, StepInfo{0.0, dt, 1.0, 0});
    for (const Wall& w : walls) CHECK(w.velocity == Vec2{});
    p(walls, StepInfo{dt, dt, 1.0, 1});
    CHECK(dot(walls[box.top].velocity, walls[box.top].normal()) ==
          doctest::Approx(dt * top(dt) * 2.0 / m));
    CHECK(dot(walls[box.left].velocity, walls[box.left].normal()) ==
          doctest::Approx(dt * 5e3 * 1.0 / m));
    CHECK(dot(walls[box.right].velocity, walls[box.right].normal()) ==
          doctest::Approx(dt * 5e3 * 1.0 / m));
    CHECK(walls[box.bottom].velocity == Vec2{});
    CHECK_THROWS_WITH_AS(triaxial_platens({.amplitude = 1e3, .frequency = 1.0}, 0.0, {.mass = m}),
                         doctest::Contains("triaxial confining stress [Pa]"), input_error);
    CHECK_THROWS_WITH_AS(
        StressPlatens(std::vector<StressPlatens::StressHistory>{[](double) { return 1.0; }},
                      {.mass = m, .walls = {0, 1}}),
        doctest::Contains("1 given for 2 controlled walls"), input_error);
}
