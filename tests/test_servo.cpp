// Servo-controlled walls: isotropic consolidation of a few hundred discs to a target stress, the
// contact (Love-Weber) stress tensor against the wall stresses, haversine stress control, and the
// refusal of bad settings.
#include <doctest/doctest.h>

#include "approx.hpp"
#include "loose_sample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>

#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/io/box_history.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {

constexpr double sigma0 = 1e5; // target stress [Pa] (the consolidation stress of docs/parameters.md, ASSUMED)
constexpr double r_max = 1e-3; // [m]
constexpr double rho = 2650.0; // quartz [kg/m^3]
constexpr double dt = 5e-6;    // [s]; about 0.35 of the critical step once packed

using test_samples::check_consolidated;
using test_samples::ConsolidationOutcome;
using test_samples::creeping_quartz_pairs;
using test_samples::loose_sample;

// The normal dashpot of a wall contact for a disc of the mean radius (0.9 mm).
double wall_dashpot(double beta) {
    const double m = rho * std::numbers::pi * 0.81e-6;
    return 2.0 * beta * std::sqrt(m * 1e7);
}

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;

Linear::Params quartz_law(double beta) {
    return {.normal_stiffness = 1e7,
            .tangential_stiffness = 5e6,
            .friction = 0.5,
            .normal_damping_ratio = beta};
}
Linear::Params wall_law(double beta) {
    return {.normal_stiffness = 1e7, .normal_damping_ratio = beta}; // frictionless platens
}

template <class Sim>
ConsolidationOutcome consolidate_with_history(Sim& sim, std::size_t max_steps,
                                              const std::string& csv) {
    BoxHistory history(csv, 20);
    return test_samples::consolidate(sim, sigma0, max_steps, history);
}

std::string temp_path(const char* name) {
    return (std::filesystem::temp_directory_path() / name).string();
}

} // namespace

TEST_CASE("contact stress of one disc squeezed between two plates equals F / (W t)") {
    // Closed form: both plate contacts carry F = k delta; the Love sum is 2 F (r - delta/2) over
    // the area W (2r - delta), i.e. exactly the plate stress F / (W t).
    const double r = 1e-3, delta = 2e-5, width = 3e-3, k = 1e7;
    Assembly a;
    a.thickness = 0.5;
    const auto b = a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = rho});
    a.make_kinematic(b);
    a.add_box_walls({-0.5 * width, -(r - delta)}, {0.5 * width, r - delta});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = k}},
                           {.time_step = 1e-7, .log = nullptr});
    sim.step();
    const auto& w = sim.assembly().walls;
    const double h = 2.0 * (r - delta);
    const StressTensor s = contact_stress(sim, width * h);
    const double expected = k * delta / (width * a.thickness);
    CHECK(w[0].normal_stress(a.thickness) == rel_approx(expected).epsilon(1e-12));
    CHECK(w[2].normal_stress(a.thickness) == rel_approx(expected).epsilon(1e-12));
    CHECK(s.yy * h / (h + delta) == rel_approx(expected).epsilon(1e-12));
    CHECK(s.xx == rel_approx(0.0).scale(expected).epsilon(1e-12));
    CHECK(s.xy == rel_approx(0.0).scale(expected).epsilon(1e-12));
}

TEST_CASE("servo consolidates a linear sample to the target (0.5 %), no overshoot > 5 %") {
    for (double beta : {0.0, 0.3}) {
        CAPTURE(beta);
        Simulation<Laws, Leapfrog, Servo, LocalDamping> sim(
            loose_sample(18, 17, 7), {quartz_law(beta), wall_law(beta)},
            {.time_step = dt, .log = nullptr}, {},
            Servo({.target_stress = sigma0,
                   .gain_factor = 0.5,
                   .max_velocity = 0.2,
                   .wall_contact_dashpot = wall_dashpot(beta)}),
            LocalDamping{0.7});
        const std::string csv = temp_path("viscodem_servo_history.csv");
        const ConsolidationOutcome o = consolidate_with_history(sim, 60000, csv);
        MESSAGE("beta ", beta, ": ", o.steps, " steps, max wall stress ",
                o.max_wall_stress / sigma0, " sigma0, walls ", o.final_stress.bottom, " ",
                o.final_stress.right, " ", o.final_stress.top, " ", o.final_stress.left,
                " contact xx ", o.contact.xx, " yy ", o.contact.yy, " xy ", o.contact.xy);
        check_consolidated(o, sigma0, true);

        // The box stays closed: each wall's ends lie on its neighbours.
        const auto& w = sim.assembly().walls;
        const BoxGeometry g = box_geometry(w);
        CHECK(std::min(w[0].a.x, w[0].b.x) == g.x_left);
        CHECK(std::max(w[0].a.x, w[0].b.x) == g.x_right);
        CHECK(std::min(w[1].a.y, w[1].b.y) == g.y_bottom);
        CHECK(std::max(w[1].a.y, w[1].b.y) == g.y_top);
        CHECK(w[0].length() == rel_approx(g.width()).epsilon(1e-14));
        CHECK(w[3].length() == rel_approx(g.height()).epsilon(1e-14));

        // The history CSV holds the run: its last row is the final state.
        const CsvTable t = CsvTable::read(csv);
        CHECK(t.rows() >= o.steps / 20);
        CHECK(t.values("sigma_top_Pa").back() ==
              rel_approx(sim.assembly().walls[2].normal_stress(1.0)).epsilon(1e-9));
        CHECK(t.values("strain_vertical").back() > 0.0);
        std::filesystem::remove(csv);
    }
}

