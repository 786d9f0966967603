#pragma once
// Area covered by one set of phases and by no pebble of another, counted on a grid: how much
// room the bitumen discs really take once their overlaps with each other and with the grains are
// left out (a disc assembly's mass stays constant while the area it covers can vanish into
// overlaps).
//
//   const double a = covered_area(assembly, lower, upper, cell,
//       [](PhaseId p) { return p == phase::bitumen; },   // covered by one of these
//       [](PhaseId p) { return p != phase::bitumen; });  // and by none of these
//
// Each cell of side `cell` inside [lower, upper] counts when its centre lies in a disc of the
// first set and in none of the second; the result is the count times cell^2. The error is of
// order the perimeter times the cell: a cell of a tenth of the smallest radius resolves the
// area to about a percent, and equal grids compare two states of one sample far better than
// that (the same cells, the same discretisation error).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

template <class Covering, class Excluding>
double covered_area(const Assembly& a, Vec2 lower, Vec2 upper, double cell, Covering covering,
                    Excluding excluding) {
    require_positive("covered_area cell [m]", cell);
    require(upper.x > lower.x && upper.y > lower.y,
            detail::concat("covered_area: the box [", lower.x, ", ", upper.x, "] x [", lower.y,
                           ", ", upper.y, "] is empty"));
    const auto nx = std::size_t(std::ceil((upper.x - lower.x) / cell));
    const auto ny = std::size_t(std::ceil((upper.y - lower.y) / cell));
    require(nx * ny <= std::size_t(1) << 28, detail::concat("covered_area: ", nx, " x ", ny,
                                                            " cells is too many; use a coarser "
                                                            "cell than ",
                                                            cell, " m"));
    std::vector<unsigned char> mark(nx * ny, 0); // bit 1: covered, bit 2: excluded
    for (std::size_t p = 0; p < a.pebble_count(); ++p) {
        const PhaseId ph = a.pebble_phase[p];
        const unsigned char bit = covering(ph) ? 1 : excluding(ph) ? 2 : 0;
        if (bit == 0) continue;
        const Vec2 c = a.pebble_position[p];
        const double r = a.pebble_radius[p];
        const auto index = [&](double v, double lo, std::size_t n) {
            const double k = std::floor((v - lo) / cell);
            return std::size_t(std::clamp(k, 0.0, double(n) - 1.0));
        };
        const std::size_t x0 = index(c.x - r, lower.x, nx), x1 = index(c.x + r, lower.x, nx);
        const std::size_t y0 = index(c.y - r, lower.y, ny), y1 = index(c.y + r, lower.y, ny);
        for (std::size_t y = y0; y <= y1; ++y) {
            const double cy = lower.y + (double(y) + 0.5) * cell - c.y;
            for (std::size_t x = x0; x <= x1; ++x) {
                const double cx = lower.x + (double(x) + 0.5) * cell - c.x;
                if (cx * cx + cy * cy <= r * r) mark[y * nx + x] |= bit;
            }
        }
        // A pebble in both sets covers (bit 1); the excluding test applies to the others.
        if (bit == 1 && excluding(ph))
            throw input_error("covered_area: a phase may not be both covering and excluding");
    }
    std::size_t n = 0;
    for (unsigned char m : mark) n += m == 1 ? 1 : 0;
    return double(n) * cell * cell;
}

} // namespace viscodem
