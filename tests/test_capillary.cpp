// Water bridges: every formula against its published closed form (references written out here,
// independently of the library), rupture, the touch-to-form hysteresis, and the work of the bridge
// force in the engine against a quadrature.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "viscodem/contact/capillary.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/contact/sum.hpp"
#include "viscodem/simulation.hpp"
#include "viscodem/simulation/capillary_bridges.hpp"

using namespace viscodem;
using namespace viscodem::capillary;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double r1 = 1.0e-3, r2 = 1.5e-3;      // [m]
constexpr double R = 2.0 * r1 * r2 / (r1 + r2); // harmonic-mean radius, 1.2 mm
constexpr double V = 1.0e-11;                   // [m^3], V/R^3 = 5.8e-3
constexpr double gam = 0.0728;                  // [N/m]
constexpr double theta_deg = 10.0;
const double th = theta_deg * pi / 180.0;

double rel(double a, double b) {
    return std::fabs(a - b) / std::fabs(b);
}

// ---- references, straight from the papers' formulas (docs/contact-laws.md, "Capillary")
// --------------------
double ref_willett(double s) {
    const double sp = (s / 2.0) * std::pow(R / V, 0.5);
    return 2.0 * pi * R * gam * std::cos(th) / (1.0 + 2.1 * sp + 10.0 * std::pow(sp, 2.0));
}
double ref_willett_numeric(double s) {
    // f_i = sum_j (c_ij0 + c_ij1 theta + c_ij2 theta^2) (ln V*)^j, Willett et al. 2000 appendix
    // as listed in Yade's ViscoelasticCapillarPM.cpp.
    static constexpr double c[4][4][3] = {{{-0.44507, 0.050832, -1.1466},
                                           {-0.1119, -0.000411, -0.1490},
                                           {-0.012101, -0.0036456, -0.01255},
                                           {-0.0005, -0.0003505, -0.00029076}},
                                          {{1.9222, -0.57473, -1.2918},
                                           {-0.0668, -0.1201, -0.22574},
                                           {-0.0013375, -0.0068988, -0.01137},
                                           {0.0, 0.0, 0.0}},
                                          {{1.268, -0.01396, -0.23566},
                                           {0.198, 0.092, -0.06418},
                                           {0.02232, 0.02238, -0.009853},
                                           {0.0008585, 0.001318, -0.00053}},
                                          {{-0.010703, 0.073776, -0.34742},
                                           {0.03345, 0.04543, -0.09056},
                                           {0.0018574, 0.004456, -0.006257},
                                           {0.0, 0.0, 0.0}}};
    const double lv = std::log(V / std::pow(R, 3.0));
    std::array<double, 4> f{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            f[i] += (c[i][j][0] + c[i][j][1] * th + c[i][j][2] * th * th) * std::pow(lv, j);
    const double sp = (s / 2.0) / std::sqrt(V / R);
    const double lnF =
        s == 0.0 ? f[0]
                 : f[0] - f[1] * std::exp(f[2] * std::log(sp) + f[3] * std::pow(std::log(sp), 2.0));
    return std::exp(lnF) * 2.0 * pi * R * gam;
}
double ref_lambert(double H) {
    if (H == 0.0) return 2.0 * pi * R * gam * std::cos(th);
    const double dsp = H / 2.0 * (-1.0 + std::sqrt(1.0 + 2.0 * V / (pi * R * H * H)));
    return 2.0 * pi * R * gam * std::cos(th) / (1.0 + H / (2.0 * dsp));
}
double ref_rabinovich(double H) {
    // H -> 0: alpha^2 = (H/R) sqrt(2V/(pi R H^2)) = sqrt(2V/(pi R^3)), the filling angle at touch
    const double alpha =
        H == 0.0 ? std::pow(2.0 * V / (pi * std::pow(R, 3.0)), 0.25)
                 : std::sqrt(H / R * (-1.0 + std::sqrt(1.0 + 2.0 * V / (pi * R * H * H))));
    return ref_lambert(H) + 2.0 * pi * R * gam * std::sin(alpha) * std::sin(th + alpha);
}
double ref_weigert(double a) {
    const double Ca = 1.0 + 6.0 * a / (2.0 * R), Ct = 1.0 + 1.1 * std::sin(th);
    const double beta = std::asin(std::pow(V / (0.12 * Ca * Ct * std::pow(2.0 * R, 3.0)), 0.25));
    const double rr1 = (2.0 * R * (1.0 - std::cos(beta)) + a) / (2.0 * std::cos(beta + th));
    const double rr2 = R * std::sin(beta) + rr1 * (std::sin(beta + th) - 1.0);
    const double dp = gam * (1.0 / rr1 - 1.0 / rr2);
    return pi / 4.0 * std::pow(2.0 * R, 2.0) * std::pow(std::sin(beta), 2.0) * dp +
           gam * pi * 2.0 * R * std::sin(beta) * std::sin(beta + th);
}
double ref_soulie(double s) {
    const double rmax = r2, vs = V / std::pow(rmax, 3.0);
    const double a = -1.1 * std::pow(vs, -0.53);
    const double b = (-0.148 * std::log(vs) - 0.96) * th * th - 0.0082 * std::log(vs) + 0.48;
    const double c = 0.0018 * std::log(vs) + 0.078;
    return pi * gam * std::sqrt(r1 * r2) * (c + std::exp(a * s / rmax + b));
}
double ref_lian() {
    return (1.0 + th / 2.0) * std::pow(V, 1.0 / 3.0);
}
double ref_willett_rupture() {
    const double vs = V / std::pow(R, 3.0);
    return (1.0 + th / 2.0) * (std::pow(vs, 1.0 / 3.0) + 0.1 * std::pow(vs, 2.0 / 3.0)) * R;
}

template <class F>
typename Capillary<F>::Params params(Rupture rupture = Rupture::lian) {
    return {.bridge_volume = V,
            .surface_tension = gam,
            .contact_angle_deg = theta_deg,
            .rupture = rupture};
}

// The law's attractive force at gap s between pebbles r1 and r2, with a bridge.
template <class F>
double law_force(double s) {
    ContactKinematics k;
    k.overlap = -s;
    k.radius_i = r1;
    k.radius_j = r2;
    const auto res = Capillary<F>::evaluate(params<F>(), {true}, k);
    REQUIRE(res.state.bridge);
    return -res.normal_force;
}

template <class F, class Ref>
void check_formula(Ref ref) {
    const double sc = ref_lian();
    for (double f : {0.0, 0.02, 0.1, 0.3, 0.6, 0.95}) {
        CAPTURE(F::name);
        CAPTURE(f);
        const double s = f * sc;
        CHECK(rel(law_force<F>(s), ref(s)) <= 1e-9);
        CHECK(ref(s) > 0.0);
    }
}
} // namespace