TEST_CASE("servo consolidates a Burgers sample to the target (0.5 %), no overshoot > 5 %") {
    // Quartz pairs through Burgers elements (Maxwell spring 1e7 N/m as the linear sample; flow
    // time C_m / K_m = 0.1 s, retardation time C_k / K_k = 1 ms, both longer than 10 dt), linear
    // frictionless walls. The sample creeps under the servo; the stop condition still holds.
    using BurgersLaws =
        ByPhase<Rule<phase::quartz, phase::quartz, Burgers>, Rule<phase::any, phase::wall, Linear>>;
    const Burgers::Params b = creeping_quartz_pairs();
    Simulation<BurgersLaws, Leapfrog, Servo, LocalDamping> sim(
        loose_sample(18, 17, 5), {b, wall_law(0.0)}, {.time_step = dt, .log = nullptr}, {},
        Servo({.target_stress = sigma0, .gain_factor = 0.5, .max_velocity = 0.2}),
        LocalDamping{0.7});
    const std::string csv = temp_path("viscodem_servo_burgers.csv");
    const ConsolidationOutcome o = consolidate_with_history(sim, 60000, csv);
    MESSAGE("Burgers: ", o.steps, " steps, max wall stress ", o.max_wall_stress / sigma0,
            " sigma0, walls ", o.final_stress.bottom, " ", o.final_stress.right, " ",
            o.final_stress.top, " ", o.final_stress.left, " contact xx ", o.contact.xx, " yy ",
            o.contact.yy, " xy ", o.contact.xy);
    check_consolidated(o, sigma0, true);
    std::filesystem::remove(csv);
}

TEST_CASE("haversine stress control tracks sigma_c + sigma_0 (1 - cos 2 pi f t) / 2") {
    HaversineSettings hs{.seating_stress = 5e3,
                         .amplitude = 5e4,
                         .frequency = 20.0,
                         .start_time = 0.01,
                         .max_velocity = 0.2,
                         .wall_contact_dashpot = wall_dashpot(0.1)};
    Haversine closed(hs);
    CHECK(closed.target(0.0) == 5e3);
    CHECK(closed.target(0.01 + 0.025) == rel_approx(5.5e4).epsilon(1e-14));
    CHECK(closed.target(0.01 + 0.0125) == rel_approx(3e4).epsilon(1e-12));

    // Consolidate at the seating stress, then pulse the top platen with the side walls fixed.
    Simulation<Laws, Leapfrog, Servo, LocalDamping> prep(
        loose_sample(18, 17, 11), {quartz_law(0.1), wall_law(0.1)},
        {.time_step = dt, .log = nullptr}, {},
        Servo({.target_stress = sigma0,
               .gain_factor = 0.5,
               .max_velocity = 0.2,
               .wall_contact_dashpot = wall_dashpot(0.1)}),
        LocalDamping{0.7});
    const ConsolidationOutcome o =
        consolidate_with_history(prep, 60000, temp_path("viscodem_h_prep.csv"));
    REQUIRE(o.stopped);
    std::filesystem::remove(temp_path("viscodem_h_prep.csv"));

    hs.seating_stress = sigma0;
    hs.start_time = prep.time();
    // A stage switch: the consolidated state, contact histories included, goes on under the new
    // control (a fresh Simulation alone would start every tangential spring at zero).
    const SampleData stage = capture(prep);
    Simulation<Laws, Leapfrog, Haversine> sim(stage.assembly, {quartz_law(0.1), wall_law(0.1)},
                                              stage.settings, {}, Haversine(hs));
    restore(sim, stage);
    const auto& walls = sim.assembly().walls;
    const Vec2 bottom0 = walls[0].a, right0 = walls[1].a, left0 = walls[3].a;
    double worst = 0.0, peak = 0.0, worst_t = 0.0;
    const std::size_t per_cycle = std::size_t(std::lround(1.0 / (hs.frequency * dt)));
    sim.run(2 * per_cycle, [&](const auto& s) {
        const double target = s.boundary().target(s.time());
        const double got = s.assembly().walls[2].normal_stress(1.0);
        if (std::fabs(got - target) > worst) worst_t = s.time() - hs.start_time;
        worst = std::max(worst, std::fabs(got - target));
        peak = std::max(peak, got);
    });
    MESSAGE("haversine: worst tracking error ", worst / hs.amplitude,
            " of the amplitude at t - t0 = ", worst_t, " s, peak ", peak);
    CHECK(worst <= 0.05 * hs.amplitude);
    CHECK(peak == rel_approx(sigma0 + hs.amplitude).epsilon(0.02));
    // Fixed walls stay put; the side walls' ends follow the platen.
    CHECK(walls[0].a == bottom0);
    CHECK(walls[1].a.x == right0.x);
    CHECK(walls[3].a.x == left0.x);
    CHECK(std::max(walls[1].a.y, walls[1].b.y) == walls[2].a.y);
}

