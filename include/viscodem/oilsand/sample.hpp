#pragma once
// The oil-sand sample before consolidation, from a segmented micrograph or from a sieve curve.
//
// Micrograph (sample/image.hpp): clumps of quartz, bitumen discs; every quartz pebble that a
// water region wets is marked phase::water (it keeps the quartz density: its clump's mass is
// computed before). Water volume = water pixel area x t.
//
// Sieve curve (sample/psd.hpp, pack.hpp), PHYSICS.md section 9 volume fractions (quartz 0.650,
// bitumen 0.297, water 0.045, air 0.008 for 14.5 % bitumen and 2.2 % water by mass):
//   1. quartz discs with the curve's sizes (fines cut) packed by radius expansion to porosity
//      1 - 0.650;
//   2. bitumen discs of the chosen radius on a hexagonal lattice in the pores, then smaller discs
//      (0.7, 0.5, 0.3 of it) in what is left, every overlap within max_overlap of the smaller
//      radius, until the bitumen area is 0.297 of the box or no room is left;
//   3. water: quartz discs are marked water in a seeded random order until their perimeter is
//      the water's share of the pore fluid, 0.045 / (0.045 + 0.297) = 13 %, of the quartz
//      perimeter (ASSUMED: water as films on that share of the grain surface; Takamura 1982 has
//      10-15 % of the pore space as connate water). Water volume = 0.045 x box area x t.
// In both, the bridge volume per bridge is set later, when the bridges are counted
// (consolidate.hpp): V_b = water volume / number of bridges (PHYSICS.md 7.4).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/sample/image.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/sample/psd.hpp"

namespace viscodem::oilsand {

struct OilSandSample {
    Assembly assembly;         ///< clumps / quartz discs first, then bitumen discs; no walls
    Vec2 lower{}, upper{};     ///< the box [m]
    double water_volume = 0.0; ///< [m^3]
    std::size_t candidate_bridges = 0; ///< micrograph: wetted pairs within the bridge gap
    std::vector<WaterRegion> water;    ///< micrograph water regions (for drawing)
    PhaseFractions input_fractions;    ///< of the image, or the PHYSICS.md 9 targets (PSD)
    std::size_t clumps = 0, discs = 0; ///< quartz bodies, bitumen discs
    std::size_t water_pebbles = 0;
    std::string source;
};

/// A pebble's material: water pebbles are wet quartz.
inline PhaseId material(PhaseId p) {
    return p == phase::water ? phase::quartz : p;
}

inline OilSandSample sample_from_micrograph_data(MicrographSample m) {
    OilSandSample s;
    s.assembly = std::move(m.assembly);
    s.lower = m.lower;
    s.upper = m.upper;
    s.input_fractions = m.image_fractions;
    s.clumps = m.grains;
    s.discs = m.bitumen_discs;
    s.water_volume = m.water_area * s.assembly.thickness;
    for (const auto& reg : m.water) {
        s.candidate_bridges += reg.bridges.size();
        for (const auto p : reg.wetted)
            if (s.assembly.pebble_phase[p] == phase::quartz) {
                s.assembly.pebble_phase[p] = phase::water;
                ++s.water_pebbles;
            }
    }
    s.water = std::move(m.water);
    return s;
}

/// From the phase map (+ optional labels) described by `info`; opt carries densities, radius.
inline OilSandSample sample_from_image(const MicrographInfo& info, const MicrographOptions& opt) {
    const RgbImage img = read_png_rgb(info.image);
    OilSandSample s;
    if (info.grain_labels.empty()) {
        s = sample_from_micrograph_data(sample_from_micrograph(img, nullptr, info, opt));
    } else {
        const GreyImage16 labels = read_png_grey16(info.grain_labels);
        s = sample_from_micrograph_data(sample_from_micrograph(img, &labels, info, opt));
    }
    s.source = info.image;
    return s;
}

struct PsdSampleOptions {
    std::size_t grains = 300;    ///< about this many quartz discs
    double fines_cut = 0.075e-3; ///< [m] left out (PHYSICS.md 9)
    double quartz_fraction = 0.650, bitumen_fraction = 0.297, water_fraction = 0.045;
    double max_overlap = 0.2; ///< of the smaller radius, bitumen discs
    double aspect = 0.75;     ///< box height / width
    std::uint64_t seed = 1;

