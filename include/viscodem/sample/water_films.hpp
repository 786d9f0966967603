#pragma once
// Water films on quartz grains, laid into a phase map (codes 0 quartz, 1 bitumen, 2 water,
// 3 air; grain ids per quartz pixel, -1 elsewhere).
//
// Connate water in an oil sand is a film about 10 nm thick on the quartz (the grains are ~99 %
// water-wet, Takamura 1982): far below a micrograph's pixel. A map drawn at 4 um/px resolves
// only the larger pockets, so it holds less water than the sample's measured content. To carry
// that content, films are laid on whole grains in a seeded random order: the bitumen pixels
// within `thickness_px` of a grain, nearest the grain first, become water, until the map holds
// the water wanted (ASSUMED: films a pixel or two thick, their water booked out of the bitumen
// beside the grain). The caller decides what a film pixel is: sample_from_micrograph keeps the
// bitumen discs on it (the film only wets the grain and carries water to the bridges); the
// sieve-curve route lays its films into the empty pore before the bitumen, as gaps.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "viscodem/sample/clump.hpp"

namespace viscodem {

/// Nearest quartz grain of every pixel (8-connected breadth-first growth from the grains):
/// the grain a pore pixel's film belongs to. -1 where no grain is reachable.
inline std::vector<std::int32_t> nearest_grain(const std::vector<std::int32_t>& grain, int w,
                                               int h) {
    std::vector<std::int32_t> near = grain;
    std::vector<std::size_t> front, next;
    for (std::size_t k = 0; k < grain.size(); ++k)
        if (grain[k] >= 0) front.push_back(k);
    while (!front.empty()) {
        next.clear();
        for (const std::size_t q : front) {
            const int qx = int(q % std::size_t(w)), qy = int(q / std::size_t(w));
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int x = qx + dx, y = qy + dy;
                    if (x < 0 || y < 0 || x >= w || y >= h) continue;
                    const std::size_t r = std::size_t(y) * std::size_t(w) + std::size_t(x);
                    if (near[r] < 0) {
                        near[r] = near[q];
                        next.push_back(r);
                    }
                }
        }
        std::swap(front, next);
    }
    return near;
}

struct WaterFilmOptions {
    double thickness_px = 2.0; ///< film pixels lie within this distance of their grain
    std::uint64_t seed = 1;    ///< the order in which grains are wetted
};

/// Turns bitumen pixels (code 1) for which `inside(k)` holds into water (code 2), as films on
/// the grains of `grain` (n_grains ids) taken in a seeded random order, until `wanted` pixels
/// have changed; the last film is cut to the pixels still wanted, nearest its grain first.
/// Returns how many changed: fewer than wanted when every film is laid.
template <class Inside>
std::size_t lay_water_films(std::vector<std::uint8_t>& code, const std::vector<std::int32_t>& grain,
                            std::size_t n_grains, int w, int h, std::size_t wanted,
                            const WaterFilmOptions& o, Inside&& inside) {
    // Distance to the nearest quartz pixel: the map is padded with pore, so that its border
    // (which distance_to_outside counts as outside) is no grain.
    const int pad = int(std::ceil(o.thickness_px)) + 2, pw = w + 2 * pad, ph = h + 2 * pad;
    std::vector<std::uint8_t> pore(std::size_t(pw) * std::size_t(ph), 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            pore[std::size_t(y + pad) * std::size_t(pw) + std::size_t(x + pad)] =
                code[std::size_t(y) * std::size_t(w) + std::size_t(x)] != 0;
    const std::vector<double> padded = distance_to_outside(pore, pw, ph);
    std::vector<double> depth(code.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            depth[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
                padded[std::size_t(y + pad) * std::size_t(pw) + std::size_t(x + pad)];
    const std::vector<std::int32_t> near = nearest_grain(grain, w, h);
    std::vector<std::vector<std::size_t>> film(n_grains);
    for (std::size_t k = 0; k < code.size(); ++k)
        if (code[k] == 1 && inside(k) && near[k] >= 0 && depth[k] <= o.thickness_px)
            film[std::size_t(near[k])].push_back(k);
    std::vector<std::size_t> order(film.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::mt19937_64 rng(o.seed);
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    std::size_t wet = 0;
    for (const auto g : order) {
        auto& f = film[g];
        std::stable_sort(f.begin(), f.end(),
                         [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
        for (std::size_t k = 0; k < f.size() && wet < wanted; ++k, ++wet) code[f[k]] = 2;
        if (wet >= wanted) break;
    }
    return wet;
}

} // namespace viscodem
