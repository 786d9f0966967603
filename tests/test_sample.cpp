// Digital samples: clump mass properties against closed forms, a clump as a rigid body in the
// engine, PSD generation and packing, a sample from a micrograph, and bad input.
#include <doctest/doctest.h>

#include "approx.hpp"

#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "viscodem/contact/linear.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/sample/clump.hpp"
#include "viscodem/sample/grain_shapes.hpp"
#include "viscodem/sample/image.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/sample/water_films.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
using std::numbers::pi;

namespace {
const std::string data_dir = std::string(VISCODEM_SOURCE_DIR) + "/data/";

std::string temp_path(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "viscodem_test_sample";
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

// Area of the lens of two discs of radii r1, r2 at distance d (closed form).
double lens_area(double r1, double r2, double d) {
    return r1 * r1 * std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)) +
           r2 * r2 * std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)) -
           0.5 * std::sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2));
}
} // namespace

TEST_CASE("clump mass properties: non-overlapping pebbles match the sum of discs (1e-12)") {
    const double rho = 2650.0, t = 0.5;
    const std::vector<PebbleSpec> p{
        {{0.0, 0.0}, 1e-4}, {{3e-4, 1e-4}, 0.5e-4}, {{-1e-4, 4e-4}, 1.5e-4}};
    double m = 0.0;
    Vec2 g{};
    for (const auto& q : p) {
        m += rho * t * pi * q.radius * q.radius;
        g += rho * t * pi * q.radius * q.radius * q.center;
    }
    g = g / m;
    double inertia = 0.0;
    for (const auto& q : p) {
        const double mi = rho * t * pi * q.radius * q.radius;
        inertia += 0.5 * mi * q.radius * q.radius + mi * squared_norm(q.center - g);
    }
    const MassProperties mp = clump_mass_properties(p, rho, t);
    CHECK(mp.mass == rel_approx(m).epsilon(1e-12));
    CHECK(mp.centroid.x == rel_approx(g.x).epsilon(1e-12));
    CHECK(mp.centroid.y == rel_approx(g.y).epsilon(1e-12));
    CHECK(mp.inertia == rel_approx(inertia).epsilon(1e-12));
}

TEST_CASE("clump mass properties: two overlapping discs vs the lens in closed form (1e-6)") {
    const double rho = 1000.0, t = 1.0;
    SUBCASE("unequal discs: area") {
        for (double d : {0.5, 0.9, 1.4}) {
            CAPTURE(d);
            const double r1 = 1.0, r2 = 0.6;
            const std::vector<PebbleSpec> p{{{0.2, -0.1}, r1}, {{0.2 + d, -0.1}, r2}};
            const double area = pi * (r1 * r1 + r2 * r2) - lens_area(r1, r2, d);
            CHECK(clump_mass_properties(p, rho, t).mass / rho == rel_approx(area).epsilon(1e-6));
        }
    }
    SUBCASE("equal discs: area, centroid at the midpoint, inertia = 2 discs - lens") {
        const double r = 1.0, d = 1.2, a0 = std::acos(d / (2 * r));
        // Lens polar moment about its centre: 4 x the quadrant, in x + d/2 = r cos(phi) so the
        // integrand is smooth; Simpson on 4000 intervals converges far below 1e-6.
        const auto f = [&](double ph) {
            const double x = r * std::cos(ph) - d / 2, y = r * std::sin(ph);
            return (x * x * y + y * y * y / 3.0) * r * std::sin(ph);
        };
        const int n = 4000;
        double sum = f(0.0) + f(a0);
        for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(a0 * k / n);
        const double lens_polar = 4.0 * sum * a0 / n / 3.0;
        const double lens = lens_area(r, r, d);
        const double disc_polar = pi * r * r * (r * r / 2 + d * d / 4); // about the midpoint
        const Vec2 mid{0.3, 0.7};
        const std::vector<PebbleSpec> p{{mid - Vec2{d / 2, 0}, r}, {mid + Vec2{d / 2, 0}, r}};
        const MassProperties mp = clump_mass_properties(p, rho, t);
        CHECK(mp.mass / rho == rel_approx(2 * pi * r * r - lens).epsilon(1e-6));
        CHECK(mp.centroid.x == rel_approx(mid.x).epsilon(1e-9));
        CHECK(mp.centroid.y == rel_approx(mid.y).epsilon(1e-9));
        CHECK(mp.inertia / rho == rel_approx(2 * disc_polar - lens_polar).epsilon(1e-6));
    }
    SUBCASE("a duplicate pebble and a pebble inside another add nothing") {
        const std::vector<PebbleSpec> p{{{0, 0}, 1.0}, {{0, 0}, 1.0}, {{0.2, 0.1}, 0.5}};
        const MassProperties mp = clump_mass_properties(p, rho, t);
        CHECK(mp.mass / rho == rel_approx(pi).epsilon(1e-12));
        CHECK(mp.inertia / rho == rel_approx(pi / 2).epsilon(1e-12));
        CHECK(std::fabs(mp.centroid.x) < 1e-12);
    }
}

