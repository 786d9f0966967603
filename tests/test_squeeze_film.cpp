// SqueezeFilm against the Reynolds lubrication closed form: two discs that approach through a
// Newtonian film under a constant force, h(t) = (h0^(-1/2) + C t / 2)^(-2); the film at and
// below its minimum gap; dry pairs; bad input.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "viscodem/contact/squeeze_film.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
// A Newtonian film of viscosity 1 Pa s: the Burgers springs so stiff (G1, G2 = 1 GPa) that
// the element is its Maxwell dashpot eta1 (the Kelvin unit's share is F / (g G2) ~ 1e-12 m).
constexpr double eta = 1.0;
SqueezeFilm::Params newtonian(double series_stiffness) {
    return {.material = {1e9, eta, 1e9, 1e4},
            .min_gap = 1e-7,
            .cutoff_ratio = 0.1,
            .series_stiffness = series_stiffness,
            .scheme = BurgersScheme::exact};
}
} // namespace

TEST_CASE("two discs approach through a film under a constant force as Reynolds says (0.5 %)") {
    // Disc 0 fixed, disc 1 pressed onto it by gravity (F = m g = 1 N per t = 1 m); equal radii,
    // R* = r / 2. The thin-film force g(h) eta V with g = 3 sqrt(2) pi t (R*/h)^(3/2) gives
    // dh/dt = -C h^(3/2), C = F / (3 sqrt(2) pi eta t R*^(3/2)), so
    //   h(t) = (h0^(-1/2) + C t / 2)^(-2).
    // h is the film's thickness: the geometric gap plus the series spring's share F / k_s. The
    // disc starts at the film's steady force (no start-up transient to wait out) at h0 = R*/20,
    // and the run follows it until the gap has closed to a quarter of that (0.8 s).
    const double r = 1e-3, rs = 0.5 * r, force = 1.0, ks = 1e7, dt = 5e-6;
    const double h0 = 0.05 * rs;
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r, .density = 1000.0});
    a.add_disc({.center = {0.0, 2.0 * r + h0 - force / ks}, .radius = r, .density = 1000.0});
    a.make_kinematic(0);
    const double m = a.body_mass[1];
    Simulation<SqueezeFilm> sim(a, {newtonian(ks)},
                                {.time_step = dt, .gravity = {0.0, -force / m}, .log = nullptr});
    sim.contacts_mutable<0>().state.at(0).film.force = force;
    const double c_rate =
        force / (3.0 * std::numbers::sqrt2 * std::numbers::pi * eta * 1.0 * rs * std::sqrt(rs));
    const auto closed_form = [&](double t) {
        const double s = 1.0 / std::sqrt(h0) + 0.5 * c_rate * t;
        return 1.0 / (s * s);
    };
    const double t_end = 2.0 / (std::sqrt(h0) * c_rate); // h = h0 / 4
    double worst = 0.0, h = h0;
    const int steps = int(std::lround(t_end / dt));
    for (int i = 1; i <= steps; ++i) {
        sim.step();
        if (i % 1000 != 0 && i != steps) continue;
        h = sim.assembly().body_position[1].y - 2.0 * r + force / ks;
        worst = std::fmax(worst, std::fabs(h - closed_form(sim.time())) / closed_form(sim.time()));
    }
    CAPTURE(worst);
    CHECK(worst < 5e-3);
    CHECK(h == rel_approx(0.25 * h0).epsilon(0.005));
}

TEST_CASE("the film's force is g(h) eta V at a gap, and stays finite and repulsive below h_min") {
    const auto p = newtonian(1e12);
    const double r = 1e-3, rs = 0.5 * r, v = 1e-4, dt = 1e-5;
    SqueezeFilm::State s;
    ContactKinematics k;
    k.radius_i = k.radius_j = r;
    k.dt = dt;
    k.overlap_rate = v;
    // Held at one gap for many Maxwell times of the film (c / k_s), the force settles on the
    // dashpot's c V.
    for (double gap : {0.05 * rs, 1e-6, p.min_gap, 0.3 * p.min_gap, 0.0, -0.5 * p.min_gap}) {
        k.overlap = -gap;
        s = {};
        double f = 0.0;
        for (int i = 0; i < 200; ++i) {
            const auto res = SqueezeFilm::evaluate(p, s, k);
            s = res.state;
            s.overlap = k.overlap; // the gap held: the approach comes from overlap_rate alone
            s.started = false;
            f = res.normal_force;
            REQUIRE(std::isfinite(f));
        }
        const double h = std::max(gap + f / p.series_stiffness, p.min_gap);
        CAPTURE(gap);
        CHECK(f > 0.0);
        CHECK(f == rel_approx(SqueezeFilm::geometry_factor(rs, h, 1.0) * eta * v).epsilon(1e-6));
    }
    // Below the minimum the coefficients are those of h_min: the same force at every thinner gap.
    const auto settled = [&](double gap) {
        SqueezeFilm::State st;
        k.overlap = -gap;
        double f = 0.0;
        for (int i = 0; i < 200; ++i) {
            const auto res = SqueezeFilm::evaluate(p, st, k);
            st = res.state;
            st.started = false;
            f = res.normal_force;
        }
        return f;
    };
    CHECK(settled(0.2 * p.min_gap) == settled(-p.min_gap));
}

TEST_CASE("pairs marked dry, and disabled films, carry nothing") {
    auto p = newtonian(1e7);
    ContactKinematics k;
    k.radius_i = k.radius_j = 1e-3;
    k.dt = 1e-5;
    k.overlap = -1e-6;
    k.overlap_rate = 1e-3;
    SqueezeFilm::State dry;
    SqueezeFilm::set_dry(dry);
    const auto a = SqueezeFilm::evaluate(p, dry, k);
    CHECK(a.normal_force == 0.0);
    CHECK(a.state.dry);
    p.enabled = false;
    CHECK(SqueezeFilm::reach(p, 1e-3, 1e-3) == 0.0);
    CHECK(SqueezeFilm::evaluate(p, {}, k).normal_force == 0.0);
}

TEST_CASE("bad film parameters are refused with the key and the value") {
    const auto refused = [](SqueezeFilm::Params p, const char* what) {
        CHECK_THROWS_WITH_AS(SqueezeFilm::validate(p), doctest::Contains(what), input_error);
    };
    auto p = newtonian(1e7);
    p.min_gap = 0.0;
    refused(p, "squeeze film min_gap [m]");
    p = newtonian(1e7);
    p.min_gap = -1e-7;
    refused(p, "-1e-07");
    p = newtonian(1e7);
    p.material.maxwell_viscosity = 0.0;
    refused(p, "squeeze film eta1 (viscosity) [Pa s]");
    p = newtonian(1e7);
    p.material.maxwell_viscosity = -2.0;
    refused(p, "-2");
    p = newtonian(-1.0);
    refused(p, "squeeze film series_stiffness [N/m]");
    p = newtonian(1e7);
    p.material.maxwell_viscosity = std::numeric_limits<double>::quiet_NaN();
    refused(p, "squeeze film eta1");
}
