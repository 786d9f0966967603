#pragma once
// The loose linear sample the servo and platen tests consolidate (same sample, so their step
// counts compare), and the consolidation run and checks they share.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/core/assembly.hpp"
#include "viscodem/measure/stress.hpp"

namespace test_samples {

// Portable deterministic numbers (std:: distributions differ between standard libraries).
struct Lcg {
    std::uint64_t s;
    double next() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return double(s >> 11) * 0x1.0p-53;
    }
};

// nx * ny quartz discs of radius 0.8-1.0 mm on a loose grid inside a box with 0.2 mm gaps.
inline viscodem::Assembly loose_sample(int nx, int ny, std::uint64_t seed) {
    constexpr double r_max = 1e-3, rho = 2650.0;
    viscodem::Assembly a;
    Lcg rng{seed};
    const double h = 2.05 * r_max;
    for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix)
            a.add_disc({.center = {(ix + 0.5) * h, (iy + 0.5) * h},
                        .radius = r_max * (0.8 + 0.2 * rng.next()),
                        .density = rho});
    a.add_box_walls({-0.2e-3, -0.2e-3}, {nx * h + 0.2e-3, ny * h + 0.2e-3});
    return a;
}

// Burgers quartz pairs for the creeping sample that the servo and the platen tests both
// consolidate: Maxwell spring 1e7 N/m (the linear sample's), flow time C_m / K_m = 0.1 s,
// retardation time C_k / K_k = 1 ms, both far above the time step.
inline viscodem::Burgers::Params creeping_quartz_pairs() {
    viscodem::Burgers::Params b;
    b.normal = {1e7, 1e6, 5e6, 5e3};
    b.shear = {5e6, 5e5, 2.5e6, 2.5e3};
    b.friction = 0.5;
    return b;
}

struct ConsolidationOutcome {
    std::size_t steps = 0;
    bool stopped = false;
    double max_wall_stress = 0.0; // over every step and wall [Pa]
    viscodem::BoxStress final_stress;
    viscodem::StressTensor contact;
};

// Runs to ConsolidationStop at `target` [Pa] (or max_steps), with the extra observers.
template <class Sim, class... Obs>
ConsolidationOutcome consolidate(Sim& sim, double target, std::size_t max_steps, Obs&&... obs) {
    using namespace viscodem;
    ConsolidationOutcome o;
    ConsolidationStop stop({.target_stress = target});
    auto peak = [&](const Sim& s) {
        const auto w = wall_stresses(s.assembly().walls, s.assembly().thickness);
        o.max_wall_stress = std::max({o.max_wall_stress, w.bottom, w.right, w.top, w.left});
    };
    o.steps = sim.run_until(stop, max_steps, peak, obs...);
    o.stopped = o.steps < max_steps;
    const auto& a = sim.assembly();
    o.final_stress = wall_stresses(a.walls, a.thickness);
    o.contact = contact_stress(sim, box_geometry(a.walls).area());
    return o;
}

// Every wall within 0.5 % of the target, overshoot at most 5 %, the Love-Weber average against
// the walls within 2 % of the target (and its shear components, when asked).
inline void check_consolidated(const ConsolidationOutcome& o, double target, bool check_shear) {
    CHECK(o.stopped);
    for (double s :
         {o.final_stress.bottom, o.final_stress.right, o.final_stress.top, o.final_stress.left})
        CHECK(std::fabs(s - target) <= 0.005 * target);
    CHECK(o.max_wall_stress <= 1.05 * target);
    CHECK(std::fabs(o.contact.xx - o.final_stress.horizontal()) <= 0.02 * target);
    CHECK(std::fabs(o.contact.yy - o.final_stress.vertical()) <= 0.02 * target);
    if (check_shear) {
        CHECK(std::fabs(o.contact.xy) <= 0.02 * target);
        CHECK(std::fabs(o.contact.yx) <= 0.02 * target);
    }
}

} // namespace test_samples