TEST_CASE("clump mass properties: three overlapping pebbles vs an independent grid (1e-3)") {
    const std::vector<PebbleSpec> p{{{0, 0}, 1.0}, {{1.1, 0.3}, 0.7}, {{0.4, 0.9}, 0.6}};
    const MassProperties mp = clump_mass_properties(p, 1.0, 1.0);
    // Midpoint rule on a 2000 x 2000 grid over [-1, 1.8] x [-1, 1.5].
    const int n = 2000;
    const double x0 = -1.0, y0 = -1.0, hx = 2.8 / n, hy = 2.5 / n;
    double a = 0, sx = 0, sy = 0, sj = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec2 q{x0 + (i + 0.5) * hx, y0 + (j + 0.5) * hy};
            bool in = false;
            for (const auto& c : p) in = in || squared_norm(q - c.center) <= c.radius * c.radius;
            if (!in) continue;
            a += hx * hy;
            sx += hx * hy * q.x;
            sy += hx * hy * q.y;
            sj += hx * hy * squared_norm(q);
        }
    CHECK(mp.mass == rel_approx(a).epsilon(1e-3));
    CHECK(mp.centroid.x == rel_approx(sx / a).epsilon(1e-3));
    CHECK(mp.centroid.y == rel_approx(sy / a).epsilon(1e-3));
    CHECK(mp.inertia == rel_approx(sj - a * squared_norm(Vec2{sx, sy} / a)).epsilon(1e-3));
}

TEST_CASE("a clump spins and translates as a rigid body: no self-contact, L and KE kept") {
    Assembly a;
    const std::vector<PebbleSpec> p{
        {{0, 0}, 1e-3}, {{1.2e-3, 0.4e-3}, 0.8e-3}, {{0.3e-3, 1.1e-3}, 0.7e-3}};
    const MassProperties mp = clump_mass_properties(p, 2650.0, 1.0);
    const auto b = a.add_rigid_body(p, mp);
    a.body_velocity[b] = {0.01, -0.02};
    a.body_angular_velocity[b] = 5.0;
    Linear::Params lp{.normal_stiffness = 1e6};
    Simulation<Linear> sim(a, {lp}, {.time_step = 1e-5, .log = nullptr});
    const auto ang_mom = [&](const Assembly& s) {
        return s.body_inertia[0] * s.body_angular_velocity[0] +
               s.body_mass[0] * cross(s.body_position[0], s.body_velocity[0]);
    };
    const double ke0 = sim.assembly().kinetic_energy(), l0 = ang_mom(sim.assembly());
    sim.run(2000);
    const Assembly& s = sim.assembly();
    CHECK(sim.active_contacts() == 0); // its overlapping pebbles never touch each other
    CHECK(s.kinetic_energy() == rel_approx(ke0).epsilon(1e-12));
    CHECK(ang_mom(s) == rel_approx(l0).epsilon(1e-12));
    const double time = sim.time();
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Vec2 expect =
            mp.centroid + Vec2{0.01, -0.02} * time + rotate(p[k].center - mp.centroid, 5.0 * time);
        CHECK(norm(s.pebble_position[k] - expect) < 1e-12);
    }
}

TEST_CASE("two clumps collide: linear and angular momentum kept, elastic KE recovered (1 %)") {
    Assembly a;
    const std::vector<PebbleSpec> shape{{{0, 0}, 1e-3}, {{1.2e-3, 0.0}, 0.9e-3}};
    std::vector<PebbleSpec> left = shape, right = shape;
    for (auto& q : right) q.center += Vec2{3.5e-3, 0.6e-3};
    a.add_rigid_body(left, clump_mass_properties(left, 2650.0, 1.0));
    a.add_rigid_body(right, clump_mass_properties(right, 2650.0, 1.0));
    a.body_velocity[0] = {0.05, 0.0};
    a.body_velocity[1] = {-0.05, 0.0};
    Linear::Params lp{.normal_stiffness = 1e6};
    Simulation<Linear> sim(a, {lp}, {.time_step = 2e-7, .log = nullptr});
    const auto totals = [&] {
        const Assembly& s = sim.assembly();
        Vec2 mom{};
        double l = 0.0;
        for (std::size_t b = 0; b < 2; ++b) {
            mom += s.body_mass[b] * s.body_velocity[b];
            l += s.body_inertia[b] * s.body_angular_velocity[b] +
                 s.body_mass[b] * cross(s.body_position[b], s.body_velocity[b]);
        }
        return std::pair{mom, l};
    };
    const auto [m0, l0] = totals();
    const double ke0 = sim.assembly().kinetic_energy();
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
        sim.step();
        touched = touched || sim.active_contacts() > 0;
        if (touched && sim.active_contacts() == 0) break;
    }
    REQUIRE(touched);
    const auto [m1, l1] = totals();
    CHECK(std::fabs(m1.x - m0.x) < 1e-12 * std::fabs(sim.assembly().body_mass[0] * 0.05));
    CHECK(std::fabs(m1.y - m0.y) < 1e-12 * std::fabs(sim.assembly().body_mass[0] * 0.05));
    CHECK(l1 == rel_approx(l0).epsilon(1e-9));
    CHECK(std::fabs(sim.assembly().body_angular_velocity[0]) > 0.0); // off-centre impact spins
    CHECK(sim.assembly().kinetic_energy() == rel_approx(ke0).epsilon(0.01));
}