TEST_CASE("bad servo and haversine settings are refused with named errors") {
    using doctest::Contains;
    CHECK_THROWS_WITH_AS(Servo({.target_stress = 0.0, .max_velocity = 1.0}),
                         Contains("target_stress"), input_error);
    CHECK_THROWS_WITH_AS(Servo({.target_stress = -1e5, .max_velocity = 1.0}),
                         Contains("target_stress"), input_error);
    CHECK_THROWS_WITH_AS(Servo({.target_stress = 1e5, .gain_factor = 0.0, .max_velocity = 1.0}),
                         Contains("gain_factor"), input_error);
    CHECK_THROWS_WITH_AS(Servo({.target_stress = 1e5, .gain_factor = 1.5, .max_velocity = 1.0}),
                         Contains("gain_factor"), input_error);
    CHECK_THROWS_WITH_AS(
        Servo({.target_stress = 1e5, .gain_factor = std::nan(""), .max_velocity = 1.0}),
        Contains("gain_factor"), input_error);
    CHECK_NOTHROW(Servo({.target_stress = 1e5, .gain_factor = 1.0, .max_velocity = 1.0}));
    CHECK_THROWS_WITH_AS(Servo({.target_stress = 1e5, .max_velocity = 0.0}),
                         Contains("max_velocity"), input_error);
    CHECK_THROWS_WITH_AS(Haversine({.amplitude = 1e4, .frequency = 0.0, .max_velocity = 1.0}),
                         Contains("frequency"), input_error);
    CHECK_THROWS_WITH_AS(Haversine({.amplitude = 0.0, .frequency = 10.0, .max_velocity = 1.0}),
                         Contains("amplitude"), input_error);
    CHECK_THROWS_WITH_AS(
        Haversine(
            {.seating_stress = -1.0, .amplitude = 1e4, .frequency = 10.0, .max_velocity = 1.0}),
        Contains("seating_stress"), input_error);
    CHECK_THROWS_WITH_AS(ConsolidationStop({.target_stress = 0.0}), Contains("target_stress"),
                         input_error);

    // Walls that are not a box are named at the first step.
    std::vector<Wall> walls{{.a = {0, 0}, .b = {1, 0}}, {.a = {1, 0}, .b = {1, 1}}};
    Servo servo({.target_stress = 1e5, .max_velocity = 1.0});
    CHECK_THROWS_WITH_AS(servo(walls, StepInfo{0.0, 1e-6, 1.0, 0}), Contains("top wall index 2"),
                         input_error);
    std::vector<Wall> tilted{{.a = {0, 0}, .b = {1, 0.1}},
                             {.a = {1, 0}, .b = {1, 1}},
                             {.a = {1, 1}, .b = {0, 1}},
                             {.a = {0, 1}, .b = {0, 0}}};
    CHECK_THROWS_WITH_AS(servo(tilted, StepInfo{0.0, 1e-6, 1.0, 0}),
                         Contains("bottom wall 0 has normal"), input_error);
}