TEST_CASE("each formula matches its published closed form at several gaps (1e-9 relative)") {
    check_formula<Willett>(ref_willett);
    check_formula<WillettNumeric>(ref_willett_numeric);
    check_formula<Rabinovich>(ref_rabinovich);
    check_formula<Lambert>(ref_lambert);
    check_formula<Weigert>(ref_weigert);
    check_formula<Soulie>(ref_soulie);
    // At contact Willett's closed form and Lambert reduce to 2 pi R gamma cos(theta), and
    // Rabinovich is continuous at touch (its gap-0 value is the limit of small gaps).
    CHECK(rel(law_force<Willett>(0.0), 2.0 * pi * R * gam * std::cos(th)) <= 1e-12);
    CHECK(rel(law_force<Lambert>(0.0), 2.0 * pi * R * gam * std::cos(th)) <= 1e-12);
    CHECK(rel(law_force<Rabinovich>(1e-12), law_force<Rabinovich>(0.0)) <= 1e-6);
    CHECK(rel(law_force<Lambert>(1e-12), law_force<Lambert>(0.0)) <= 1e-6);
    CHECK(rel(law_force<WillettNumeric>(1e-12), law_force<WillettNumeric>(0.0)) <= 1e-6);
}

TEST_CASE("with_formula maps every config name; unknown names are refused by name") {
    for (std::string n :
         {"willett", "willett_numeric", "rabinovich", "lambert", "weigert", "soulie"}) {
        const std::string got = with_formula(n, [](auto f) { return std::string(f.name); });
        CHECK(got == n);
    }
    CHECK_THROWS_WITH_AS(with_formula("herminghaus", [](auto) { return 0; }),
                         doctest::Contains("unknown capillary formula 'herminghaus'"), input_error);
    CHECK_THROWS_WITH_AS(parse_rupture("fisher"),
                         doctest::Contains("unknown capillary rupture distance 'fisher'"),
                         input_error);
}

