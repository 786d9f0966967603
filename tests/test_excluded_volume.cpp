// ExcludedVolume<Burgers> (a bitumen disc keeps its area) against closed forms: the lens area and
// its chord against quadrature, the per-disc pressure over each contact's chord through the
// engine, a shear at constant volume that meets only a second-order bulk force, creep under a
// constant force that stops where the bulk spring engages (Laplace inversion of Burgers in
// parallel with the linearised bulk spring), the law unchanged below the budget, and the energy
// books of a compressed packing.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <complex>
#include <vector>

#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/excluded_volume.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
using Bitumen = ExcludedVolume<Burgers>;
// The verification element of docs/burgers.md (contact level, N/m and N s/m).
constexpr BurgersElement ref{1e6, 5e5, 4e5, 2e4};
constexpr double bulk = 5e5; // K_b t [N/m]

Bitumen::Params params(double friction = 0.3, double bulk_stiffness = bulk) {
    Burgers::Params b{.normal = ref, .shear = ref, .friction = friction};
    return {b, bulk_stiffness};
}

/// Lens area of two discs by quadrature, independent of the closed form: at height y the discs'
/// chords overlap over [x_j(y), x_i(y)]; y = c sin(theta) over the half chord c where the circles
/// cross (Simpson in theta: smooth at the ends).
double lens_by_quadrature(double ov, double ri, double rj) {
    const double d = ri + rj - ov;
    const double x = (d * d + ri * ri - rj * rj) / (2.0 * d);
    const double c = std::sqrt(ri * ri - x * x);
    const int n = 2000;
    const double h = std::numbers::pi / n;
    double sum = 0.0;
    for (int k = 0; k <= n; ++k) {
        const double th = -0.5 * std::numbers::pi + k * h, y = c * std::sin(th);
        const double xi = std::sqrt(std::max(0.0, ri * ri - y * y));     // disc i's right edge
        const double xj = d - std::sqrt(std::max(0.0, rj * rj - y * y)); // disc j's left edge
        sum += (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0)) * std::max(0.0, xi - xj) * c *
               std::cos(th);
    }
    return sum * h / 3.0;
}

/// A disc of radius r at the origin and neighbours of radius r at the given directions,
/// overlapping it by `overlap`; every body kinematic.
Assembly star(double r, double overlap, const std::vector<Vec2>& directions) {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 1000.0, .phase = phase::bitumen});
    for (const Vec2& d : directions)
        a.add_disc({.center = (2.0 * r - overlap) * d, .radius = r, .density = 1000.0, .phase = 1});
    for (std::size_t b = 0; b < a.body_count(); ++b) a.make_kinematic(b);
    return a;
}

/// Normal force of every pair contact, compression positive, in list order.
template <class Sim>
std::vector<double> normal_forces(const Sim& sim) {
    std::vector<double> f;
    sim.for_each_contact([&](const ContactView& c) { f.push_back(-dot(c.force_on_i, c.normal)); });
    return f;
}
} // namespace

TEST_CASE("the lens area and its chord against quadrature and a finite difference (1e-6)") {
    for (const auto& [ri, rj] :
         {std::pair{1e-3, 1e-3}, std::pair{1e-3, 2.5e-3}, std::pair{3e-3, 1e-3}})
        for (double f : {1e-3, 0.02, 0.1, 0.5}) {
            const double ov = f * std::min(ri, rj);
            const detail::Lens l = detail::lens(ov, ri, rj);
            CAPTURE(ri);
            CAPTURE(rj);
            CAPTURE(ov);
            CHECK(l.area == rel_approx(lens_by_quadrature(ov, ri, rj)).epsilon(1e-6));
            const double h = 1e-6 * ov;
            const double fd =
                (detail::lens(ov + h, ri, rj).area - detail::lens(ov - h, ri, rj).area) / (2 * h);
            CHECK(l.chord == rel_approx(fd).epsilon(1e-6));
        }
    // Against a half-plane (r_j = 0): the circular segment of height d.
    const double r = 1e-3, d = 0.1 * r;
    const double segment = r * r * std::acos(1.0 - d / r) - (r - d) * std::sqrt(2 * r * d - d * d);
    CHECK(detail::lens(d, r, 0.0).area == rel_approx(segment).epsilon(1e-12));
    CHECK(detail::lens(d, r, 0.0).chord ==
          rel_approx(2.0 * std::sqrt(2 * r * d - d * d)).epsilon(1e-12));
    // One disc inside the other: the small disc's area, no chord.
    CHECK(detail::lens(2.5e-3, 1e-3, 2e-3).area ==
          rel_approx(std::numbers::pi * 1e-6).epsilon(1e-12));
    CHECK(detail::lens(0.0, 1e-3, 1e-3).area == 0.0);
}

