// The cell grid with Verlet skin finds exactly the contacts a brute-force search finds, in open
// and periodic boxes, while the discs move and the lists are rebuilt; its point queries find every
// point within reach, in their documented order, as the set grows.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "viscodem/contact/linear.hpp"
#include "viscodem/detect/broad_phase.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

PairSet brute_force(const Assembly& a) {
    PairSet s;
    for (std::uint32_t i = 0; i < a.pebble_count(); ++i)
        for (std::uint32_t j = i + 1; j < a.pebble_count(); ++j) {
            const Vec2 d = a.domain.minimum_image(a.pebble_position[j] - a.pebble_position[i]);
            const double reach = a.pebble_radius[i] + a.pebble_radius[j];
            if (squared_norm(d) < reach * reach) s.insert({i, j});
        }
    return s;
}

Assembly random_gas(bool periodic, unsigned seed, int n, double box) {
    Assembly a;
    if (periodic) a.domain = Domain::periodic({-0.5 * box, 0.0}, {0.5 * box, box});
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Small random overlaps everywhere: discs on a jittered lattice, varied sizes.
    const int side = static_cast<int>(std::ceil(std::sqrt(double(n))));
    const double h = box / side;
    for (int k = 0; k < n; ++k) {
        const double r = h * (0.42 + 0.12 * u(rng));
        a.add_disc({.center = {-0.5 * box + (k % side + 0.5 + 0.2 * (u(rng) - 0.5)) * h,
                               (k / side + 0.5 + 0.2 * (u(rng) - 0.5)) * h},
                    .radius = r,
                    .density = 2650.0,
                    .velocity = {0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5)}});
    }
    return a;
}
} // namespace

TEST_CASE("neighbour search finds exactly the brute-force contact set") {
    for (bool periodic : {false, true})
        for (unsigned seed : {1u, 2u, 3u}) {
            CAPTURE(periodic);
            CAPTURE(seed);
            const Linear::Params p{.normal_stiffness = 1e4, .normal_damping_ratio = 0.1};
            Simulation<Linear> sim(random_gas(periodic, seed, 400, 0.05), {p},
                                   {.time_step = 2e-5, .max_initial_overlap = 1.0, .log = nullptr});
            for (int round = 0; round < 20; ++round) {
                sim.run(25);
                PairSet found;
                sim.for_each_contact([&](const ContactView& c) {
                    if (c.overlap > 0.0) found.insert({c.i, c.j});
                });
                const PairSet truth = brute_force(sim.assembly());
                REQUIRE(!truth.empty());
                CHECK(found == truth);
                CHECK(sim.active_contacts() == truth.size());
            }
            CHECK(sim.neighbour_builds() > 1); // the discs moved past half the skin
        }
}

TEST_CASE("pebble-wall search includes the segment end points") {
    Assembly a;
    a.add_wall({.a = {0.0, 0.0}, .b = {1.0, 0.0}});
    // Beyond the end point (1, 0), within a radius of it but not of the line's interior.
    a.add_disc({.center = {1.006, 0.006}, .radius = 0.01, .density = 2650.0});
    a.add_disc({.center = {0.5, 0.011}, .radius = 0.01, .density = 2650.0}); // clear of the wall
    const Linear::Params p{.normal_stiffness = 1e4};
    Simulation<Linear> sim(a, {p}, {.time_step = 1e-4, .max_initial_overlap = 1.0, .log = nullptr});
    sim.step();
    REQUIRE(sim.active_contacts() == 1);
    // The force on the corner disc points from the end point to the disc centre.
    const Vec2 f = sim.assembly().body_force[0];
    CHECK(f.x == rel_approx(f.y).epsilon(1e-3));
    CHECK(f.x > 0.0);
}

TEST_CASE("cell grid point queries: every point within reach, cells row by row, ids in order") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-3.0, 5.0);
    std::vector<Vec2> points(500);
    for (Vec2& p : points) p = {u(rng), 0.5 * u(rng)};
    const double cell = 0.7;
    // Brute force: the ids within reach of c, and the cell (floor(x / cell), floor(y / cell))
    // order the grid promises: rows from the bottom, left to right, ids ascending in a cell.
    const auto expected_order = [&](std::vector<std::uint32_t> ids) {
        const auto key = [&](std::uint32_t k) {
            return std::tuple{std::floor(points[k].y / cell), std::floor(points[k].x / cell), k};
        };
        std::sort(ids.begin(), ids.end(), [&](auto a, auto b) { return key(a) < key(b); });
        return ids;
    };
    const auto check = [&](const CellGrid& g, const std::vector<bool>& in, bool ordered = true) {
        for (int q = 0; q < 50; ++q) {
            const Vec2 c{u(rng), 0.5 * u(rng)};
            const double reach = 0.05 + 0.02 * q;
            std::vector<std::uint32_t> seen;
            g.for_each_near(c, reach, [&](std::uint32_t id) { seen.push_back(id); });
            for (std::uint32_t k = 0; k < points.size(); ++k)
                if (in[k] && norm(points[k] - c) <= reach)
                    CHECK(std::count(seen.begin(), seen.end(), k) == 1);
            for (std::uint32_t id : seen) REQUIRE(in[id]);
            if (ordered) CHECK(seen == expected_order(seen));
        }
    };
    SUBCASE("build: a whole set, or the points kept") {
        CellGrid g;
        g.build(points, cell);
        check(g, std::vector<bool>(points.size(), true));
        std::vector<bool> odd(points.size());
        for (std::size_t k = 0; k < odd.size(); ++k) odd[k] = k % 2 == 1;
        g.build(points, cell, [](std::uint32_t k) { return k % 2 == 1; });
        check(g, odd);
    }
    SUBCASE("cover and insert: a set that grows between queries") {
        CellGrid g;
        g.cover({-3.0, -1.5}, {5.0, 2.5}, cell);
        std::vector<bool> in(points.size(), false);
        for (std::uint32_t k = 0; k < points.size(); ++k) {
            g.insert(points[k], k);
            in[k] = true;
            if (k % 100 == 99) check(g, in);
        }
    }
    SUBCASE("points inserted outside the cover sit in its border cells and are still found") {
        CellGrid g;
        g.cover({-1.0, -0.5}, {2.0, 1.0}, cell);
        for (std::uint32_t k = 0; k < points.size(); ++k) g.insert(points[k], k);
        check(g, std::vector<bool>(points.size(), true), false);
    }
    SUBCASE("a set too sparse for its cells gets larger cells, and still every point") {
        const std::vector<Vec2> far{{0.0, 0.0}, {1e6, 1e6}, {1e-3, 0.0}};
        CellGrid g;
        g.build(far, 1e-3);
        std::vector<std::uint32_t> seen;
        g.for_each_near({0.0, 0.0}, 2e-3, [&](std::uint32_t id) { seen.push_back(id); });
        CHECK(std::count(seen.begin(), seen.end(), 0u) == 1);
        CHECK(std::count(seen.begin(), seen.end(), 2u) == 1);
    }
    SUBCASE("queries before the grid is made, and cells that are not > 0, are refused") {
        CellGrid g;
        CHECK_THROWS_AS(g.for_each_near({0.0, 0.0}, 1.0, [](std::uint32_t) {}), input_error);
        CHECK_THROWS_AS(g.insert({0.0, 0.0}, 0), input_error);
        CHECK_THROWS_AS(g.build(points, 0.0), input_error);
        CHECK_THROWS_AS(g.cover({0.0, 0.0}, {1.0, 1.0}, -1.0), input_error);
    }
}
