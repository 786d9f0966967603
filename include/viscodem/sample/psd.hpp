#pragma once
// Particle size distributions: a sieve curve (percent passing by mass), the fines cut, and grain
// sizes generated to match the curve by mass. In 2D, mass is area x thickness, so "by mass" is
// "by area": a grain of sieve size d weighs rho t kappa d^2 (kappa = pi/4 for a disc).
// io/sieve_csv.hpp reads a sieve curve from CSV.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "viscodem/core/error.hpp"

namespace viscodem {

/// Percent passing by mass against sieve opening; openings ascending, passing non-decreasing,
/// 100 % at the largest opening. Between sieves the curve is linear in log(opening), the usual
/// semi-log plot of a grading curve.
struct SieveCurve {
    std::vector<double> opening; ///< [m], strictly ascending
    std::vector<double> passing; ///< [%]

    /// Throws input_error naming the first sieve that breaks the rules.
    void validate(const std::string& source = "sieve curve") const {
        require(opening.size() >= 2 && opening.size() == passing.size(),
                detail::concat(source, ": needs at least two sieves with one percent each, got ",
                               opening.size(), " openings and ", passing.size(), " values"));
        for (std::size_t k = 0; k < opening.size(); ++k) {
            require_positive(detail::concat(source, ": sieve opening [m] #", k + 1), opening[k]);
            if (!(passing[k] >= 0.0 && passing[k] <= 100.0))
                throw input_error(detail::concat(source, ": percent passing at ", opening[k] * 1e3,
                                                 " mm is ", passing[k], ", outside [0, 100]"));
            if (k > 0 && !(opening[k] > opening[k - 1]))
                throw input_error(detail::concat(source, ": sieve openings must be distinct, ",
                                                 opening[k] * 1e3, " mm appears twice"));
            if (k > 0 && passing[k] < passing[k - 1])
                throw input_error(
                    detail::concat(source, ": percent passing is not monotonic: ", passing[k - 1],
                                   " % at ", opening[k - 1] * 1e3, " mm but ", passing[k],
                                   " % at the larger opening ", opening[k] * 1e3, " mm"));
        }
        if (std::fabs(passing.back() - 100.0) > 1e-9)
            throw input_error(detail::concat(source,
                                             ": percent passing must reach 100 at the "
                                             "largest opening, got ",
                                             passing.back(), " % at ", opening.back() * 1e3,
                                             " mm"));
    }

    /// Percent passing at opening d; below the smallest sieve, the smallest sieve's value.
    double percent_passing(double d) const {
        if (d <= opening.front()) return passing.front();
        if (d >= opening.back()) return 100.0;
        const auto it = std::upper_bound(opening.begin(), opening.end(), d);
        const std::size_t k = std::size_t(it - opening.begin());
        const double u = std::log(d / opening[k - 1]) / std::log(opening[k] / opening[k - 1]);
        return passing[k - 1] + u * (passing[k] - passing[k - 1]);
    }

    /// Opening at which `percent` passes (D10, D50, ...), by the same interpolation.
    double size_at(double percent) const {
        require(percent >= passing.front() && percent <= 100.0,
                detail::concat("size_at: ", percent, " % is outside the curve [", passing.front(),
                               ", 100]"));
        for (std::size_t k = 1; k < opening.size(); ++k)
            if (percent <= passing[k] && passing[k] > passing[k - 1]) {
                const double u = (percent - passing[k - 1]) / (passing[k] - passing[k - 1]);
                return opening[k - 1] * std::pow(opening[k] / opening[k - 1], u);
            }
        return opening.back();
    }
};

/// The curve of what is left once grains below `cut` [m] are removed (fines, 0.075 mm by
/// default, are not modelled): passing rescaled so the cut passes 0 % and the top 100 %.
inline SieveCurve without_fines(const SieveCurve& c, double cut = 0.075e-3) {
    c.validate();
    require_positive("fines cut [m]", cut);
    require(cut < c.opening.back(),
            detail::concat("fines cut ", cut * 1e3, " mm is not below the largest opening ",
                           c.opening.back() * 1e3, " mm"));
    const double p0 = c.percent_passing(cut);
    require(p0 < 100.0, "fines cut: everything passes the cut");
    SieveCurve out;
    out.opening.push_back(cut);
    out.passing.push_back(0.0);
    for (std::size_t k = 0; k < c.opening.size(); ++k)
        if (c.opening[k] > cut * (1.0 + 1e-12)) {
            out.opening.push_back(c.opening[k]);
            // Clamped: a sieve that passes 100 % below the largest one would otherwise come out
            // a rounding above 100 and fail validate() (found by fuzz/fuzz_psd_csv).
            out.passing.push_back(
                std::clamp(100.0 * (c.passing[k] - p0) / (100.0 - p0), 0.0, 100.0));
        }
    out.passing.back() = 100.0;
    return out;
}

/// Grain sizes [m] whose area-weighted (= mass-weighted in 2D) distribution follows the curve.
/// Each sieve interval receives its mass share of `total_area` [m^2]; inside an interval, sizes
/// are drawn so mass is uniform in log(size), as the interpolation assumes, and the last grain of
/// an interval is kept only if it brings the cumulative area closer to the curve. `area_factor`
/// kappa: grain area = kappa size^2 (pi/4 for discs; ClumpShape::area / width^2 for a clump shape).
inline std::vector<double> sizes_by_mass(const SieveCurve& c, double total_area, double area_factor,
                                         std::uint64_t seed) {
    c.validate();
    require_positive("total grain area [m^2]", total_area);
    require_positive("grain area factor", area_factor);
    std::mt19937_64 rng(seed);
    const auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };
    std::vector<double> sizes;
    // Each interval is filled up to the cumulative target at its upper sieve, so a grain that
    // overshoots one interval is made up in the next and the error never accumulates.
    double filled = 0.0;
    for (std::size_t k = 1; k < c.opening.size(); ++k) {
        const double target = c.passing[k] / 100.0 * total_area;
        if (c.passing[k] <= c.passing[k - 1]) continue;
        // Count density ∝ d^-3 (mass ∝ d^2 times count, uniform in log d): inverse CDF in d^-2.
        const double a = std::pow(c.opening[k - 1], -2.0), b = std::pow(c.opening[k], -2.0);
        while (filled < target) {
            const double d = 1.0 / std::sqrt(a - uniform() * (a - b));
            const double area = area_factor * d * d;
            if (filled + area > target && filled + area - target > target - filled) break;
            sizes.push_back(d);
            filled += area;
        }
    }
    return sizes;
}

/// Percent passing by mass of a set of grains at each sieve opening, grains weighing `areas`.
inline std::vector<double> generated_passing(const SieveCurve& c, std::span<const double> sizes,
                                             std::span<const double> areas) {
    require(sizes.size() == areas.size(), "generated_passing: one area per grain");
    double total = 0.0;
    for (double a : areas) total += a;
    require_positive("generated grain area [m^2]", total);
    std::vector<double> out;
    for (double d : c.opening) {
        double below = 0.0;
        for (std::size_t g = 0; g < sizes.size(); ++g)
            if (sizes[g] < d) below += areas[g];
        out.push_back(100.0 * below / total);
    }
    return out;
}

/// Largest |generated − target| percent passing over the sieve openings (points).
inline double largest_passing_gap(const SieveCurve& c, std::span<const double> sizes,
                                  std::span<const double> areas) {
    const auto p = generated_passing(c, sizes, areas);
    double gap = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) gap = std::max(gap, std::fabs(p[k] - c.passing[k]));
    return gap;
}

} // namespace viscodem
