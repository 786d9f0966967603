#pragma once
// The one spatial hash of the library: a grid of cells, each listing the points in it.
//
// Broad phase: CellGrid::find_pairs finds every pebble pair closer than r_i + r_j + margin, where
// margin covers the largest reach of any law plus the Verlet skin. Pairs come out sorted by (i, j),
// i < j, which is the order the per-law contact lists keep (their history merge relies on it).
//
// Points near a point: build (a whole set at once) or cover and insert (a set that grows between
// queries, e.g. discs a sampler places one by one), then for_each_near. Cell (kx, ky) covers
// [kx c, (kx + 1) c) x [ky c, (ky + 1) c) for the cell side c, so which points share a cell does
// not depend on the set's extent; for_each_near visits the cells row by row from the bottom, left
// to right, and a cell's points in the order they went in. Loops whose outcome depends on the order
// in which they meet neighbours (shrinking overlapping pebbles pair by pair) are reproducible.
#include <algorithm>
#include <cmath>
#include <cstddef>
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

        points_ = false; // cells of the pair search, not of the point queries
        sort_into_cells(n, [&](std::size_t p) { return cell_of(pos[p]); });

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

    /// Empties the grid and spans it over [lower, upper] with square cells of side `cell` [m]
    /// (larger where that would make more than 2^22 cells), for insert. Points inserted outside
    /// go to the border cells: queries stay right, only slower.
    void cover(Vec2 lower, Vec2 upper, double cell) {
        require_positive("cell grid cell side [m]", cell);
        require(upper.x >= lower.x && upper.y >= lower.y,
                "cell grid: the upper corner must not be below the lower one");
        span_cells(lower, upper, cell, std::size_t(1) << 22);
        cell_start_.assign(std::size_t(nx_ * ny_ + 1), 0);
        sorted_.clear();
    }

    /// Sorts points[k] (id k) into cells of side `cell` [m] spanning the points, for every k with
    /// keep(k); the rest are left out. Cells are made larger where the points are so sparse that
    /// there would be more than 4 cells per point.
    template <class Keep>
    void build(std::span<const Vec2> points, double cell, Keep&& keep) {
        require_positive("cell grid cell side [m]", cell);
        Vec2 lo{0.0, 0.0}, hi{0.0, 0.0};
        std::size_t kept = 0;
        for (std::size_t k = 0; k < points.size(); ++k) {
            if (!keep(std::uint32_t(k))) continue;
            const Vec2 p = points[k];
            require(std::isfinite(p.x) && std::isfinite(p.y),
                    detail::concat("cell grid: point ", k, " is not finite"));
            lo = kept ? Vec2{std::min(lo.x, p.x), std::min(lo.y, p.y)} : p;
            hi = kept ? Vec2{std::max(hi.x, p.x), std::max(hi.y, p.y)} : p;
            ++kept;
        }
        span_cells(lo, hi, cell, 4 * kept + 64);
        points_ = true;
        sort_into_cells(points.size(), [&](std::size_t k) {
            return keep(std::uint32_t(k)) ? long(point_cell(points[k])) : -1L;
        });
    }
    void build(std::span<const Vec2> points, double cell) {
        build(points, cell, [](std::uint32_t) { return true; });
    }

    /// Adds point p as `id` to a grid made by cover or build. O(points + cells): for sets that
    /// grow between queries, not for filling a large grid (build sorts a whole set at once).
    void insert(Vec2 p, std::uint32_t id) {
        require(points_, "CellGrid::insert: make the grid with cover or build first");
        require(std::isfinite(p.x) && std::isfinite(p.y),
                detail::concat("cell grid: point ", id, " is not finite"));
        const std::size_t c = point_cell(p);
        sorted_.insert(sorted_.begin() + std::ptrdiff_t(cell_start_[c + 1]), id);
        for (std::size_t k = c + 1; k < cell_start_.size(); ++k) ++cell_start_[k];
    }

    /// Calls f(id) for every point in the cells within `reach` of c: every point closer than
    /// reach, and some beyond. Order: see the header comment.
    template <class F>
    void for_each_near(Vec2 c, double reach, F&& f) const {
        require(points_, "CellGrid::for_each_near: make the grid with cover or build first");
        // A point far outside the grid (or not finite) reads the border cells.
        const auto index = [&](double v, long k0, long n) {
            return std::clamp(floor_index(v), k0, k0 + n - 1) - k0;
        };
        const long x0 = index((c.x - reach) / cell_, kx0_, nx_),
                   x1 = index((c.x + reach) / cell_, kx0_, nx_);
        const long y0 = index((c.y - reach) / cell_, ky0_, ny_),
                   y1 = index((c.y + reach) / cell_, ky0_, ny_);
        for (long y = y0; y <= y1; ++y)
            for (long x = x0; x <= x1; ++x) {
                const std::size_t cell = std::size_t(x + nx_ * y);
                for (auto s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) f(sorted_[s]);
            }
    }