TEST_CASE("clump from a polygon: area of the pebble union close to the polygon's") {
    const std::vector<Vec2> square{{0, 0}, {1e-3, 0}, {1e-3, 0.6e-3}, {0, 0.6e-3}};
    const Clump c = clump_from_polygon(square, 0.01e-3,
                                       {.max_radius = 0.3e-3,
                                        .min_radius = 0.05e-3,
                                        .coverage = 0.97,
                                        .max_pebbles = 40,
                                        .max_dilation = 1.5e-5},
                                       2650.0, 1.0);
    const double slack = 0.01e-3 + 1.5e-5; // one cell, and the dilation allowed
    const double area = c.mass.mass / 2650.0;
    CHECK(area == rel_approx(0.6e-6).epsilon(1e-3)); // match_area keeps the outline's area
    CHECK(c.mass.centroid.x == rel_approx(0.5e-3).epsilon(0.02));
    CHECK(c.mass.centroid.y == rel_approx(0.3e-3).epsilon(0.02));
    for (const auto& q : c.pebbles) { // no pebble reaches beyond the outline and dilation
        CHECK(q.center.x - q.radius > -slack);
        CHECK(q.center.x + q.radius < 1e-3 + slack);
        CHECK(q.center.y - q.radius > -slack);
        CHECK(q.center.y + q.radius < 0.6e-3 + slack);
    }
}

TEST_CASE("clump from a pixel region: a disc of pixels keeps its area, centroid and inertia") {
    // A disc of radius 20 px drawn into pixels; its pixel area, centroid and polar moment are
    // the reference (computed from the pixels here, independently of the fill).
    const int w = 50, h = 50;
    const double s = 1e-5;
    std::vector<std::uint8_t> mask(std::size_t(w) * h, 0);
    double n = 0, sx = 0, sy = 0, sj = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (std::hypot(x + 0.5 - 24.0, y + 0.5 - 26.0) <= 20.0) {
                mask[std::size_t(y) * w + x] = 1;
                const Vec2 p{(x + 0.5) * s, -(y + 0.5) * s};
                n += 1;
                sx += p.x;
                sy += p.y;
                sj += squared_norm(p) + s * s / 6.0; // a pixel's own polar moment / its area
            }
    const double area = n * s * s;
    const Vec2 g{sx / n, sy / n};
    const double polar = sj * s * s - area * squared_norm(g);
    const Clump c = clump_from_pixels(mask, w, h, s, {0.0, 0.0}, {.max_radius = 8.0}, 1000.0, 1.0);
    CHECK(c.pebbles.size() <= 32);
    CHECK(c.mass.mass / 1000.0 == rel_approx(area).epsilon(1e-3));
    // The pebble union is not the pixel region: its centroid within half a pixel (2.5 % of R).
    CHECK(norm(c.mass.centroid - g) <= 0.5 * s);
    CHECK(c.mass.inertia / 1000.0 == rel_approx(polar).epsilon(0.05));
}

TEST_CASE("PSD: discs generated by mass and packed to porosity 0.35 match the sieve curve") {
    const SieveCurve raw = read_sieve_csv(data_dir + "athabasca_psd.csv"); // synthetic data
    const SieveCurve c = without_fines(raw, 0.075e-3);
    CHECK(c.opening.front() == rel_approx(0.075e-3));
    CHECK(c.passing.front() == 0.0);
    CHECK(c.passing.back() == 100.0);
    // 15 % of the retained mass lies between 0.106 and 0.15 mm: (30 - 15) / (100 - 8) percent.
    CHECK(c.percent_passing(0.15e-3) - c.percent_passing(0.106e-3) ==
          rel_approx(100.0 * 15.0 / 92.0).epsilon(1e-12));
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<double> sizes = sizes_by_mass(c, 6e-6, pi / 4, 7);
    MESSAGE("generated ", sizes.size(), " discs");
    CHECK(sizes.size() > 200);
    CHECK(sizes.size() < 1000);
    PackOptions po;
    po.porosity = 0.35;
    const PackedSample ps = pack_grains(sizes, nullptr, po);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Read the sizes back from the packed assembly, not from the generator.
    const Assembly& a = ps.assembly;
    std::vector<double> d, area;
    double total = 0.0;
    for (std::size_t p = 0; p < a.pebble_count(); ++p) {
        d.push_back(2 * a.pebble_radius[p]);
        area.push_back(pi * a.pebble_radius[p] * a.pebble_radius[p]);
        total += area.back();
    }
    const double box = (ps.upper.x - ps.lower.x) * (ps.upper.y - ps.lower.y);
    const double gap = largest_passing_gap(c, d, area);
    MESSAGE("PSD largest gap ", gap, " points; porosity ", 1 - total / box, "; max overlap ",
            ps.max_overlap, "; ", ps.steps, " steps, ", secs, " s");
    CHECK(gap <= 3.0);
    CHECK(1.0 - total / box == rel_approx(0.35).epsilon(1e-9));
    CHECK(ps.max_overlap <= po.overlap_tolerance);
    for (std::size_t p = 0; p < a.pebble_count(); ++p) { // inside the box
        CHECK(a.pebble_position[p].x > ps.lower.x);
        CHECK(a.pebble_position[p].y < ps.upper.y);
    }
}

