#pragma once
// The loose linear sample the servo and platen tests consolidate (same sample, so their step
// counts compare).
#include <cstdint>

#include "viscodem/core/assembly.hpp"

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

} // namespace test_samples