TEST_CASE("each contact carries its discs' pressures over its chord") {
    // The centre disc has four neighbours; budgets: the centre its as-built shared area, the
    // neighbours none. Squeezing it isotropically by d per contact: S - B = 4 (L(ov0 + d) -
    // L(ov0)), its pressure K_b (S - B) / (pi r^2), and each contact carries that pressure times
    // K_b t's chord L'(ov0 + d) beside the Burgers element's force.
    // The overlaps are past the onset d_s = 0.02 R* = 1e-5 m, where the measure is the lens.
    const double r = 1e-3, ov0 = 5e-5, d = 2e-6, dt = 1e-6;
    const std::vector<Vec2> dirs{{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    Simulation<Bitumen> sim(star(r, ov0, dirs), {params()}, {.time_step = dt, .log = nullptr});
    std::vector<double> budget = sim.current_overlap_sums();
    const double lens0 = lens_by_quadrature(ov0, r, r);
    CHECK(budget[0] == rel_approx(4.0 * lens0).epsilon(1e-6));
    CHECK(budget[1] == rel_approx(lens0).epsilon(1e-6));
    for (std::size_t p = 1; p < budget.size(); ++p) budget[p] = -1.0;
    sim.set_overlap_budgets(budget);
    // Every contact starts engaged and stress-free at its overlap (as set_as_built_references).
    auto& L = sim.contacts_mutable<0>();
    for (auto& s : L.state) s = {.overlap = ov0, .engaged = true};
    for (std::size_t k = 1; k <= 4; ++k) sim.assembly().body_velocity[k] = -(d / dt) * dirs[k - 1];
    sim.step();
    for (std::size_t k = 1; k <= 4; ++k) sim.assembly().body_velocity[k] = {};
    const std::vector<double> f = normal_forces(sim);
    REQUIRE(f.size() == 4);
    // The Burgers part after one central step of a ramp d over dt (its own update, independent
    // of the bulk term), and the bulk part from the closed-form lens.
    const burgers::ElementStep n = burgers::advance(ref, BurgersScheme::central, {}, d, dt);
    const detail::Lens now = detail::lens(ov0 + d, r, r);
    const double excess = 4.0 * (now.area - detail::lens(ov0, r, r).area);
    const double area = std::numbers::pi * r * r;
    for (double x : f)
        CHECK(x == rel_approx(n.next.force + bulk * now.chord * excess / area).epsilon(1e-9));
    // The stored energy holds the disc's 1/2 K_b t (S - B)^2 / A beside the springs.
    const double springs = 4.0 * burgers::element_energy(ref, n.next);
    CHECK(sim.stored_energy() ==
          rel_approx(springs + 0.5 * bulk * excess * excess / area).epsilon(1e-9));
}

TEST_CASE("a shear at constant volume meets only a second-order bulk force") {
    // Pure shear of the star: the x neighbours close by d, the y neighbours open by d. The
    // centre's shared area grows only by 2 (L(ov0 + d) + L(ov0 - d) - 2 L(ov0)) ~ 2 L'' d^2 (the
    // lens is convex in the overlap), so every contact carries that small pressure over its
    // chord; a per-contact spring would have resisted the closing pair with K_b t L'^2 d / A,
    // 25 x more here (the ratio is about d / ov0).
    const double r = 1e-3, ov0 = 5e-5, d = 2e-6, dt = 1e-6;
    const std::vector<Vec2> dirs{{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    Simulation<Bitumen> sim(star(r, ov0, dirs), {params()}, {.time_step = dt, .log = nullptr});
    std::vector<double> budget = sim.current_overlap_sums();
    for (std::size_t p = 1; p < budget.size(); ++p) budget[p] = -1.0;
    sim.set_overlap_budgets(budget);
    auto& L = sim.contacts_mutable<0>();
    for (auto& s : L.state) s = {.overlap = ov0, .engaged = true};
    for (std::size_t k = 1; k <= 4; ++k) {
        const double sign = k % 2 == 1 ? 1.0 : -1.0; // x closes, y opens
        sim.assembly().body_velocity[k] = -(sign * d / dt) * dirs[k - 1];
    }
    sim.step();
    const std::vector<double> f = normal_forces(sim);
    REQUIRE(f.size() == 4);
    const detail::Lens closing_lens = detail::lens(ov0 + d, r, r);
    const detail::Lens opening_lens = detail::lens(ov0 - d, r, r);
    const double area = std::numbers::pi * r * r;
    const double strain =
        2.0 * (closing_lens.area + opening_lens.area - 2.0 * detail::lens(ov0, r, r).area) / area;
    REQUIRE(strain > 0.0);
    const double closing = burgers::advance(ref, BurgersScheme::central, {}, d, dt).next.force +
                           bulk * closing_lens.chord * strain;
    const double opening = bulk * opening_lens.chord * strain; // the element lets go in tension
    int closed = 0, opened = 0;
    for (double x : f) {
        if (x > 0.5 * closing) {
            CHECK(x == rel_approx(closing).epsilon(1e-9));
            ++closed;
        } else {
            CHECK(x == rel_approx(opening).epsilon(1e-9));
            ++opened;
        }
    }
    CHECK(closed == 2);
    CHECK(opened == 2);
    const double per_contact_spring = bulk * closing_lens.chord * closing_lens.chord * d / area;
    CHECK(bulk * closing_lens.chord * strain < 0.05 * per_contact_spring);
}

TEST_CASE("a contact enters its discs' sums smoothly: the measure and its slope are continuous") {
    const auto p = params();
    const double r = 1e-3, ds = Bitumen::onset(p, r, r);
    CHECK(ds == rel_approx(0.02 * 0.5 * r).epsilon(1e-12));
    CHECK(Bitumen::compaction_measure(p, 0.0, r, r) == 0.0);
    const detail::Lens at = detail::lens(ds, r, r);
    const detail::Lens below = Bitumen::smoothed_lens(p, ds * (1 - 1e-9), r, r);
    CHECK(Bitumen::compaction_measure(p, ds, r, r) == rel_approx(at.area).epsilon(1e-12));
    CHECK(below.area == rel_approx(at.area).epsilon(1e-8));
    CHECK(below.chord == rel_approx(at.chord).epsilon(1e-8));
    CHECK(Bitumen::compaction_measure(p, 3.0 * ds, r, r) ==
          rel_approx(detail::lens(3.0 * ds, r, r).area).epsilon(1e-12));
    // The share halves what each disc books.
    auto half = p;
    half.share = 0.5;
    CHECK(Bitumen::compaction_measure(half, 3.0 * ds, r, r) ==
          rel_approx(0.5 * Bitumen::compaction_measure(p, 3.0 * ds, r, r)).epsilon(1e-15));
    // The force a compacted disc puts on a contact rises from 0 as the contact closes.
    ContactKinematics k;
    k.radius_i = k.radius_j = r;
    k.compaction_i = 1e-9; // [m^2]
    k.dt = 1e-6;
    const double strain = 1e-9 / (std::numbers::pi * r * r);
    double previous = 0.0;
    for (double ov : {0.1 * ds, 0.5 * ds, 0.9 * ds}) {
        k.overlap = ov;
        const double f = Bitumen::bulk_force(p, k);
        CHECK(f > previous);
        CHECK(f <= bulk * strain * at.chord * (1.0 + 1e-12));
        previous = f;
    }
    k.overlap = 2.0 * ds;
    CHECK(Bitumen::bulk_force(p, k) ==
          rel_approx(bulk * strain * detail::lens(2.0 * ds, r, r).chord).epsilon(1e-12));
}

TEST_CASE("below its budget the law is the Burgers law, value for value") {
    Burgers::State s{.overlap = 1e-5, .engaged = true};
    Burgers::State e = s;
    const auto p = params();
    for (int i = 0; i < 200; ++i) {
        ContactKinematics k;
        k.overlap = 1e-5 + 1e-6 * std::sin(0.05 * i); // the disc's sum never passes its budget
        k.tangential_velocity = 1e-3 * std::cos(0.05 * i);
        k.dt = 1e-5;
        const auto a = Bitumen::evaluate(p, s, k);
        const auto b = Burgers::evaluate(p.inner, e, k);
        CHECK(a.normal_force == b.normal_force);
        CHECK(a.tangential_force == b.tangential_force);
        CHECK(a.dissipated == b.dissipated);
        s = a.state;
        e = b.state;
    }
}

TEST_CASE("creep under a constant force stops where the bulk spring engages (0.2 %)") {
    // A bitumen disc pressed by gravity (F = m g) onto a fixed disc, its only contact: the
    // contact is the Burgers element in parallel with the bulk spring from the first step,
    // linearised about the as-built overlap: k_b = K_b t L'(ov0)^2 / A (the creep moves the
    // overlap by 0.2 % of ov0, so the lens' curvature changes k_b by 0.1 %). Massless closed
    // form, x(s) = F P(s) / (s Q(s)) with K_B(s) = K_m C_m s (K_k + C_k s) / P(s) and
    // Q(s) = K_m C_m s (K_k + C_k s) + k_b P(s): x(t) = F [1 / k_b + sum_i P(s_i) exp(s_i t) /
    // (s_i Q'(s_i))] over the two roots of Q. Where a bare Burgers element creeps at F / C_m
    // for ever, this one stops at F / k_b. The disc starts in the closed form's state at 0+
    // (x0 = F / (K_m + k_b) on the Maxwell spring and the bulk spring): a disc released from
    // x = 0 would ring about it for the whole run, the element's dashpots being in series.
    const double km = ref.maxwell_stiffness, cm = ref.maxwell_viscosity;
    const double kk = ref.kelvin_stiffness, ck = ref.kelvin_viscosity;
    const double r = 1e-3, ov0 = 5e-5, force = 0.5, dt = 2e-6; // past the onset 1e-5 m
    const double bulk_t = 1e8;                                 // K_b t [N/m]
    const double chord = detail::lens(ov0, r, r).chord;
    const double bulk = bulk_t * chord * chord / (std::numbers::pi * r * r); // the shadow's k_b
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 1000.0, .phase = phase::bitumen});
    const double x0 = force / (km + bulk);
    a.add_disc({.center = {0.0, 2.0 * r - ov0 - x0}, .radius = r, .density = 1000.0, .phase = 1});
    a.make_kinematic(0);
    const double m = a.body_mass[1];
    Simulation<Bitumen> sim(a, {params(std::numeric_limits<double>::infinity(), bulk_t)},
                            {.time_step = dt, .gravity = {0.0, -force / m}, .log = nullptr});
    sim.set_overlap_budgets({-1.0, Bitumen::compaction_measure(sim.params<0>(), ov0, r, r)});
    sim.contacts_mutable<0>().state[0] = {
        .overlap = ov0 + x0, .normal_force = km * x0, .engaged = true};
    // P(s) = p2 s^2 + p1 s + p0 and Q(s) = q2 s^2 + q1 s + q0.
    const double p2 = cm * ck, p1 = cm * kk + km * ck + km * cm, p0 = km * kk;
    const double q2 = km * cm * ck + bulk * p2, q1 = km * cm * kk + bulk * p1, q0 = bulk * p0;
    const double disc = std::sqrt(q1 * q1 - 4.0 * q2 * q0);
    const double roots[2] = {(-q1 + disc) / (2.0 * q2), (-q1 - disc) / (2.0 * q2)};
    const auto closed_form = [&](double t) {
        double x = 1.0 / bulk;
        for (double s : roots)
            x += (p2 * s * s + p1 * s + p0) * std::exp(s * t) / (s * (2.0 * q2 * s + q1));
        return force * x;
    };
    CHECK(closed_form(0.0) == rel_approx(force / (km + bulk)).epsilon(1e-9));
    double worst = 0.0;
    const int steps = int(std::lround(3.0 / dt));
    for (int i = 1; i <= steps; ++i) {
        sim.step();
        const double t = sim.time();
        if (i % 500 != 0) continue;
        const double x = 2.0 * r - sim.assembly().body_position[1].y - ov0;
        worst = std::fmax(worst, std::fabs(x - closed_form(t)) / closed_form(t));
    }
    CAPTURE(worst);
    CHECK(worst < 2e-3);
    // Where it heads: F / k_b (its slow rate 0.36 / s), where a bare element would creep on at
    // F / C_m; by 20 s the closed form is within 1e-3 of it.
    CHECK(closed_form(20.0) == rel_approx(force / bulk).epsilon(1e-3));
    CHECK(roots[0] < 0.0);
    CHECK(roots[1] < roots[0]);
}

TEST_CASE("a packing of bitumen discs squeezed by a wall: work = stored + dissipated") {
    // Discs on a square lattice overlapping as built, their budgets the as-built sums; the top
    // wall pushes in at a constant speed by a tenth of a radius (the side walls fixed: the
    // packing must lose volume), then holds while the Burgers elements relax. The ledger must
    // close to the scheme's accuracy (seen: 1e-5 of the work).
    const double r = 1e-3, pitch = 2.0 * r * (1.0 - 0.02);
    const int nx = 5, ny = 5;
    Assembly a;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            a.add_disc({.center = {r + i * pitch, r + j * pitch},
                        .radius = r,
                        .density = 1000.0,
                        .phase = phase::bitumen});
    const Vec2 upper{2.0 * r + (nx - 1) * pitch, 2.0 * r + (ny - 1) * pitch};
    a.add_box_walls({0.0, 0.0}, upper);
    using Laws = ByPhase<Rule<phase::bitumen, phase::bitumen, Bitumen>,
                         Rule<phase::any, phase::wall, Linear>>;
    const Linear::Params wall{.normal_stiffness = 1e6, .normal_damping_ratio = 0.2};
    const double dt = 5e-6;
    Simulation<Laws, Leapfrog, PrescribedWalls> sim(
        a, {params(), wall}, {.time_step = dt, .max_initial_overlap = 0.05, .log = nullptr});
    std::vector<double> budget = sim.current_overlap_sums();
    sim.set_overlap_budgets(budget);
    auto& L = sim.contacts_mutable<0>();
    const Assembly& as = sim.assembly();
    for (std::size_t k = 0; k < L.i.size(); ++k) {
        const double ov = as.pebble_radius[L.i[k]] + as.pebble_radius[L.j[k]] -
                          norm(as.pebble_position[L.j[k]] - as.pebble_position[L.i[k]]);
        if (ov > 0.0) L.state[k] = {.overlap = ov, .engaged = true};
    }
    const double e0 = sim.stored_energy();
    const int push = 2000, hold = 2000; // 0.01 m/s x 2000 dt = 0.1 r
    for (int i = 0; i < push + hold; ++i) {
        sim.assembly().walls[2].velocity = i < push ? Vec2{0.0, -0.01} : Vec2{};
        sim.step();
    }
    double work = 0.0;
    for (const Wall& w : sim.assembly().walls) work += w.work;
    const double stored = sim.stored_energy() - e0 + sim.assembly().kinetic_energy();
    const double dissipated = sim.energy_ledger().contact_dissipation;
    CAPTURE(work);
    CAPTURE(stored);
    CAPTURE(dissipated);
    REQUIRE(work > 0.0);
    // The bulk term stores energy (the discs are pressed past their budgets).
    CHECK(stored > 0.05 * work);
    CHECK(std::fabs(work - stored - dissipated) < 1e-4 * work);
}

TEST_CASE("bad parameters are refused with the key and the value") {
    auto p = params();
    p.share = 1.5;
    CHECK_THROWS_WITH_AS(Bitumen::validate(p),
                         doctest::Contains("share must be in (0, 1], got 1.5"), input_error);
    p.share = 1.0;
    p.bulk_stiffness = 0.0;
    CHECK_THROWS_WITH_AS(Bitumen::validate(p),
                         doctest::Contains("excluded volume bulk_stiffness [N/m]"), input_error);
    p.bulk_stiffness = -1.0;
    CHECK_THROWS_WITH_AS(Bitumen::validate(p), doctest::Contains("-1"), input_error);
    Simulation<Bitumen> sim(star(1e-3, 1e-5, {{1, 0}}), {params()},
                            {.time_step = 1e-6, .log = nullptr});
    CHECK_THROWS_WITH_AS(sim.set_overlap_budgets({1.0}), doctest::Contains("1 given for 2 pebbles"),
                         input_error);
    CHECK_THROWS_WITH_AS(sim.set_overlap_budgets({0.0, std::nan("")}),
                         doctest::Contains("pebble 1 is not finite"), input_error);
}