TEST_CASE("PSD: clumps generated by mass (size = minimum width) match the sieve curve") {
    const SieveCurve c = without_fines(read_sieve_csv(data_dir + "athabasca_psd.csv"));
    const std::vector<PebbleSpec> two{{{0, 0}, 1.0}, {{0.8, 0}, 0.8}};
    const ClumpShape shape = ClumpShape::from_pebbles(two);
    CHECK(shape.width == rel_approx(2.0).epsilon(1e-5)); // the larger pebble's diameter
    const double kappa = shape.area / (shape.width * shape.width);
    const auto sizes = sizes_by_mass(c, 6e-6, kappa, 11);
    PackOptions po;
    po.porosity = 0.4;
    const PackedSample ps = pack_grains(sizes, &shape, po);
    CHECK(ps.assembly.body_count() == sizes.size());
    CHECK(ps.assembly.pebble_count() == 2 * sizes.size());
    std::vector<double> d, area;
    for (std::size_t b = 0; b < ps.assembly.body_count(); ++b) {
        const auto f = ps.assembly.body_first_pebble[b];
        std::vector<PebbleSpec> peb;
        for (auto q = f; q < f + ps.assembly.body_pebble_count[b]; ++q)
            peb.push_back({ps.assembly.pebble_position[q], ps.assembly.pebble_radius[q]});
        d.push_back(minimum_width(peb));
        area.push_back(clump_mass_properties(peb, 1.0, 1.0).mass);
    }
    const double gap = largest_passing_gap(c, d, area);
    MESSAGE(sizes.size(), " clumps, PSD largest gap ", gap, " points");
    CHECK(gap <= 3.0);
    CHECK(ps.max_overlap <= po.overlap_tolerance);
}

TEST_CASE("random grain outlines: unit width, the asked aspect ratios, distinct, seeded") {
    GrainShapeOptions o;
    o.count = 6;
    o.aspect_min = 0.6;
    o.aspect_max = 0.8;
    const std::vector<ClumpShape> shapes = random_grain_shapes(o);
    REQUIRE(shapes.size() == 6);
    for (const ClumpShape& s : shapes) {
        CHECK(s.width == rel_approx(1.0).epsilon(1e-12));
        CHECK(s.pebbles.size() >= 2);
        CHECK(int(s.pebbles.size()) <= o.max_pebbles);
        // Extent along the widest direction over the minimum width: the aspect ratio's inverse
        // within the roughness (3 modes of 0.06: at most 18 % on a radius) and the pebble fill.
        double reach = 0.0;
        for (const auto& p : s.pebbles) reach = std::max(reach, norm(p.center) + p.radius);
        const double elongation = 2.0 * reach / s.width;
        CHECK(elongation >= 0.9 / o.aspect_max);
        CHECK(elongation <= 1.35 / o.aspect_min);
        // Area of the ellipse of minor axis 1 and major axis 1 / aspect, within the same bounds.
        CHECK(s.area >= 0.7 * pi / 4.0 / o.aspect_max);
        CHECK(s.area <= 1.3 * pi / 4.0 / o.aspect_min);
        const AreaMoments am = union_moments(s.pebbles); // the body frame: centroid at 0
        CHECK(norm(am.centroid()) <= 1e-9);
        CHECK(am.area == rel_approx(s.area).epsilon(1e-9));
    }
    CHECK(shapes[0].area != shapes[1].area);
    const std::vector<ClumpShape> again = random_grain_shapes(o);
    CHECK(again[3].area == shapes[3].area);
    o.seed = 2;
    CHECK(random_grain_shapes(o)[3].area != shapes[3].area);
    o.aspect_min = 0.9;
    CHECK_THROWS_WITH_AS(random_grain_shapes(o), doctest::Contains("aspect_min <= aspect_max"),
                         input_error);
}

TEST_CASE("PSD: grains of several outlines packed by mass match the sieve curve") {
    const SieveCurve c = without_fines(read_sieve_csv(data_dir + "athabasca_psd.csv"));
    GrainShapeOptions o;
    o.count = 5;
    const std::vector<ClumpShape> shapes = random_grain_shapes(o);
    double kappa = 0.0;
    for (const auto& s : shapes) kappa += s.area / double(shapes.size());
    const auto sizes = sizes_by_mass(c, 6e-6, kappa, 3);
    PackOptions po;
    po.porosity = 0.35;
    const PackedSample ps = pack_grains(sizes, shapes, po);
    REQUIRE(ps.assembly.body_count() == sizes.size());
    std::vector<double> d, area;
    std::vector<std::size_t> pebbles_of_shape(shapes.size(), 0);
    for (std::size_t b = 0; b < ps.assembly.body_count(); ++b) {
        const auto f = ps.assembly.body_first_pebble[b];
        const auto n = ps.assembly.body_pebble_count[b];
        const ClumpShape& shape = shapes[b % shapes.size()]; // grain b took shape b mod 5
        CHECK(n == shape.pebbles.size());
        std::vector<PebbleSpec> peb;
        for (auto q = f; q < f + n; ++q)
            peb.push_back({ps.assembly.pebble_position[q], ps.assembly.pebble_radius[q]});
        d.push_back(minimum_width(peb));
        area.push_back(union_moments(peb).area);
        // minimum_width samples 1440 directions: at a corner of the width function it is
        // within about reach x pi / 2880 (1e-3 of these grains).
        CHECK(d.back() == rel_approx(sizes[b]).epsilon(2e-3));
        // Area over size^2 is the shape's own: catches a grain given another grain's shape.
        CHECK(area.back() / (sizes[b] * sizes[b]) == rel_approx(shape.area).epsilon(1e-9));
    }
    double total = 0.0;
    for (double a : area) total += a;
    const double box = (ps.upper.x - ps.lower.x) * (ps.upper.y - ps.lower.y);
    const double gap = largest_passing_gap(c, d, area);
    MESSAGE(sizes.size(), " grains of 5 outlines, PSD largest gap ", gap, " points, porosity ",
            1.0 - total / box);
    CHECK(gap <= 3.0);
    CHECK(1.0 - total / box == rel_approx(0.35).epsilon(1e-6));
    CHECK(ps.max_overlap <= po.overlap_tolerance);
}