TEST_CASE("bad parameters are refused naming the field and the value") {
    auto p = params<Willett>();
    p.bridge_volume = -1e-12;
    CHECK_THROWS_WITH_AS(Capillary<>::validate(p), doctest::Contains("bridge_volume"), input_error);
    p = params<Willett>();
    p.contact_angle_deg = 90.0;
    CHECK_THROWS_WITH_AS(Capillary<>::validate(p),
                         doctest::Contains("contact_angle_deg must be in [0, 90), got 90"),
                         input_error);
    p.contact_angle_deg = -1.0;
    CHECK_THROWS_AS(Capillary<>::validate(p), input_error);
    p = params<Willett>();
    p.surface_tension = 0.0;
    CHECK_THROWS_WITH_AS(Capillary<>::validate(p), doctest::Contains("surface_tension"),
                         input_error);
    CHECK_NOTHROW(Capillary<>::validate(params<Willett>()));
    // Weigert has no half-filling angle for a bridge larger than its fit allows.
    Bridge b{.gap = 0.0,
             .radius = 1e-4,
             .radius_1 = 1e-4,
             .radius_2 = 1e-4,
             .volume = 2e-12,
             .surface_tension = gam,
             .contact_angle = th};
    CHECK_THROWS_WITH_AS(Weigert::force(b), doctest::Contains("weigert"), input_error);
}

TEST_CASE("rupture distances of Lian and of Willett; the law's reach is the rupture distance") {
    CHECK(rel(rupture_distance(Rupture::lian, V, R, th), ref_lian()) <= 1e-12);
    CHECK(rel(rupture_distance(Rupture::willett, V, R, th), ref_willett_rupture()) <= 1e-12);
    for (Rupture rup : {Rupture::lian, Rupture::willett}) {
        CAPTURE(rupture_name(rup));
        const auto p = params<Willett>(rup);
        const double sc = rup == Rupture::lian ? ref_lian() : ref_willett_rupture();
        CHECK(rel(Capillary<>::reach(p, r1, r2), sc) <= 1e-12);
        ContactKinematics k;
        k.radius_i = r1;
        k.radius_j = r2;
        k.overlap = -sc * (1.0 - 1e-9);
        auto res = Capillary<>::evaluate(p, {true}, k);
        CHECK(res.state.bridge);
        CHECK(res.normal_force < 0.0);
        k.overlap = -sc;
        res = Capillary<>::evaluate(p, {true}, k);
        CHECK_FALSE(res.state.bridge);
        CHECK(res.normal_force == 0.0);
    }
}

TEST_CASE("walls count as a pebble of the same radius; the 2D policy scales by t/(2R)") {
    const auto p = params<Willett>();
    ContactKinematics k;
    k.radius_i = r1;
    k.radius_j = 0.0; // a wall
    k.overlap = 0.0;
    CHECK(rel(-Capillary<>::evaluate(p, {}, k).normal_force, 2.0 * pi * r1 * gam * std::cos(th)) <=
          1e-12);
    auto q = p;
    q.two_d = TwoD::spheres_along_thickness;
    k.radius_j = r2;
    k.thickness = 0.01;
    CHECK(rel(-Capillary<>::evaluate(q, {}, k).normal_force,
              2.0 * pi * R * gam * std::cos(th) * 0.01 / (2.0 * R)) <= 1e-12);
    // Yade's choice: no bridge attraction while the surfaces overlap.
    q = p;
    q.attract_when_overlapping = false;
    k.overlap = 1e-6;
    const auto res = Capillary<>::evaluate(q, {}, k);
    CHECK(res.normal_force == 0.0);
    CHECK(res.state.bridge);
}

TEST_CASE("viscous bridge: normal and tangential dashpots of LIGGGHTS, dissipation c v^2 dt") {
    auto p = params<Willett>();
    p.viscosity = 1e-3;
    ContactKinematics k;
    k.radius_i = r1;
    k.radius_j = r2;
    k.overlap = -2e-5;
    k.overlap_rate = -0.01; // separating
    k.tangential_velocity = 0.02;
    k.dt = 1e-6;
    const auto res = Capillary<>::evaluate(p, {true}, k);
    const double rr = r1 * r2 / (r1 + r2);
    const double cn = 6.0 * pi * 1e-3 * rr * rr / 2e-5;
    const double ct = (8.0 / 15.0 * std::log(rr / 2e-5) + 0.9588) * 6.0 * pi * 1e-3 * rr;
    CHECK(rel(res.normal_force, -ref_willett(2e-5) + cn * -0.01) <= 1e-12);
    CHECK(rel(res.tangential_force, ct * 0.02) <= 1e-12);
    CHECK(rel(res.dissipated, (cn * 1e-4 + ct * 4e-4) * 1e-6) <= 1e-12);
    // Below the minimum separation the dashpot saturates at s' = 0.01 R*.
    k.overlap = 1e-7;
    const auto close = Capillary<>::evaluate(p, {true}, k);
    CHECK(rel(close.normal_force - (-ref_willett(0.0)), 6.0 * pi * 1e-3 * rr / 0.01 * -0.01) <=
          1e-12);
}

