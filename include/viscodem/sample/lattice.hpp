#pragma once
// Discs of given diameters placed apart on a square lattice in a rectangle: the loose start of a
// pour, or of a consolidation by walls, from the sizes a sieve curve gives (sizes_by_mass).
//
//   const auto at = lattice_positions(diameters, {0, 0}, {w, h}, {.seed = 1});
//
// The pitch is the largest diameter times (1 + gap), stretched so that a row spans the width
// (and, in a periodic cell, a column the height) in whole pitches. Rows fill from the bottom,
// so a pour starts as a column of rows. The discs take the places in a shuffled order
// (sizes_by_mass lists them by sieve interval; in place order a pour would sort them) and each
// is moved at random within 0.9 of the slack its place leaves, so that a pile does not start
// from columns a pour would keep. Places that overlap a given obstacle disc are skipped. No two
// discs touch, nor a disc and the rectangle's sides.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"

namespace viscodem {

struct LatticeOptions {
    double gap = 0.05; ///< space between neighbours, a fraction of the largest diameter, > 0
    std::uint64_t seed = 1;
    /// A periodic cell: the lattice wraps (places at whole pitches of both sides), and the
    /// obstacles are seen through the periodic images.
    bool periodic = false;
    /// Discs already there (centre and radius); places overlapping one are skipped.
    std::vector<PebbleSpec> obstacles{};
};

/// The centres for discs of `diameters` [m] (in that order) in [lower, upper]; input_error when
/// the lattice has fewer free places than discs.
inline std::vector<Vec2> lattice_positions(std::span<const double> diameters, Vec2 lower,
                                           Vec2 upper, const LatticeOptions& opt = {}) {
    require_positive("lattice gap (fraction of the largest diameter)", opt.gap);
    require(upper.x > lower.x && upper.y > lower.y,
            detail::concat("lattice rectangle [", lower.x, ", ", upper.x, "] x [", lower.y, ", ",
                           upper.y, "] m is empty"));
    if (diameters.empty()) return {};
    double largest = 0.0;
    for (double d : diameters) {
        require_positive("disc diameter [m]", d);
        largest = std::max(largest, d);
    }
    const double w = upper.x - lower.x, h = upper.y - lower.y, pitch = largest * (1.0 + opt.gap);
    const auto nx = std::size_t(std::floor(w / pitch)), ny = std::size_t(std::floor(h / pitch));
    const double px = nx ? w / double(nx) : pitch, py = opt.periodic && ny ? h / double(ny) : pitch;
    const auto blocked = [&](Vec2 c) {
        for (const PebbleSpec& o : opt.obstacles) {
            Vec2 d = c - o.center;
            if (opt.periodic) {
                d.x -= w * std::nearbyint(d.x / w);
                d.y -= h * std::nearbyint(d.y / h);
            }
            if (norm(d) < 0.5 * pitch + o.radius) return true;
        }
        return false;
    };
    std::vector<Vec2> places;
    for (std::size_t j = 0; j < ny && places.size() < diameters.size(); ++j)
        for (std::size_t i = 0; i < nx && places.size() < diameters.size(); ++i) {
            const Vec2 c{lower.x + (double(i) + 0.5) * px, lower.y + (double(j) + 0.5) * py};
            if (!blocked(c)) places.push_back(c);
        }
    if (places.size() < diameters.size())
        throw input_error(detail::concat(
            diameters.size(), " discs of largest diameter ", largest, " m need as many places of ",
            pitch, " m on a lattice, but the ", w, " m x ", h, " m rectangle holds only ",
            places.size(), opt.obstacles.empty() ? "" : " free of the listed discs",
            ": fewer or smaller discs, or a larger box"));

    std::mt19937_64 rng(opt.seed);
    const auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };
    std::vector<std::size_t> order(diameters.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    // Fisher-Yates by hand: std::shuffle differs between standard libraries.
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    std::vector<Vec2> at(diameters.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        const double d = diameters[order[k]];
        // 0.9 of the slack each side: neighbours moved towards each other still do not touch.
        const double sx = 0.45 * (px - d), sy = 0.45 * (py - d);
        at[order[k]] = places[k] + Vec2{sx * (2.0 * uniform() - 1.0), sy * (2.0 * uniform() - 1.0)};
    }
    return at;
}

} // namespace viscodem