namespace {
// A small micrograph drawn here: bitumen background, quartz ellipses (two of them touching,
// told apart by their labels), a water patch and a few air pixels.
struct TestImage {
    RgbImage rgb;
    GreyImage16 labels;
    std::array<std::size_t, 4> count{};
};
TestImage make_test_image(int w, int h) {
    TestImage t{{w, h, std::vector<std::uint8_t>(std::size_t(w) * h * 3)},
                {w, h, std::vector<std::uint16_t>(std::size_t(w) * h, 0)}};
    const PhaseColours col;
    struct Ellipse {
        double cx, cy, ax, ay;
    };
    // A 6 x 4 grid of grains, 44 px apart, of varied size (bitumen films of 0-12 px and pockets
    // between, water films on half the grains, like the shipped micrograph); the first two
    // grains interpenetrate.
    std::vector<Ellipse> grains;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 6; ++i) {
            const double k = (i * 7 + j * 3) % 5;
            grains.push_back({22.0 + 44 * i, 22.0 + 44 * j, 16.5 + k, 19.0 - k * 0.6});
        }
    grains[0].cx += 6;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int phase_code = 1;
            std::uint16_t label = 0;
            for (std::size_t g = 0; g < grains.size(); ++g) {
                const auto& e = grains[g];
                const double u = (x + 0.5 - e.cx) / e.ax, v = (y + 0.5 - e.cy) / e.ay;
                if (u * u + v * v <= 1.0) {
                    phase_code = 0;
                    label = std::uint16_t(g + 1);
                }
            }
            // Water wets every other grain as a film about 1.5 px thick, as in the shipped image.
            for (std::size_t g = 0; g < grains.size() && phase_code == 1; g += 2) {
                const auto& e = grains[g];
                const double u = (x + 0.5 - e.cx) / (e.ax + 1.5),
                             v = (y + 0.5 - e.cy) / (e.ay + 1.5);
                if (u * u + v * v <= 1.0) phase_code = 2;
            }
            if (phase_code == 1 && std::hypot(x + 0.5 - 176, y + 0.5 - 44) < 4) phase_code = 3;
            const Rgb c = phase_code == 0   ? col.quartz
                          : phase_code == 1 ? col.bitumen
                          : phase_code == 2 ? col.water
                                            : col.air;
            for (int k = 0; k < 3; ++k) t.rgb.rgb[3 * (std::size_t(y) * w + x) + k] = c[k];
            t.labels.value[std::size_t(y) * w + x] = label;
            ++t.count[std::size_t(phase_code)];
        }
    return t;
}
void write_json(const std::string& path, const std::string& image, const std::string& labels) {
    std::ofstream j(path);
    j << "{\n  \"image\": \"" << image << "\",\n  \"grain_labels\": \"" << labels
      << "\",\n  \"pixel_size_m\": 4e-06,\n  \"phases\": {\"quartz\": [205, 200, 190], "
         "\"bitumen\": [25, 22, 20], \"water\": [40, 110, 230], \"air\": [255, 255, 255]},\n"
         "  \"synthetic\": true\n}\n";
}
} // namespace

TEST_CASE("micrograph: a small image written and read back gives its phase fractions (2 pts)") {
    const int w = 264, h = 176;
    const TestImage t = make_test_image(w, h);
    write_png_rgb(temp_path("phases.png"), t.rgb);
    write_png_grey16(temp_path("labels.png"), t.labels);
    const GreyImage16 back = read_png_grey16(temp_path("labels.png"));
    REQUIRE(back.width == w);
    CHECK(back.value == t.labels.value); // the 16-bit writer round-trips through stb
    write_json(temp_path("meta.json"), "phases.png", "labels.png");
    MicrographOptions opt; // the defaults, as for the shipped image
    const MicrographSample s = sample_from_micrograph(temp_path("meta.json"), opt);
    const double n = double(w) * h;
    CHECK(s.image_fractions.quartz == rel_approx(t.count[0] / n).epsilon(1e-12));
    CHECK(s.image_fractions.water == rel_approx(t.count[2] / n).epsilon(1e-12));
    CHECK(s.grains == 24);
    const auto& f = s.sample_fractions;
    MESSAGE("test image: ", s.quartz_pebbles, " quartz pebbles, ", s.bitumen_discs,
            " bitumen discs; fractions q ", f.quartz, " b ", f.bitumen, " w ", f.water, " a ",
            f.air, " vs image q ", t.count[0] / n, " b ", t.count[1] / n, " w ", t.count[2] / n,
            " a ", t.count[3] / n);
    CHECK(std::fabs(f.quartz - t.count[0] / n) <= 0.02);
    CHECK(std::fabs(f.bitumen - t.count[1] / n) <= 0.02);
    CHECK(std::fabs(f.water - t.count[2] / n) <= 0.02);
    CHECK(std::fabs(f.air - t.count[3] / n) <= 0.02);
    REQUIRE(s.water.size() == 12);
    for (const auto& reg : s.water) CHECK(!reg.wetted.empty());
    // The engine accepts the sample as it is: every initial overlap within 0.1 of the radius.
    Simulation<Linear> sim(s.assembly, {Linear::Params{.normal_stiffness = 1e7}},
                           {.time_step = 1e-9, .max_initial_overlap = 0.2, .log = nullptr});
    CHECK(sim.assembly().body_count() == s.grains + s.bitumen_discs);
    const PhaseFractions r =
        write_phase_png(s.assembly, temp_path("phases_out.png"), 4e-6, s.water, s.lower, s.upper);
    const RgbImage out = read_png_rgb(temp_path("phases_out.png"));
    CHECK(out.width == w);
    CHECK(out.height == h);
    MESSAGE("rasterised: q ", r.quartz, " b ", r.bitumen, " w ", r.water, " a ", r.air);
    // The raster is an independent measure of the clumps (pixel centres inside pebbles); water
    // shows only where no particle covers it.
    CHECK(std::fabs(r.quartz - t.count[0] / n) <= 0.02);
    CHECK(r.water <= t.count[2] / n);
}

