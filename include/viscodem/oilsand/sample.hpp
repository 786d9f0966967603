#pragma once
// The oil-sand sample before consolidation, from a segmented micrograph or from a sieve curve.
//
// Micrograph (sample/image.hpp): clumps of quartz, bitumen discs; every quartz pebble that a
// water region wets is marked phase::water (it keeps the quartz density: its clump's mass is
// computed before). Water volume = water pixel area x t. MicrographOptions::water_mass_fraction
// first lays water films on grains (sample/water_films.hpp) where the image resolves less water
// than the sample holds.
//
// Sieve curve (sample/psd.hpp, pack.hpp, grain_shapes.hpp): a micrograph drawn from a packing,
// so that both routes share one path from phase map to particles. docs/parameters.md volume
// fractions (quartz 0.650, bitumen 0.297, water 0.045, air 0.008 for 14.5 % bitumen and 2.2 %
// water by mass):
//   1. grain sizes by mass from the curve (fines cut), each grain a clump of one of `shapes.count`
//      random outlines (0: discs), packed by radius expansion;
//   2. the packing drawn as a phase map and grain-label map at pixel_size; the window kept is
//      half a median grain in from the packing's walls (grains cut there, as a micrograph crop
//      cuts them), and the packing's porosity is corrected until the window holds 0.650 quartz;
//   3. pore pixels: water films (water_film_px thick) on grains taken in a seeded random order
//      (sample/water_films.hpp, as for a micrograph short of water)
//      until 0.045 of the window is water (ASSUMED: water as films on the grains it wets;
//      Takamura 1982 has 10-15 % of the pore space as connate water), then air where the pore is
//      widest (0.008), bitumen in the rest;
//   4. that map goes through the micrograph route above (MicrographOptions: pebble and
//      bitumen-disc resolution in pixels). A lattice of bitumen discs placed beside the packed
//      grains instead left the bitumen in hundreds of islands, which the walls rattled against.
// In both, the bridge volume per bridge is set later, when the bridges are counted
// (consolidate.hpp): V_b = water volume / number of bridges (docs/parameters.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/sample/grain_shapes.hpp"
#include "viscodem/sample/image.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/sample/water_films.hpp"

namespace viscodem::oilsand {

struct OilSandSample {
    Assembly assembly;         ///< clumps / quartz discs first, then bitumen discs; no walls
    Vec2 lower{}, upper{};     ///< the box [m]
    double water_volume = 0.0; ///< [m^3]
    std::size_t candidate_bridges = 0; ///< micrograph: wetted pairs within the bridge gap
    std::vector<WaterRegion> water;    ///< micrograph water regions (for drawing)
    PhaseFractions input_fractions;    ///< pixel fractions of the (cropped or drawn) map
    PhaseFractions drawn_fractions;    ///< the same before water films were laid on it
    std::size_t water_film_pixels = 0; ///< map pixels of water films (MicrographSample)
    double water_film_volume = 0.0;    ///< [m^3], in water_volume, booked out of the bitumen
    PhaseFractions sample_fractions;   ///< particle areas over the box (water: its pixels)
    std::size_t grains_too_small = 0;  ///< grains of the map too thin for a pebble: left out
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
    s.drawn_fractions = m.drawn_fractions;
    s.water_film_pixels = m.water_film_pixels;
    s.water_film_volume = m.water_film_area * s.assembly.thickness;
    s.sample_fractions = m.sample_fractions;
    s.grains_too_small = m.grains_too_small;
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
    std::size_t grains = 300;    ///< the quartz area of this many median grains
    double fines_cut = 0.075e-3; ///< [m] left out (docs/parameters.md)
    double quartz_fraction = 0.650, bitumen_fraction = 0.297, water_fraction = 0.045;
    double aspect = 0.75; ///< box height / width
    /// Grain outlines (grain_shapes.hpp); shapes.count = 0: round grains (one disc each).
    GrainShapeOptions shapes;
    double pixel_size = 4e-6;   ///< [m] of the phase map the packing is drawn into
    double water_film_px = 2.0; ///< thickness of the water films on wetted grains [px]
    std::uint64_t seed = 1;

