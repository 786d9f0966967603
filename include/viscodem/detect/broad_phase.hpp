#pragma once
// Broad phase: a cell grid finds every pebble pair closer than r_i + r_j + margin, where margin
// covers the largest reach of any law plus the Verlet skin. Pairs come out sorted by (i, j), i < j,
// which is the order the per-law contact lists keep (their history merge relies on it).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "viscodem/core/domain.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

struct PebblePair {
    std::uint32_t i, j;
};

class CellGrid {
public:
    /// All pairs of pebbles of different bodies with |x_j - x_i| < r_i + r_j + margin.
    void find_pairs(std::span<const Vec2> pos, std::span<const double> radius,
                    std::span<const std::uint32_t> body, const Domain& domain, double margin,
                    std::vector<PebblePair>& out) {
        out.clear();
        const std::size_t n = pos.size();
        if (n < 2) return;
        double r_max = 0.0;
        Vec2 lo{pos[0]}, hi{pos[0]};
        for (std::size_t p = 0; p < n; ++p) {
            r_max = std::max(r_max, radius[p]);
            lo.x = std::min(lo.x, pos[p].x);
            lo.y = std::min(lo.y, pos[p].y);
            hi.x = std::max(hi.x, pos[p].x);
            hi.y = std::max(hi.y, pos[p].y);
        }
        const double h = 2.0 * r_max + margin;
        if (domain.periodic_x) {
            lo.x = domain.lower.x;
            hi.x = domain.upper.x;
            check_box("x", domain.size().x, h);
        }
        if (domain.periodic_y) {
            lo.y = domain.lower.y;
            hi.y = domain.upper.y;
            check_box("y", domain.size().y, h);
        }
        const auto cells_along = [h](double extent, bool periodic) {
            // Periodic: cells no smaller than h that tile the box exactly.
            if (periodic) return std::max<long>(1, static_cast<long>(std::floor(extent / h)));
            return std::max<long>(1, static_cast<long>(std::floor(extent / h)) + 1);
        };
        nx_ = cells_along(hi.x - lo.x, domain.periodic_x);
        ny_ = cells_along(hi.y - lo.y, domain.periodic_y);
        // Keep the grid in memory bounds for dilute, spread-out assemblies.
        while (nx_ * ny_ > static_cast<long>(4 * n + 64)) {
            nx_ = std::max<long>(1, nx_ / 2);
            ny_ = std::max<long>(1, ny_ / 2);
        }
        const double cx =
            domain.periodic_x ? (hi.x - lo.x) / nx_ : std::max(h, (hi.x - lo.x) / nx_);
        const double cy =
            domain.periodic_y ? (hi.y - lo.y) / ny_ : std::max(h, (hi.y - lo.y) / ny_);
        const auto cell_of = [&](Vec2 p) {
            const Vec2 q = domain.wrap(p);
            long ix = static_cast<long>((q.x - lo.x) / cx);
            long iy = static_cast<long>((q.y - lo.y) / cy);
            ix = std::clamp(ix, 0L, nx_ - 1);
            iy = std::clamp(iy, 0L, ny_ - 1);
            return ix + nx_ * iy;
        };

        // Counting sort of pebbles into cells.
        cell_start_.assign(static_cast<std::size_t>(nx_ * ny_ + 1), 0);
        cell_of_.resize(n);
        for (std::size_t p = 0; p < n; ++p) {
            cell_of_[p] = static_cast<std::uint32_t>(cell_of(pos[p]));
            ++cell_start_[cell_of_[p] + 1];
        }
        for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
        sorted_.resize(n);
        fill_ = cell_start_;
        for (std::size_t p = 0; p < n; ++p)
            sorted_[fill_[cell_of_[p]]++] = static_cast<std::uint32_t>(p);

        const auto neighbours = [](long c, long count, bool periodic, long* cells) {
            int k = 0;
            for (long o = -1; o <= 1; ++o) {
                long v = c + o;
                if (periodic)
                    v = (v % count + count) % count;
                else if (v < 0 || v >= count)
                    continue;
                bool seen = false;
                for (int q = 0; q < k; ++q) seen = seen || cells[q] == v;
                if (!seen) cells[k++] = v;
            }
            return k;
        };

        std::vector<std::uint32_t> mine;
        for (std::size_t i = 0; i < n; ++i) {
            mine.clear();
            const long c = cell_of_[i];
            long xs[3], ys[3];
            const int kx = neighbours(c % nx_, nx_, domain.periodic_x, xs);
            const int ky = neighbours(c / nx_, ny_, domain.periodic_y, ys);
            for (int a = 0; a < ky; ++a)
                for (int b = 0; b < kx; ++b) {
                    const long cell = xs[b] + nx_ * ys[a];
                    for (auto s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
                        const std::uint32_t j = sorted_[s];
                        if (j <= i || body[j] == body[i]) continue;
                        const Vec2 d = domain.minimum_image(pos[j] - pos[i]);
                        const double cut = radius[i] + radius[j] + margin;
                        if (squared_norm(d) < cut * cut) mine.push_back(j);
                    }
                }
            std::sort(mine.begin(), mine.end());
            for (auto j : mine) out.push_back({static_cast<std::uint32_t>(i), j});
        }
    }

private:
    static void check_box(const char* axis, double extent, double h) {
        if (extent < 2.0 * h)
            throw input_error(detail::concat(
                "periodic box ", axis, " extent ", extent,
                " m is smaller than twice the interaction range ", h,
                " m (largest diameter + reach + skin): images would interact twice"));
    }

    long nx_ = 1, ny_ = 1;
    std::vector<std::uint32_t> cell_start_, fill_, cell_of_, sorted_;
};

struct PebbleWallPair {
    std::uint32_t pebble, wall;
};

/// Pebble-wall candidates: centre within r + margin of the segment. Sorted by (pebble, wall).
inline void find_wall_pairs(std::span<const Vec2> pos, std::span<const double> radius,
                            std::span<const Wall> walls, double margin,
                            std::vector<PebbleWallPair>& out) {
    out.clear();
    for (std::size_t p = 0; p < pos.size(); ++p)
        for (std::size_t w = 0; w < walls.size(); ++w) {
            const Vec2 d = closest_point_on_segment(walls[w].a, walls[w].b, pos[p]) - pos[p];
            const double cut = radius[p] + margin;
            if (squared_norm(d) < cut * cut)
                out.push_back({static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(w)});
        }
}

} // namespace viscodem