TEST_CASE("water films: the pixels nearest a grain first, one grain at a time, then none") {
    // Two round grains (radius 8 px) in bitumen, 40 px apart, a water pixel and an air pixel.
    const int w = 60, h = 24;
    std::vector<std::uint8_t> code(std::size_t(w) * h, 1);
    std::vector<std::int32_t> grain(code.size(), -1);
    const auto dist = [&](std::size_t k, int g) {
        const double x = double(k % std::size_t(w)) + 0.5, y = double(k / std::size_t(w)) + 0.5;
        return std::hypot(x - (10.0 + 40.0 * g), y - 12.0);
    };
    for (std::size_t k = 0; k < code.size(); ++k)
        for (int g = 0; g < 2; ++g)
            if (dist(k, g) <= 8.0) {
                code[k] = 0;
                grain[k] = g;
            }
    code[12 * w + 19] = 2; // beside grain 0
    code[12 * w + 41] = 3; // beside grain 1
    const auto count = [&](std::uint8_t c) { return std::count(code.begin(), code.end(), c); };
    const auto bitumen = count(1);

    std::vector<std::uint8_t> few = code;
    const std::size_t n = lay_water_films(few, grain, 2, w, h, 12, {.thickness_px = 2.0},
                                          [](std::size_t) { return true; });
    CHECK(n == 12);
    std::set<int> wetted;
    for (std::size_t k = 0; k < few.size(); ++k)
        if (few[k] == 2 && code[k] == 1) {
            const int g = dist(k, 0) < dist(k, 1) ? 0 : 1;
            wetted.insert(g);
            // The ring next to the grain (every pixel of which touches it) comes first.
            CHECK(dist(k, g) < 8.0 + 1.5);
        }
    CHECK(wetted.size() == 1); // 12 px: part of one grain's film
    CHECK(std::count(few.begin(), few.end(), std::uint8_t(1)) == bitumen - 12);

    // More than all films hold: every bitumen pixel within 2 px of a grain, and only those.
    std::vector<std::uint8_t> all = code;
    const std::size_t m = lay_water_films(all, grain, 2, w, h, 100000, {.thickness_px = 2.0},
                                          [](std::size_t) { return true; });
    std::size_t within = 0;
    for (std::size_t k = 0; k < code.size(); ++k) {
        if (code[k] != 1) continue;
        CAPTURE(k);
        // distance_to_outside measures centre to centre to the nearest quartz pixel.
        double d = 1e9;
        for (std::size_t q = 0; q < code.size(); ++q)
            if (code[q] == 0) {
                const double dx = double(int(k % std::size_t(w)) - int(q % std::size_t(w)));
                const double dy = double(int(k / std::size_t(w)) - int(q / std::size_t(w)));
                d = std::min(d, std::hypot(dx, dy));
            }
        within += d <= 2.0;
        CHECK((all[k] == 2) == (d <= 2.0));
    }
    CHECK(m == within);
    CHECK(all[12 * w + 41] == 3); // air and water pixels are left as they are
    // `inside` limits the films to a window.
    std::vector<std::uint8_t> left = code;
    const std::size_t in_window =
        lay_water_films(left, grain, 2, w, h, 100000, {.thickness_px = 2.0},
                        [&](std::size_t k) { return k % std::size_t(w) < 30; });
    CHECK(in_window > 0);
    std::size_t laid_left = 0;
    for (std::size_t k = 0; k < code.size(); ++k) {
        if (k % std::size_t(w) >= 30) CHECK(left[k] == code[k]);
        laid_left += left[k] == 2 && code[k] == 1;
    }
    CHECK(laid_left == in_window);
    // The seed chooses which grain is wetted first: over seeds both come first.
    std::set<int> first;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        std::vector<std::uint8_t> one = code;
        lay_water_films(one, grain, 2, w, h, 5, {.thickness_px = 2.0, .seed = seed},
                        [](std::size_t) { return true; });
        for (std::size_t k = 0; k < one.size(); ++k)
            if (one[k] == 2 && code[k] == 1) first.insert(dist(k, 0) < dist(k, 1) ? 0 : 1);
    }
    CHECK(first.size() == 2);
}