    void validate() const {
        require(grains >= 4, viscodem::detail::concat("psd grains must be >= 4, got ", grains));
        require_positive("psd fines_cut [m]", fines_cut);
        require_in_range("psd quartz_fraction", quartz_fraction, 1e-9, 1.0);
        require_non_negative("psd bitumen_fraction", bitumen_fraction);
        require_non_negative("psd water_fraction", water_fraction);
        require(quartz_fraction + bitumen_fraction + water_fraction <= 1.0,
                "psd: quartz + bitumen + water fractions exceed 1");
        require_positive("psd aspect", aspect);
        shapes.validate(); // also with count = 0: a bad value is an error whether used or not
        require_positive("psd pixel_size_m", pixel_size);
        require(water_film_px >= 1.0,
                viscodem::detail::concat(
                    "psd water_film_px must be >= 1 (a film of at least one pixel), "
                    "got ",
                    water_film_px));
        require(grains <= 40000,
                viscodem::detail::concat("psd grains must be <= 40000 (a 16-bit label map), got ",
                                         grains));
    }
};

/// From a sieve curve (see the header comment for the recipe). `mo` sets the pebble and
/// bitumen-disc resolution as for a micrograph (lengths in pixels of o.pixel_size); its
/// densities and thickness are taken from `p`.
inline OilSandSample sample_from_psd(const SieveCurve& curve, const OilSandParameters& p,
                                     const PsdSampleOptions& o, MicrographOptions mo = {}) {
    o.validate();
    p.validate();
    require(mo.water_mass_fraction == 0.0,
            "psd: the sieve-curve sample draws its water from water_fraction; leave the "
            "micrograph's water_mass_fraction at 0");
    const SieveCurve c = without_fines(curve, o.fines_cut);
    const std::vector<ClumpShape> shapes =
        o.shapes.count > 0 ? random_grain_shapes(o.shapes) : std::vector<ClumpShape>{};
    mo.bitumen_radius_px = p.bitumen_disc_radius / o.pixel_size;
    // A grain narrower than two of the smallest pebbles gets none (image.hpp): the fines cut,
    // the smallest grain, must span them.
    require(o.fines_cut / o.pixel_size >= 2.0 * mo.quartz_fill.min_radius,
            viscodem::detail::concat(
                "psd pixel_size_m = ", o.pixel_size, " leaves the smallest grains (", o.fines_cut,
                " m) under 2 quartz_min_radius_px = ", 2.0 * mo.quartz_fill.min_radius,
                " px: they would get no pebbles"));
    double kappa = std::numbers::pi / 4.0; // grain area / size^2
    if (!shapes.empty()) {
        kappa = 0.0;
        for (const auto& sh : shapes)
            kappa += sh.area / (sh.width * sh.width) / double(shapes.size());
    }
    const double d50 = c.size_at(50.0);
    const auto sizes = sizes_by_mass(c, double(o.grains) * kappa * d50 * d50, kappa, o.seed);
    PackOptions po;
    po.aspect = o.aspect;
    po.density = p.quartz_density;
    po.thickness = p.thickness;
    po.seed = o.seed;
    const double px = o.pixel_size;
    // The packing drawn as a label map (grain index where a pebble covers the pixel centre, -1
    // elsewhere) and the window kept of it: half a median grain in from the packing's walls, as
    // a micrograph crop cuts its grains. The walls then meet flat faces of many pebbles, not the
    // round tips of a few grains ordered against the packing walls: those rattled (wall stress
    // spikes of 15-25 %, and a contact stress 3-11 % off the walls' at the end).
    struct Drawn {
        PackedSample packed;
        int W = 0, H = 0, margin = 0;
        std::vector<std::int32_t> grain;
        bool inside(std::size_t k) const {
            const int x = int(k % std::size_t(W)), y = int(k / std::size_t(W));
            return x >= margin && y >= margin && x < W - margin && y < H - margin;
        }
        std::size_t window_pixels() const {
            return std::size_t(W - 2 * margin) * std::size_t(H - 2 * margin);
        }
    };
    const auto draw = [&](double porosity) {
        po.porosity = porosity;
        Drawn d{pack_grains(sizes, shapes, po), 0, 0, 0, {}};
        const Assembly& q = d.packed.assembly;
        require(q.body_count() < 65535,
                viscodem::detail::concat("psd: ", q.body_count(),
                                         " grains, more than a 16-bit label map "
                                         "holds"));
        const double wx = (d.packed.upper.x - d.packed.lower.x) / px;
        const double wy = (d.packed.upper.y - d.packed.lower.y) / px;
        require(wx * wy < 1e8, viscodem::detail::concat("psd: the phase map would be ", wx, " x ",
                                                        wy, " px; choose a larger pixel_size_m"));
        d.W = int(std::lround(wx));
        d.H = int(std::lround(wy));
        d.margin = int(std::lround(0.5 * d50 / px));
        require(d.W > 4 * d.margin + 8 && d.H > 4 * d.margin + 8,
                viscodem::detail::concat("psd: the packing (", d.W, " x ", d.H,
                                         " px) is too small for its grains; give more grains"));
        d.grain.assign(std::size_t(d.W) * std::size_t(d.H), -1);
        for (std::size_t k = 0; k < q.pebble_count(); ++k) {
            const Vec2 c0 = q.pebble_position[k] - d.packed.lower;
            viscodem::detail::for_pixels_in_disc(
                d.W, d.H, c0.x / px, d.H - c0.y / px, q.pebble_radius[k] / px, [&](std::size_t i) {
                    if (d.grain[i] < 0) d.grain[i] = std::int32_t(q.pebble_body[k]);
                });
        }
        return d;
    };
    const auto quartz_in_window = [](const Drawn& d) {
        std::size_t n = 0;
        for (std::size_t k = 0; k < d.grain.size(); ++k) n += d.grain[k] >= 0 && d.inside(k);
        return double(n) / double(d.window_pixels());
    };
    // Away from the packing's walls grains pack denser than on average: the porosity of the
    // packing is corrected (three times at most) until the window holds the quartz fraction
    // within half a point.
    double porosity = 1.0 - o.quartz_fraction;
    Drawn d = draw(porosity);
    double qw = quartz_in_window(d);
    for (int pass = 0; pass < 3 && std::fabs(qw - o.quartz_fraction) > 0.005; ++pass) {
        porosity = std::clamp(1.0 - (1.0 - porosity) * o.quartz_fraction / qw, 0.2, 0.95);
        d = draw(porosity);
        qw = quartz_in_window(d);
    }
    if (std::fabs(qw - o.quartz_fraction) > 0.01)
        throw input_error(viscodem::detail::concat(
            "psd: the packing's window holds quartz ", qw, " after 4 packings, not ",
            o.quartz_fraction, " within 0.01; try another seed or more grains (", o.grains, ")"));
    const int W = d.W, H = d.H;
    const std::size_t npx = d.grain.size(), window = d.window_pixels();
    const std::vector<std::int32_t>& grain = d.grain;

    // Pore pixels: water films on grains taken in a seeded random order until the water's
    // area is reached, then air where the pore is widest, bitumen in the rest (counted in the
    // window).
    std::vector<std::uint8_t> pore(npx), code(npx, 1); // 0 quartz, 1 bitumen, 2 water, 3 air
    for (std::size_t k = 0; k < npx; ++k) {
        pore[k] = grain[k] < 0;
        if (!pore[k]) code[k] = 0;
    }
    const std::vector<double> depth = distance_to_outside(pore, W, H);
    const auto water_px = std::size_t(std::lround(o.water_fraction * double(window)));
    const std::size_t wet =
        lay_water_films(code, grain, d.packed.assembly.body_count(), W, H, water_px,
                        {.thickness_px = o.water_film_px, .seed = o.seed + 17},
                        [&](std::size_t k) { return d.inside(k); });
    require(wet == water_px, viscodem::detail::concat("psd: the films of all grains hold ", wet,
                                                      " px, short of the ", water_px,
                                                      " px of water; raise water_film_px"));
    const double air = 1.0 - o.quartz_fraction - o.bitumen_fraction - o.water_fraction;
    const auto air_px = std::size_t(std::lround(std::max(0.0, air) * double(window)));
    std::vector<std::size_t> open;
    for (std::size_t k = 0; k < npx; ++k)
        if (code[k] == 1 && d.inside(k)) open.push_back(k);
    require(air_px <= open.size(), "psd: the pores are too small for the air fraction");
    const std::size_t n_air = air_px;
    std::partial_sort(open.begin(), open.begin() + std::ptrdiff_t(n_air), open.end(),
                      [&](std::size_t a, std::size_t b) {
                          return depth[a] != depth[b] ? depth[a] > depth[b] : a < b;
                      });
    for (std::size_t k = 0; k < n_air; ++k) code[open[k]] = 3;

    MicrographInfo info;
    info.image = "phase map drawn from the sieve-curve packing";
    info.pixel_size = px;
    const std::array<Rgb, 4> col{info.colours.quartz, info.colours.bitumen, info.colours.water,
                                 info.colours.air};
    RgbImage img{W, H, std::vector<std::uint8_t>(3 * npx)};
    GreyImage16 labels{W, H, std::vector<std::uint16_t>(npx, 0)};
    for (std::size_t k = 0; k < npx; ++k) {
        for (std::size_t ch = 0; ch < 3; ++ch) img.rgb[3 * k + ch] = col[code[k]][ch];
        if (grain[k] >= 0) labels.value[k] = std::uint16_t(grain[k] + 1);
    }
    mo.quartz_density = p.quartz_density;
    mo.bitumen_density = p.bitumen_density;
    mo.thickness = p.thickness;
    mo.crop_x = mo.crop_y = d.margin;
    mo.crop_width = W - 2 * d.margin;
    mo.crop_height = H - 2 * d.margin;
    OilSandSample s = sample_from_micrograph_data(sample_from_micrograph(img, &labels, info, mo));
    s.source = "sieve curve";
    return s;
}

} // namespace viscodem::oilsand