namespace {
// Two kinematic discs: pebble 1 is moved to each gap in turn (one step per gap); returns the
// attractive force on pebble 0 at each gap.
template <class Law>
std::vector<double> drive(const typename Law::Params& p, const std::vector<double>& gaps,
                          double start_gap) {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r1, .density = 1000.0, .phase = phase::water});
    a.add_disc({.center = {r1 + r2 + start_gap, 0.0},
                .radius = r2,
                .density = 1000.0,
                .phase = phase::quartz});
    a.make_kinematic(0);
    a.make_kinematic(1);
    const double dt = 1e-6;
    Simulation<Law> sim(a, {p}, {.time_step = dt, .log = nullptr});
    std::vector<double> out;
    double gap = start_gap;
    for (double g : gaps) {
        sim.assembly().body_velocity[1] = {(g - gap) / dt, 0.0};
        sim.step();
        gap = sim.assembly().body_position[1].x - r1 - r2;
        out.push_back(sim.assembly().body_force[0].x); // attraction pulls pebble 0 towards +x
    }
    return out;
}
} // namespace

TEST_CASE("hysteresis in the engine: dry approach, bridge on touch, force until rupture, no "
          "bridge again without a new touch") {
    const auto p = params<Willett>();
    const double sc = ref_lian();
    std::vector<double> gaps;
    // a touch is a slight overlap, so rounding of the positions cannot leave a 1e-19 m gap
    for (double f : {0.9, 0.5, 0.1, -1e-3, 0.1, 0.5, 0.9, 0.999, 1.001, 0.5, 0.1, -1e-3, 0.5})
        gaps.push_back(f * sc);
    const auto f = drive<Capillary<>>(p, gaps, 1.2 * sc);
    // approach: within reach, but dry
    CHECK(f[0] == 0.0);
    CHECK(f[1] == 0.0);
    CHECK(f[2] == 0.0);
    // touch: the bridge forms; retraction: the Willett force at each gap (gap from positions)
    for (int n : {3, 4, 5, 6, 7}) {
        CAPTURE(n);
        CHECK(rel(f[n], ref_willett(std::fmax(gaps[n], 0.0))) <= 1e-6);
    }
    CHECK(f[8] == 0.0);                          // ruptured
    CHECK(f[9] == 0.0);                          // back within reach, dry
    CHECK(f[10] == 0.0);                         // still dry
    CHECK(rel(f[11], ref_willett(0.0)) <= 1e-9); // a new touch: a new bridge
    CHECK(rel(f[12], ref_willett(gaps[12])) <= 1e-6);
}

namespace {
double simpson(auto f, double a, double b, int n) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int k = 1; k < n; ++k) s += f(a + k * h) * (k % 2 ? 4.0 : 2.0);
    return s * h / 3.0;
}
} // namespace