TEST_CASE("micrograph water films: water_mass_fraction reached, the bitumen discs kept") {
    const int w = 264, h = 176;
    const TestImage t = make_test_image(w, h);
    write_png_rgb(temp_path("films_phases.png"), t.rgb);
    write_png_grey16(temp_path("films_labels.png"), t.labels);
    write_json(temp_path("films.json"), "films_phases.png", "films_labels.png");
    const auto water_by_mass = [](const PhaseFractions& f) {
        return 1000.0 * f.water / (2650.0 * f.quartz + 1010.0 * f.bitumen + 1000.0 * f.water);
    };
    const MicrographSample dry = sample_from_micrograph(temp_path("films.json"), {});
    const double w0 = water_by_mass(dry.image_fractions);
    MicrographOptions o;
    o.water_mass_fraction = 2.0 * w0;
    const MicrographSample wet = sample_from_micrograph(temp_path("films.json"), o);
    const double px = 4e-6, npx = double(w) * h;
    MESSAGE("test image water ", w0, " by mass; films of ", wet.water_film_pixels, " px give ",
            water_by_mass(wet.image_fractions), "; wet pebbles ", [&] {
                std::set<std::uint32_t> p;
                for (const auto& r : wet.water) p.insert(r.wetted.begin(), r.wetted.end());
                return p.size();
            }());
    REQUIRE(wet.water_film_pixels > 0);
    // The pixel count the mass balance asks for, solved here independently:
    // rho_w (n_w + x) = target (rho_q n_q + rho_b (n_b - x) + rho_w (n_w + x)).
    {
        const double nq = dry.image_fractions.quartz * npx, nb = dry.image_fractions.bitumen * npx,
                     nw = dry.image_fractions.water * npx, target = 2.0 * w0;
        double lo = 0.0, hi = nb; // bisection on x
        for (int it = 0; it < 200; ++it) {
            const double x = 0.5 * (lo + hi);
            const double m =
                1000.0 * (nw + x) / (2650.0 * nq + 1010.0 * (nb - x) + 1000.0 * (nw + x));
            (m < target ? lo : hi) = x;
        }
        CHECK(double(wet.water_film_pixels) == std::round(0.5 * (lo + hi)));
    }
    CHECK(std::fabs(water_by_mass(wet.image_fractions) - 2.0 * w0) < 2.0e-5); // a pixel: 1.2e-5
    CHECK(wet.drawn_fractions.water == doctest::Approx(dry.image_fractions.water));
    CHECK(wet.image_fractions.water ==
          doctest::Approx(dry.image_fractions.water + double(wet.water_film_pixels) / npx));
    CHECK(wet.image_fractions.bitumen ==
          doctest::Approx(dry.image_fractions.bitumen - double(wet.water_film_pixels) / npx));
    // The films take no room from the bitumen discs: the same particles, the film area
    // booked out of the bitumen, the air unchanged.
    CHECK(wet.bitumen_discs == dry.bitumen_discs);
    REQUIRE(wet.assembly.pebble_count() == dry.assembly.pebble_count());
    for (std::size_t k = 0; k < wet.assembly.pebble_count(); ++k) {
        CHECK(wet.assembly.pebble_position[k].x == dry.assembly.pebble_position[k].x);
        CHECK(wet.assembly.pebble_radius[k] == dry.assembly.pebble_radius[k]);
    }
    const double film = double(wet.water_film_pixels) * px * px;
    CHECK(wet.water_film_area == doctest::Approx(film));
    CHECK(wet.water_area == doctest::Approx(dry.water_area + film));
    const double box = (wet.upper.x - wet.lower.x) * (wet.upper.y - wet.lower.y);
    CHECK(wet.sample_fractions.bitumen ==
          doctest::Approx(dry.sample_fractions.bitumen - film / box));
    CHECK(wet.sample_fractions.air == doctest::Approx(dry.sample_fractions.air));
    // Every film pixel was bitumen in the image, beside quartz; the films wet more grains.
    std::size_t film_seen = 0;
    for (const auto& reg : wet.water)
        for (const Vec2& c : reg.pixels) {
            const int x = int(c.x / px), y = h - 1 - int(c.y / px);
            const std::size_t k = std::size_t(y) * w + x;
            const Rgb col{t.rgb.rgb[3 * k], t.rgb.rgb[3 * k + 1], t.rgb.rgb[3 * k + 2]};
            if (col == PhaseColours{}.water) continue;
            ++film_seen;
            CHECK(col == PhaseColours{}.bitumen);
            bool beside = false;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < w && yy < h &&
                        t.labels.value[std::size_t(yy) * w + xx] != 0)
                        beside = true;
                }
            CHECK(beside);
        }
    CHECK(film_seen == wet.water_film_pixels);
    const auto wetted = [](const MicrographSample& s) {
        std::set<std::uint32_t> p;
        for (const auto& r : s.water) p.insert(r.wetted.begin(), r.wetted.end());
        return p.size();
    };
    CHECK(wetted(wet) > wetted(dry));

    // Less water than the image holds, or more than films of the thickness can hold: named.
    o.water_mass_fraction = 0.5 * w0;
    CHECK_THROWS_WITH_AS(sample_from_micrograph(temp_path("films.json"), o),
                         doctest::Contains("already holds more water"), input_error);
    o.water_mass_fraction = 0.1; // within the bitumen, beyond 1 px films (7.7 % at 2 px)
    o.water_films.thickness_px = 1.0;
    CHECK_THROWS_WITH_AS(sample_from_micrograph(temp_path("films.json"), o),
                         doctest::Contains("raise the film thickness"), input_error);
    o.water_mass_fraction = 0.3; // more than all the bitumen
    CHECK_THROWS_WITH_AS(sample_from_micrograph(temp_path("films.json"), o),
                         doctest::Contains("more than all its"), input_error);
    o.water_mass_fraction = 0.6;
    CHECK_THROWS_WITH_AS(sample_from_micrograph(temp_path("films.json"), o),
                         doctest::Contains("water_mass_fraction must be in [0, 0.49], got 0.6"),
                         input_error);
}