private:
    /// Counting sort of items 0..n-1 into the cells cell_of(k) (< 0: left out), stable.
    template <class CellOf>
    void sort_into_cells(std::size_t n, CellOf&& cell_of) {
        cell_start_.assign(static_cast<std::size_t>(nx_ * ny_ + 1), 0);
        cell_of_.resize(n);
        std::size_t kept = 0;
        for (std::size_t p = 0; p < n; ++p) {
            const long c = cell_of(p);
            cell_of_[p] = static_cast<std::uint32_t>(c);
            if (c < 0) continue;
            ++cell_start_[std::size_t(c) + 1];
            ++kept;
        }
        for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
        sorted_.resize(kept);
        fill_ = cell_start_;
        for (std::size_t p = 0; p < n; ++p)
            if (cell_of_[p] != std::uint32_t(-1))
                sorted_[fill_[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
    }

    /// Square cells of side >= cell over [lo, hi], aligned to multiples of the side, at most
    /// max_cells of them (the side doubles until they fit).
    void span_cells(Vec2 lo, Vec2 hi, double cell, std::size_t max_cells) {
        for (;;) {
            kx0_ = floor_index(lo.x / cell);
            ky0_ = floor_index(lo.y / cell);
            nx_ = floor_index(hi.x / cell) - kx0_ + 1;
            ny_ = floor_index(hi.y / cell) - ky0_ + 1;
            if (double(nx_) * double(ny_) <= double(max_cells)) break;
            cell *= 2.0;
        }
        cell_ = cell;
        points_ = true;
    }
    std::size_t point_cell(Vec2 p) const {
        const long kx = std::clamp(floor_index(p.x / cell_), kx0_, kx0_ + nx_ - 1);
        const long ky = std::clamp(floor_index(p.y / cell_), ky0_, ky0_ + ny_ - 1);
        return std::size_t((kx - kx0_) + nx_ * (ky - ky0_));
    }
    /// floor(v) as a cell index, held within +-1e18 so that the conversion is defined for any v
    /// (NaN reads as +1e18: the last cell).
    static long floor_index(double v) {
        return long(std::fmax(-1e18, std::fmin(1e18, std::floor(v))));
    }

    static void check_box(const char* axis, double extent, double h) {
        if (extent < 2.0 * h)
            throw input_error(detail::concat(
                "periodic box ", axis, " extent ", extent,
                " m is smaller than twice the interaction range ", h,
                " m (largest diameter + reach + skin): images would interact twice"));
    }

    long nx_ = 1, ny_ = 1;
    std::vector<std::uint32_t> cell_start_, fill_, cell_of_, sorted_;
    // Point queries (cover, build): the side of the square cells and the index of the first.
    double cell_ = 1.0;
    long kx0_ = 0, ky0_ = 0;
    bool points_ = false; ///< the cells are those of cover or build, not of find_pairs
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