    void validate() const {
        require(grains >= 4, detail::concat("psd grains must be >= 4, got ", grains));
        require_positive("psd fines_cut [m]", fines_cut);
        require_in_range("psd quartz_fraction", quartz_fraction, 1e-9, 1.0);
        require_non_negative("psd bitumen_fraction", bitumen_fraction);
        require_non_negative("psd water_fraction", water_fraction);
        require(quartz_fraction + bitumen_fraction + water_fraction <= 1.0,
                "psd: quartz + bitumen + water fractions exceed 1");
        require(max_overlap >= 0.0 && max_overlap < 1.0,
                detail::concat("psd max_overlap must be in [0, 1), got ", max_overlap));
        require_positive("psd aspect", aspect);
    }
};

/// From a sieve curve (see the header comment for the recipe).
inline OilSandSample sample_from_psd(const SieveCurve& curve, const OilSandParameters& p,
                                     const PsdSampleOptions& o) {
    o.validate();
    p.validate();
    const SieveCurve c = without_fines(curve, o.fines_cut);
    const double d50 = c.size_at(50.0);
    const double area = double(o.grains) * std::numbers::pi / 4.0 * d50 * d50;
    const auto sizes = sizes_by_mass(c, area, std::numbers::pi / 4.0, o.seed);
    PackOptions po;
    po.porosity = 1.0 - o.quartz_fraction;
    po.aspect = o.aspect;
    po.density = p.quartz_density;
    po.thickness = p.thickness;
    po.seed = o.seed;
    PackedSample packed = pack_grains(sizes, nullptr, po);

    OilSandSample s;
    s.source = "sieve curve";
    s.lower = packed.lower;
    s.upper = packed.upper;
    s.input_fractions = {o.quartz_fraction, o.bitumen_fraction, o.water_fraction,
                         1.0 - o.quartz_fraction - o.bitumen_fraction - o.water_fraction};
    Assembly& a = s.assembly;
    a.thickness = p.thickness;
    const Assembly& q = packed.assembly;
    for (std::size_t b = 0; b < q.body_count(); ++b)
        a.add_disc({.center = q.body_position[b],
                    .radius = q.pebble_radius[q.body_first_pebble[b]],
                    .density = p.quartz_density,
                    .phase = phase::quartz});
    s.clumps = a.body_count();

    // Bitumen discs: lattice passes of decreasing radius.
    const double W = s.upper.x - s.lower.x, H = s.upper.y - s.lower.y;
    const double box = W * H, target = o.bitumen_fraction * box;
    const double m = o.max_overlap * (1.0 - 1e-6);
    double r_max = p.bitumen_disc_radius;
    for (double r : q.pebble_radius) r_max = std::max(r_max, r);
    detail::DiscGrid grid{2.0 * r_max, {}};
    for (std::uint32_t k = 0; k < a.pebble_count(); ++k) grid.insert(a.pebble_position[k], k);
    double bitumen = 0.0;
    for (double f : {1.0, 0.7, 0.5, 0.3}) {
        const double rb = f * p.bitumen_disc_radius;
        const double sp = rb * std::sqrt(2.0 * std::numbers::pi / std::sqrt(3.0));
        for (int j = 0; (j + 0.5) * sp * std::sqrt(3.0) / 2.0 < H && bitumen < target; ++j)
            for (int i = 0; bitumen < target; ++i) {
                const Vec2 c0{s.lower.x + (i + 0.5 + 0.5 * (j & 1)) * sp,
                              s.lower.y + (j + 0.5) * sp * std::sqrt(3.0) / 2.0};
                if (c0.x >= s.upper.x) break;
                double r = std::min(
                    {c0.x - s.lower.x, c0.y - s.lower.y, s.upper.x - c0.x, s.upper.y - c0.y, rb});
                grid.near(c0, 2.0 * r_max, [&](std::uint32_t o2) {
                    r = std::min(r, detail::admissible_radius(a.pebble_radius[o2],
                                                              norm(a.pebble_position[o2] - c0), m));
                });
                if (r < 0.999 * rb) continue;
                const auto id = std::uint32_t(a.pebble_count());
                a.add_disc({.center = c0,
                            .radius = rb,
                            .density = p.bitumen_density,
                            .phase = phase::bitumen});
                grid.insert(c0, id);
                bitumen += std::numbers::pi * rb * rb;
                ++s.discs;
            }
    }

    // Water on the share of the quartz perimeter the water takes of the pore fluid.
    const double share = o.water_fraction / std::max(o.water_fraction + o.bitumen_fraction, 1e-300);
    double perimeter = 0.0;
    for (std::size_t k = 0; k < s.clumps; ++k) perimeter += a.pebble_radius[k];
    std::vector<std::size_t> order(s.clumps);
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::mt19937_64 rng(o.seed + 17);
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    double wet = 0.0;
    for (const auto k : order) {
        if (wet >= share * perimeter) break;
        a.pebble_phase[k] = phase::water;
        wet += a.pebble_radius[k];
        ++s.water_pebbles;
    }
    s.water_volume = o.water_fraction * box * p.thickness;
    return s;
}

} // namespace viscodem::oilsand