TEST_CASE("micrograph: the shipped image, quick setting (synthetic data)") {
    const auto t0 = std::chrono::steady_clock::now();
    const MicrographInfo info = read_micrograph_json(data_dir + "oil_sand_micrograph.json");
    CHECK(info.synthetic);
    const MicrographSample s = sample_from_micrograph(
        data_dir + "oil_sand_micrograph.json", MicrographOptions::quick(info.width, info.height));
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto &f = s.sample_fractions, &g = s.image_fractions;
    MESSAGE("quick: ", s.grains, " clumps, ", s.quartz_pebbles, " quartz pebbles, ",
            s.bitumen_discs, " bitumen discs, ", s.water.size(), " water regions; q ", f.quartz,
            "/", g.quartz, " b ", f.bitumen, "/", g.bitumen, " w ", f.water, "/", g.water, " a ",
            f.air, "/", g.air, "; ", secs, " s");
    CHECK(s.quartz_pebbles + s.bitumen_discs < 1000);
    CHECK(std::fabs(f.quartz - g.quartz) <= 0.02);
    CHECK(std::fabs(f.bitumen - g.bitumen) <= 0.02);
    CHECK(std::fabs(f.air - g.air) <= 0.02);
    Simulation<Linear> sim(s.assembly, {Linear::Params{.normal_stiffness = 1e7}},
                           {.time_step = 1e-9, .max_initial_overlap = 0.2, .log = nullptr});
    std::size_t touching = 0;
    sim.for_each_contact([&](const ContactView& c) { touching += c.overlap > 0.0; });
    MESSAGE(touching, " contacts in the quick sample");
    CHECK(touching > s.grains);
}

TEST_CASE("bad input gets named errors") {
    SUBCASE("a colour that matches no phase: the colour and the pixel") {
        TestImage t = make_test_image(60, 40);
        const std::size_t k = 3 * (std::size_t(7) * 60 + 11);
        t.rgb.rgb[k] = 1;
        t.rgb.rgb[k + 1] = 2;
        t.rgb.rgb[k + 2] = 3;
        write_png_rgb(temp_path("bad_colour.png"), t.rgb);
        write_json(temp_path("bad_colour.json"), "bad_colour.png", "");
        std::ofstream(temp_path("bad_colour.json"))
            << R"({"image": "bad_colour.png", "pixel_size_m": 4e-6, "phases": {"quartz": )"
               R"([205, 200, 190], "bitumen": [25, 22, 20], "water": [40, 110, 230], )"
               R"("air": [255, 255, 255]}})";
        const std::string e =
            error_of([&] { sample_from_micrograph(temp_path("bad_colour.json"), {}); });
        CHECK(e.find("(1, 2, 3)") != std::string::npos);
        CHECK(e.find("pixel (11, 7)") != std::string::npos);
    }
    SUBCASE("labels of another size than the image") {
        const TestImage t = make_test_image(60, 40);
        const TestImage small = make_test_image(50, 40);
        write_png_rgb(temp_path("size_phases.png"), t.rgb);
        write_png_grey16(temp_path("size_labels.png"), small.labels);
        write_json(temp_path("size.json"), "size_phases.png", "size_labels.png");
        const std::string e = error_of([&] { sample_from_micrograph(temp_path("size.json"), {}); });
        CHECK(e.find("50 x 40") != std::string::npos);
        CHECK(e.find("60 x 40") != std::string::npos);
    }
    SUBCASE("a PSD that is not monotonic or does not end at 100 %") {
        std::ofstream(temp_path("psd_bad1.csv"))
            << "sieve_opening_mm,percent_passing\n0.6,100\n0.3,90\n0.25,95\n0.1,10\n";
        std::ofstream(temp_path("psd_bad2.csv"))
            << "sieve_opening_mm,percent_passing\n0.6,97\n0.3,90\n0.1,10\n";
        const std::string e1 = error_of([&] { read_sieve_csv(temp_path("psd_bad1.csv")); });
        const std::string e2 = error_of([&] { read_sieve_csv(temp_path("psd_bad2.csv")); });
        CHECK(e1.find("not monotonic") != std::string::npos);
        CHECK(e1.find("0.25 mm") != std::string::npos);
        CHECK(e2.find("reach 100") != std::string::npos);
        CHECK(e2.find("97") != std::string::npos);
    }
    SUBCASE("malformed JSON and a missing key") {
        CHECK(error_of([] { Json::parse("{\"a\": [1, 2,]}", "m.json"); }).find("line 1") !=
              std::string::npos);
        CHECK(error_of([] {
                  Json::parse("{\"a\": 1}", "m.json").at("pixel_size_m");
              }).find("missing key 'pixel_size_m'") != std::string::npos);
    }
    SUBCASE("a porosity below jamming is refused") {
        const std::vector<double> sizes(40, 1e-4);
        PackOptions po;
        po.porosity = 0.05;
        po.max_final_steps = 2000;
        CHECK(error_of([&] { pack_grains(sizes, nullptr, po); }).find("jamming") !=
              std::string::npos);
    }
}
