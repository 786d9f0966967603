// The contact network's static stiffness against a wall (measure/network_stiffness.hpp), on
// networks whose stiffness is known in closed form: springs in series, columns in parallel, a
// clump that must rotate, held bodies, and the refusal of bad input.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <array>
#include <cstddef>

#include "viscodem/contact/linear.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/measure/network_stiffness.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {

constexpr double r = 1e-3;       // disc radius [m]
constexpr double squeeze = 1e-9; // overlap of each contact [m]: in touch, far below r
constexpr double k_pair = 2e7;   // disc-disc normal spring [N/m]
constexpr double k_shear = 1e7;  // disc-disc tangential spring [N/m]
constexpr double k_wall = 5e7;   // wall normal spring [N/m]
constexpr double rho = 2650.0;   // [kg/m^3]

Settings quiet() {
    return {.time_step = 1e-9, .log = nullptr};
}

// Columns of n discs each, columns 4 r apart (not touching), between the bottom and top walls.
Assembly columns(std::size_t n, std::size_t count) {
    Assembly a;
    a.thickness = 1e-3;
    const double pitch = 2.0 * r - squeeze;
    for (std::size_t c = 0; c < count; ++c)
        for (std::size_t k = 0; k < n; ++k)
            a.add_disc(
                {.center = {4.0 * r * double(c), double(k) * pitch}, .radius = r, .density = rho});
    const double top = double(n - 1) * pitch + r - 0.5 * squeeze;
    a.add_box_walls({-2.0 * r, -r + 0.5 * squeeze}, {4.0 * r * double(count) - 2.0 * r, top});
    return a;
}

// Normal and tangential springs between discs, a frictionless (normal only) spring at walls.
ContactSprings springs(const ContactView& c) {
    return c.is_wall ? ContactSprings{k_wall, 0.0} : ContactSprings{k_pair, k_shear};
}

} // namespace

TEST_CASE("a column of discs between two walls is its springs in series") {
    for (std::size_t n : {1u, 2u, 5u}) {
        CAPTURE(n);
        Simulation<Linear> sim(columns(n, 1), {Linear::Params{.normal_stiffness = 1.0}}, quiet());
        const double expected = 1.0 / (2.0 / k_wall + double(n - 1) / k_pair);
        // The discs' sideways motion and spin meet no spring: only the 1e-10 regularisation.
        CHECK(wall_network_stiffness(sim, BoxWalls{}.top, springs) ==
              rel_approx(expected).epsilon(1e-7));
        CHECK(wall_network_stiffness(sim, BoxWalls{}.bottom, springs) ==
              rel_approx(expected).epsilon(1e-7));
        // The side walls touch nothing.
        CHECK(wall_network_stiffness(sim, BoxWalls{}.left, springs) ==
              rel_approx(0.0).scale(expected).epsilon(1e-7));
    }
}

TEST_CASE("columns side by side add up, and a held disc cuts its column") {
    Assembly a = columns(4, 3);
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1.0}}, quiet());
    const double one = 1.0 / (2.0 / k_wall + 3.0 / k_pair);
    CHECK(wall_network_stiffness(sim, BoxWalls{}.top, springs) ==
          rel_approx(3.0 * one).epsilon(1e-7));

    // Disc 2 of the first column (third from the bottom) held: above it one disc-disc spring
    // and the top wall's spring carry the load; below it, nothing.
    a.make_kinematic(2);
    Simulation<Linear> held(a, {Linear::Params{.normal_stiffness = 1.0}}, quiet());
    const double cut = 1.0 / (1.0 / k_wall + 1.0 / k_pair);
    CHECK(wall_network_stiffness(held, BoxWalls{}.top, springs) ==
          rel_approx(2.0 * one + cut).epsilon(1e-7));
}

TEST_CASE("a clump pressed at one end turns: its rotation is in the solve") {
    // A rigid body of a large pebble A (radius r at x = -d) and a small one B (radius r/2 at
    // x = +d, resting on the bottom wall). The top wall touches A alone. Vertical springs k at
    // A-bottom, B-bottom, A-top: the pebbles' vertical motions v_A, v_B are free (translation
    // and spin), so v_B = 0, v_A = -1/2 and K = k / 2. A clump that could not turn would give
    // 2 k / 3.
    const double d = 3.0 * r;
    Assembly a;
    a.thickness = 1e-3;
    const std::array<PebbleSpec, 2> pebbles{PebbleSpec{{-d, 0.0}, r, phase::quartz},
                                            PebbleSpec{{d, -0.5 * r}, 0.5 * r, phase::quartz}};
    a.add_rigid_body(pebbles, {.mass = 1e-3, .centroid = {-0.5 * d, -0.1 * r}, .inertia = 1e-9});
    a.add_box_walls({-d - 2.0 * r, -r + 0.5 * squeeze}, {d + 2.0 * r, r - 0.5 * squeeze});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1.0}}, quiet());
    const auto wall_only = [](const ContactView& c) {
        return c.is_wall ? ContactSprings{k_wall, 0.0} : ContactSprings{};
    };
    CHECK(wall_network_stiffness(sim, BoxWalls{}.top, wall_only) ==
          rel_approx(0.5 * k_wall).epsilon(1e-7));
}

TEST_CASE("bad input to the network stiffness is refused with a message") {
    Simulation<Linear> sim(columns(2, 1), {Linear::Params{.normal_stiffness = 1.0}}, quiet());
    CHECK_THROWS_WITH_AS(wall_network_stiffness(sim, 7, springs),
                         doctest::Contains("wall 7 is not below the wall count 4"), input_error);
    const auto negative = [](const ContactView&) { return ContactSprings{-1.0, 0.0}; };
    CHECK_THROWS_WITH_AS(wall_network_stiffness(sim, BoxWalls{}.top, negative),
                         doctest::Contains("normal -1 N/m"), input_error);
}