TEST_CASE("work of the bridge force over a retraction equals the integral of F ds (1e-3)") {
    const double t = 1.0;
    SUBCASE("a wall pulled away from a held disc: the engine's wall work") {
        const auto p = params<Willett>();
        const double sc = Capillary<>::reach(p, r1, 0.0);
        const double v = 0.01, n_steps = 2e4, dt = sc / v / n_steps;
        Assembly a;
        a.thickness = t;
        a.add_disc({.center = {0.0, r1 - 2.0 * v * dt}, .radius = r1, .density = 1000.0});
        a.make_kinematic(0);
        a.add_wall({.a = {-1.0, 0.0}, .b = {1.0, 0.0}, .velocity = {0.0, -v}});
        Simulation<Capillary<>> sim(a, {p}, {.time_step = dt, .log = nullptr});
        std::size_t steps = 0, broken_at = 0;
        while (steps < 2 * std::size_t(n_steps)) {
            sim.step();
            ++steps;
            if (sim.assembly().walls[0].contact_count == 0 && broken_at == 0) broken_at = steps;
            if (broken_at && steps > broken_at + 10) break;
        }
        const double quad = simpson(
            [&](double s) { return Capillary<>::bridge_force(p, s, r1, 0.0, t); }, 0.0, sc, 20000);
        CAPTURE(quad);
        CHECK(rel(sim.energy_ledger().wall_work, quad) <= 1e-3);
        CHECK(rel(sim.assembly().walls[0].work, quad) <= 1e-3);
        // it broke at the rupture distance, to one step of travel
        const double gap_at_break = v * dt * (double(broken_at) - 2.0);
        CHECK(gap_at_break >= sc - 1e-12);
        CHECK(gap_at_break <= sc + v * dt + 1e-12);
    }
    SUBCASE("a free disc leaving a held one: the kinetic energy it loses") {
        for (auto rup : {Rupture::lian, Rupture::willett}) {
            CAPTURE(rupture_name(rup));
            const auto p = params<Rabinovich>(rup);
            const double sc = Capillary<Rabinovich>::reach(p, r1, r2);
            const double v0 = 0.05, dt = sc / v0 / 2e4;
            Assembly a;
            a.add_disc({.center = {0.0, 0.0}, .radius = r1, .density = 1000.0});
            // starts touching (overlap 2 v0 dt), so the bridge forms at the first step
            a.add_disc({.center = {r1 + r2 - 2.0 * v0 * dt, 0.0},
                        .radius = r2,
                        .density = 1000.0,
                        .velocity = {v0, 0.0}});
            a.make_kinematic(0);
            Simulation<Capillary<Rabinovich>> sim(a, {p}, {.time_step = dt, .log = nullptr});
            const double m = sim.assembly().body_mass[1];
            while (sim.assembly().body_position[1].x - r1 - r2 < 1.2 * sc) sim.step();
            const double v1 = sim.assembly().body_velocity[1].x;
            const double quad = simpson(
                [&](double s) { return Capillary<Rabinovich>::bridge_force(p, s, r1, r2, 1.0); },
                0.0, sc, 20000);
            CHECK(rel(0.5 * m * (v0 * v0 - v1 * v1), quad) <= 1e-3);
            CHECK(sim.energy_ledger().contact_dissipation == 0.0);
        }
    }
}

TEST_CASE("share_water: the total volume is shared over the touching contacts") {
    Assembly a;
    // A row of four touching water discs on a wall: 3 pairs + 4 wall contacts = 7 bridges.
    for (int n = 0; n < 4; ++n)
        a.add_disc({.center = {(2.0 * r1 - 1e-7) * n, r1 - 1e-7},
                    .radius = r1,
                    .density = 1000.0,
                    .phase = phase::water});
    a.add_disc({.center = {10.0 * r1, 3.0 * r1},
                .radius = r1,
                .density = 1000.0,
                .phase = phase::water}); // apart: no bridge
    for (std::size_t b = 0; b < a.body_count(); ++b) a.make_kinematic(b);
    a.add_wall({.a = {-1.0, 0.0}, .b = {1.0, 0.0}});
    using Law = Sum<Linear, Capillary<>>;
    Law::Params p{.first = {.normal_stiffness = 1e6}, .second = params<Willett>()};
    Simulation<Law> sim(a, {p}, {.time_step = 1e-6, .log = nullptr});
    CHECK(count_bridges<0>(sim) == 7);
    CHECK(share_water<0>(sim, 7e-11) == 7);
    CHECK(rel(sim.params<0>().second.bridge_volume, 1e-11) <= 1e-15);
    sim.step();
    CHECK(count_bridges<0>(sim) == 7);
    CHECK_THROWS_AS(share_water<0>(sim, -1.0), input_error);
}

TEST_CASE("a bridge beside a damped spring leaves the critical time step of the spring alone") {
    // Sum forwards the spring's damping_ratio hook: without it the dashpot (beta_n = 0.5) was
    // invisible to the critical step of Sum<Linear, Capillary<>>, 1.62 x that of Linear alone.
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 2650.0});
    a.add_disc({.center = {2e-3, 0.0}, .radius = 1e-3, .density = 2650.0});
    const Linear::Params spring{.normal_stiffness = 1e6, .normal_damping_ratio = 0.5};
    const Params bridge{.bridge_volume = 1e-12, .surface_tension = 0.072, .contact_angle_deg = 10};
    const Simulation<Linear> alone(a, {spring}, {.time_step = 1e-9, .log = nullptr});
    const Simulation<Sum<Linear, Capillary<>>> wet(a, {{spring, bridge}},
                                                   {.time_step = 1e-9, .log = nullptr});
    CHECK(wet.critical_time_step() == doctest::Approx(alone.critical_time_step()).epsilon(1e-12));
    // The damped step is shorter than the undamped one by sqrt(1 + z^2) - z = 0.618.
    const Simulation<Linear> undamped(a, {Linear::Params{.normal_stiffness = 1e6}},
                                      {.time_step = 1e-9, .log = nullptr});
    CHECK(alone.critical_time_step() ==
          doctest::Approx(0.618034 * undamped.critical_time_step()).epsilon(1e-5));
}
