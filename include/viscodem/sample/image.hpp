#pragma once
// A sample from a segmented micrograph: a phase-map PNG (one RGB colour per phase), an optional
// 16-bit grain-label PNG and a JSON beside them (pixel size, phase colours).
//
//   quartz   one rigid clump per grain label (per 4-connected quartz region without labels),
//            filled with pebbles by fill_pixels (clump.hpp) at the resolution quartz_fill
//            (max_radius in px sets the count); with match_area the radii then grow by a common
//            amount (<= max_dilation px) so the union area equals the grain's pixel area: the
//            quartz mass is kept. Mass properties are those of the pebble union (exact);
//   bitumen  discs centred on bitumen pixels: a hexagonal lattice of radius bitumen_radius_px
//            (spacing a = r sqrt(2 pi / sqrt 3): disc area = cell area, neighbours overlap by
//            0.095 r), then, largest hole first, discs down to bitumen_min_fraction r in what is
//            left, until
//            their area equals the bitumen pixel area (the bitumen mass is kept) or no room is
//            left. Discs may cover water pixels and quartz pixels no pebble covers;
//   water    not particles. Each 8-connected water region is recorded (area, pixels, the
//            pebbles it wets, the pairs of wetted pebbles of different bodies within
//            bridge_gap_px of each other): the candidate liquid bridges. The caller sets the
//            bridge volume V_b = (total water area x t) / number of bridges (docs/contact-laws.md,
//            docs/parameters.md). With water_mass_fraction set, water films are first laid on
//            grains (water_films.hpp) until the map holds that much water by mass: the image
//            resolves only the larger pockets of the connate water. The films wet their grains'
//            pebbles and join the water regions, but take no room from the bitumen discs (placed on
//            the image's bitumen): their area is booked as water, out of the bitumen;
//   air      void.
// Every initial overlap stays within max_overlap (0.2) of the smaller radius for bitumen discs
// (which never cross the box edge: a disc cut to fit the box would lose bitumen) and within
// quartz_max_overlap (0.05) between quartz pebbles of different grains and at the box edge, so the
// engine accepts the sample with Settings::max_initial_overlap = max_overlap. Those overlaps are a
// pre-stress (far above the contact forces of a 100 kPa consolidation): relax them (LocalDamping,
// walls held) before loading.
//
// Phase fractions (MicrographSample::sample_fractions) are particle areas over the box area; with
// the defaults the shipped 1000 x 750 px image gives quartz 0.661 / 0.662, bitumen 0.297 / 0.306,
// air 0.019 / 0.009 (sample / image). Thin bitumen films (narrower than about 2 bitumen radii)
// hold few discs: without water films beside them, bitumen comes out short.
//
// Coordinates: x to the right, y up; pixel (px, py) of the (cropped) image, py counted from the
// top, has its centre at ((px + 0.5) s, (H − py − 0.5) s), s the pixel size. The box is
// [0, W s] x [0, H s]; no walls are added.
//
// The images come in as pixels (core/raster.hpp); io/micrograph.hpp reads them and the JSON from
// files.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <queue>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/raster.hpp"
#include "viscodem/detect/broad_phase.hpp"
#include "viscodem/sample/clump.hpp"
#include "viscodem/sample/water_films.hpp"

namespace viscodem {

using Rgb = std::array<std::uint8_t, 3>;

/// Phase colours, in the order of the phase codes used here: quartz, bitumen, water, air.
struct PhaseColours {
    Rgb quartz{205, 200, 190};
    Rgb bitumen{25, 22, 20};
    Rgb water{40, 110, 230};
    Rgb air{255, 255, 255};
};

/// Area fractions of the four phases [-].
struct PhaseFractions {
    double quartz = 0.0, bitumen = 0.0, water = 0.0, air = 0.0;
};

/// What the JSON beside a micrograph says (read_micrograph_json, io/micrograph.hpp). Paths are
/// resolved against the JSON's folder.
struct MicrographInfo {
    std::string image;         ///< phase map PNG
    std::string grain_labels;  ///< 16-bit label PNG; empty: none
    double pixel_size = 0.0;   ///< [m]
    int width = 0, height = 0; ///< [px] as stated (0: not stated)
    PhaseColours colours;
    bool synthetic = false; ///< the JSON says the data are synthetic
};

struct MicrographOptions {
    /// Quartz pebbles, lengths in pixels: the resolution. The default gives about 2500 pebbles
    /// for the shipped 1000 x 750 px image.
    FillOptions quartz_fill{.max_radius = 20.0,
                            .min_radius = 2.5,
                            .coverage = 0.95,
                            .max_pebbles = 24,
                            .match_area = true,
                            .max_dilation = 1.5};
    double bitumen_radius_px = 7.0;    ///< bitumen disc radius [px]: the largest
    double bitumen_min_fraction = 0.3; ///< smallest bitumen disc, as a fraction of the largest
    /// Largest initial overlap of a bitumen disc (with quartz or another disc; none with the box
    /// edge), as a fraction of the smaller radius. Construct the Simulation with
    /// Settings::max_initial_overlap >= this. 0.2 keeps the phase fractions of the shipped
    /// image within 1 point; 0.1 leaves the bitumen about 4 points short (thin films between
    /// grains hold few discs). Overlaps are a pre-stress: relax them before loading.
    double max_overlap = 0.2;
    /// Largest initial overlap between quartz pebbles of different grains and with the box
    /// edge (stiff contacts: keep it small) [-].
    double quartz_max_overlap = 0.05;
    double bridge_gap_px = 2.0;     ///< wetted pebbles closer than this make a candidate bridge
    double quartz_density = 2650.0; ///< [kg/m^3] standard (docs/parameters.md)
    double bitumen_density = 1010.0;
    double thickness = 1.0; ///< [m]
    /// Water by mass (over quartz + bitumen + water) the map is to hold: where it holds less,
    /// water films are laid on its grains (water_films.hpp), taken from the bitumen beside
    /// them. 0: the map's water as drawn.
    double water_mass_fraction = 0.0;
    double water_density = 1000.0;  ///< [kg/m^3], for water_mass_fraction
    WaterFilmOptions water_films{}; ///< film thickness [px] and the grains' order
    int colour_tolerance = 0; ///< largest per-channel difference still matching a phase colour
    /// Crop [px] (from the top-left corner); crop_width = 0: the whole image.
    int crop_x = 0, crop_y = 0, crop_width = 0, crop_height = 0;

    /// A few hundred pebbles: the centre 300 x 225 px of the image (about 1/11 of its area).
    static MicrographOptions quick(int image_width, int image_height) {
        MicrographOptions o;
        o.crop_width = std::min(300, image_width);
        o.crop_height = std::min(225, image_height);
        o.crop_x = (image_width - o.crop_width) / 2;
        o.crop_y = (image_height - o.crop_height) / 2;
        return o;
    }

    void validate() const {
        quartz_fill.validate();
        require_positive("bitumen_radius_px", bitumen_radius_px);
        require(
            bitumen_min_fraction > 0.0 && bitumen_min_fraction <= 1.0,
            detail::concat("bitumen_min_fraction must be in (0, 1], got ", bitumen_min_fraction));
        require(max_overlap >= 0.0 && max_overlap < 1.0,
                detail::concat("max_overlap must be in [0, 1), got ", max_overlap));
        require(quartz_max_overlap >= 0.0 && quartz_max_overlap < 1.0,
                detail::concat("quartz_max_overlap must be in [0, 1), got ", quartz_max_overlap));
        require_non_negative("bridge_gap_px", bridge_gap_px);
        require_positive("quartz_density [kg/m^3]", quartz_density);
        require_positive("bitumen_density [kg/m^3]", bitumen_density);
        require_positive("thickness [m]", thickness);
        require(colour_tolerance >= 0 && colour_tolerance < 128,
                detail::concat("colour_tolerance must be in [0, 128), got ", colour_tolerance));
        require(crop_x >= 0 && crop_y >= 0 && crop_width >= 0 && crop_height >= 0,
                "crop offsets and sizes must be >= 0");
        require(
            water_mass_fraction >= 0.0 && water_mass_fraction <= 0.49,
            detail::concat("water_mass_fraction must be in [0, 0.49], got ", water_mass_fraction));
        require_positive("water_density [kg/m^3]", water_density);
        require(
            water_films.thickness_px >= 1.0,
            detail::concat("water film thickness must be >= 1 px, got ", water_films.thickness_px));
    }
};

/// A connected water region and what it wets.
struct WaterRegion {
    double area = 0.0;                 ///< [m^2]
    Vec2 centroid{};                   ///< [m]
    std::vector<Vec2> pixels;          ///< pixel centres [m], for drawing
    std::vector<std::uint32_t> wetted; ///< pebbles within one pixel of the region
    /// Pebble pairs (i < j, different bodies, both wetted) with a gap below bridge_gap_px.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bridges;
};

struct MicrographSample {
    Assembly assembly; ///< clumps first (one body per grain), then bitumen discs
    Vec2 lower{}, upper{};
    double pixel_size = 0.0;
    std::vector<WaterRegion> water;
    double water_area = 0.0;          ///< [m^2]
    std::size_t grains = 0;           ///< clumps made
    std::size_t grains_too_small = 0; ///< grains thinner than 2 min_radius: left out
    std::size_t quartz_pebbles = 0, bitumen_discs = 0;
    PhaseFractions image_fractions; ///< pixel counts of the (cropped) map, films as water
    PhaseFractions drawn_fractions; ///< pixel counts of the (cropped) image as drawn
    /// Pixels of water films (water_mass_fraction): water regions in the map, but bitumen
    /// to the disc placement; booked as water, out of the bitumen, in the fractions.
    std::size_t water_film_pixels = 0;
    double water_film_area = 0.0; ///< [m^2], inside water_area
    /// Particle areas over the box area: quartz = sum of the clumps' union areas, bitumen =
    /// sum of pi r^2 (the mass fractions divided by rho t) less the films' area, water =
    /// recorded water area (films included), air = the rest (void).
    PhaseFractions sample_fractions;
};

namespace detail {
/// Calls f(k) for the row-major index k of every pixel of a w x h raster whose centre lies in
/// the disc of centre (fx, fy) and radius rp, all in pixels (row 0 at the top).
template <class F>
void for_pixels_in_disc(int w, int h, double fx, double fy, double rp, F&& f) {
    const int x0 = std::max(0, int(std::floor(fx - rp))), x1 = std::min(w - 1, int(fx + rp));
    const int y0 = std::max(0, int(std::floor(fy - rp))), y1 = std::min(h - 1, int(fy + rp));
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const double dx = x + 0.5 - fx, dy = y + 0.5 - fy;
            if (dx * dx + dy * dy <= rp * rp) f(std::size_t(y) * std::size_t(w) + std::size_t(x));
        }
}

/// Largest r with overlap(r, r_other, d) <= m min(r, r_other).
inline double admissible_radius(double r_other, double d, double m) {
    if (d >= (2.0 - m) * r_other) return d - (1.0 - m) * r_other; // r >= r_other branch
    return std::max(0.0, (d - r_other) / (1.0 - m));
}
} // namespace detail

/// Builds the sample from the phase map and, when not null, the grain labels.
inline MicrographSample sample_from_micrograph(const RgbImage& phases, const GreyImage16* labels,
                                               const MicrographInfo& info,
                                               const MicrographOptions& opt) {
    opt.validate();
    require_positive("micrograph pixel size [m]", info.pixel_size);
    if (info.width && info.height && (info.width != phases.width || info.height != phases.height))
        throw input_error(detail::concat("micrograph '", info.image, "' is ", phases.width, " x ",
                                         phases.height, " px, its JSON says ", info.width, " x ",
                                         info.height));
    if (labels && (labels->width != phases.width || labels->height != phases.height))
        throw input_error(detail::concat("grain labels '", info.grain_labels, "' are ",
                                         labels->width, " x ", labels->height,
                                         " px but the phase map '", info.image, "' is ",
                                         phases.width, " x ", phases.height, " px"));
    const int cx = opt.crop_x, cy = opt.crop_y;
    const int W = opt.crop_width ? opt.crop_width : phases.width - cx;
    const int H = opt.crop_height ? opt.crop_height : phases.height - cy;
    require(W > 0 && H > 0 && cx + W <= phases.width && cy + H <= phases.height,
            detail::concat("crop (", cx, ", ", cy, ") size ", W, " x ", H, " px is not inside the ",
                           phases.width, " x ", phases.height, " px image"));
    const double s = info.pixel_size;

    // Phase codes: 0 quartz, 1 bitumen, 2 water, 3 air.
    const std::array<Rgb, 4> col{info.colours.quartz, info.colours.bitumen, info.colours.water,
                                 info.colours.air};
    std::vector<std::uint8_t> code(std::size_t(W) * H);
    std::array<std::size_t, 4> count{};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int found = -1;
            for (int p = 0; p < 4 && found < 0; ++p) {
                bool ok = true;
                for (int c = 0; c < 3; ++c)
                    ok = ok && std::abs(int(phases.channel(cx + x, cy + y, c)) - int(col[p][c])) <=
                                   opt.colour_tolerance;
                if (ok) found = p;
            }
            if (found < 0) {
                const auto ch = [&](int c) { return int(phases.channel(cx + x, cy + y, c)); };
                throw input_error(detail::concat(
                    "micrograph '", info.image, "': pixel (", cx + x, ", ", cy + y,
                    ") has colour (", ch(0), ", ", ch(1), ", ", ch(2),
                    "), which matches no phase colour (quartz (", int(col[0][0]), ", ",
                    int(col[0][1]), ", ", int(col[0][2]), "), bitumen (", int(col[1][0]), ", ",
                    int(col[1][1]), ", ", int(col[1][2]), "), water (", int(col[2][0]), ", ",
                    int(col[2][1]), ", ", int(col[2][2]), "), air (", int(col[3][0]), ", ",
                    int(col[3][1]), ", ", int(col[3][2]), "))"));
            }
            code[std::size_t(y) * W + x] = std::uint8_t(found);
            ++count[std::size_t(found)];
        }
    MicrographSample out;
    out.pixel_size = s;
    out.lower = {0.0, 0.0};
    out.upper = {W * s, H * s};
    out.assembly.thickness = opt.thickness;
    const double npx = double(W) * H;
    const auto fractions = [&] {
        return PhaseFractions{count[0] / npx, count[1] / npx, count[2] / npx, count[3] / npx};
    };
    out.drawn_fractions = fractions();

    // Grain id per quartz pixel: the label, or a 4-connected region.
    std::vector<std::int32_t> grain(code.size(), -1);
    std::int32_t n_grains = 0;
    const auto flood = [&](const std::vector<std::uint8_t>& map, std::uint8_t phase_code,
                           std::vector<std::int32_t>& id, bool eight) {
        std::int32_t n = 0;
        std::vector<std::size_t> stack;
        for (std::size_t k = 0; k < code.size(); ++k) {
            if (map[k] != phase_code || id[k] >= 0) continue;
            id[k] = n;
            stack.push_back(k);
            while (!stack.empty()) {
                const std::size_t q = stack.back();
                stack.pop_back();
                const int qx = int(q % std::size_t(W)), qy = int(q / std::size_t(W));
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        if ((dx == 0 && dy == 0) || (!eight && dx != 0 && dy != 0)) continue;
                        const int x = qx + dx, y = qy + dy;
                        if (x < 0 || y < 0 || x >= W || y >= H) continue;
                        const std::size_t r = std::size_t(y) * W + x;
                        if (map[r] == phase_code && id[r] < 0) {
                            id[r] = n;
                            stack.push_back(r);
                        }
                    }
            }
            ++n;
        }
        return n;
    };
    if (labels) {
        std::unordered_map<std::uint16_t, std::int32_t> index;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t k = std::size_t(y) * W + x;
                if (code[k] != 0) continue;
                const std::uint16_t l = labels->at(cx + x, cy + y);
                if (l == 0)
                    throw input_error(detail::concat("grain labels '", info.grain_labels,
                                                     "': quartz pixel (", cx + x, ", ", cy + y,
                                                     ") has label 0 (outside any grain)"));
                const auto [it, fresh] = index.try_emplace(l, n_grains);
                if (fresh) ++n_grains;
                grain[k] = it->second;
            }
    } else {
        n_grains = flood(code, 0, grain, false);
    }
    // The map the water regions are found in: the image's, with the films laid. The films
    // take no room from the bitumen discs (a 10 nm film is a few thousandths of a pixel), so
    // the discs are placed on the image's own bitumen; the films' area is booked as water in
    // the fractions, out of the bitumen beside them.
    std::vector<std::uint8_t> wet = code;
    if (opt.water_mass_fraction > 0.0) {
        // Bitumen pixels x become water: rho_w (n_w + x) = w (rho_q n_q + rho_b (n_b - x) +
        // rho_w (n_w + x)).
        const double w = opt.water_mass_fraction, rq = opt.quartz_density, rb = opt.bitumen_density,
                     rw = opt.water_density;
        const double nq = double(count[0]), nb = double(count[1]), nw = double(count[2]);
        const double x = (w * (rq * nq + rb * nb + rw * nw) - rw * nw) / (rw * (1.0 - w) + w * rb);
        if (x < -0.5)
            throw input_error(detail::concat("water_mass_fraction = ", w, ": the micrograph '",
                                             info.image, "' already holds more water (",
                                             rw * nw / (rq * nq + rb * nb + rw * nw),
                                             " by mass); films can only add water"));
        const auto wanted = std::size_t(std::max(0.0, std::round(x)));
        if (wanted > count[1])
            throw input_error(detail::concat("water_mass_fraction = ", w, " needs ", wanted,
                                             " px of water films in '", info.image,
                                             "', more than all its ", count[1], " bitumen pixels"));
        out.water_film_pixels = lay_water_films(wet, grain, std::size_t(n_grains), W, H, wanted,
                                                opt.water_films, [](std::size_t) { return true; });
        if (out.water_film_pixels < wanted)
            throw input_error(detail::concat("water_mass_fraction = ", w, " needs ", wanted,
                                             " px of water films in '", info.image, "', but films ",
                                             opt.water_films.thickness_px,
                                             " px thick (water_film_px) on every grain hold ",
                                             out.water_film_pixels, "; raise the film thickness"));
    }
    const double film_px = double(out.water_film_pixels);
    out.image_fractions = fractions();
    out.image_fractions.bitumen -= film_px / npx;
    out.image_fractions.water += film_px / npx;

    // Fill each grain.
    struct Box {
        int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    };
    std::vector<Box> box(static_cast<std::size_t>(n_grains));
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const auto g = grain[std::size_t(y) * W + x];
            if (g < 0) continue;
            Box& b = box[std::size_t(g)];
            b = {std::min(b.x0, x), std::min(b.y0, y), std::max(b.x1, x), std::max(b.y1, y)};
        }
    std::vector<std::vector<PebbleSpec>> grain_pebbles(
        static_cast<std::size_t>(n_grains)); // pixel units
    for (std::int32_t g = 0; g < n_grains; ++g) {
        const Box& b = box[std::size_t(g)];
        const int bw = b.x1 - b.x0 + 1, bh = b.y1 - b.y0 + 1;
        std::vector<std::uint8_t> mask(std::size_t(bw) * bh, 0);
        for (int y = 0; y < bh; ++y)
            for (int x = 0; x < bw; ++x)
                mask[std::size_t(y) * bw + x] = grain[std::size_t(b.y0 + y) * W + (b.x0 + x)] == g;
        auto peb = fill_pixels(mask, bw, bh, opt.quartz_fill, phase::quartz);
        for (auto& p : peb) p.center += Vec2{double(b.x0), double(b.y0)};
        grain_pebbles[std::size_t(g)] = std::move(peb);
    }

    // Pebbles of different grains may overlap where their outlines touch (staircase outlines,
    // dilation): shrink the larger of a pair that overlaps by more than max_overlap of the
    // smaller radius.
    const double m = opt.max_overlap * (1.0 - 1e-6); // round-off margin to the engine's test
    const double mq = opt.quartz_max_overlap * (1.0 - 1e-6);
    const double quartz_cell = 2.0 * (opt.quartz_fill.max_radius + opt.quartz_fill.max_dilation);
    std::vector<std::pair<std::int32_t, std::uint32_t>> qref;
    std::vector<Vec2> qcentre;
    for (std::int32_t g = 0; g < n_grains; ++g)
        for (std::uint32_t k = 0; k < grain_pebbles[std::size_t(g)].size(); ++k) {
            qcentre.push_back(grain_pebbles[std::size_t(g)][k].center);
            qref.push_back({g, k});
        }
    // The shrinking below depends on the order pairs are met in: the grid's order is fixed.
    CellGrid qgrid;
    qgrid.build(qcentre, quartz_cell);
    const auto qpeb = [&](std::uint32_t id) -> PebbleSpec& {
        return grain_pebbles[std::size_t(qref[id].first)][qref[id].second];
    };
    for (std::uint32_t id = 0; id < qref.size(); ++id)
        qgrid.for_each_near(qpeb(id).center, quartz_cell, [&](std::uint32_t o) {
            if (o <= id || qref[o].first == qref[id].first) return;
            PebbleSpec &a = qpeb(id), &b = qpeb(o);
            const double d = norm(a.center - b.center);
            if (a.radius + b.radius - d <= mq * std::min(a.radius, b.radius)) return;
            PebbleSpec& big = a.radius >= b.radius ? a : b;
            const PebbleSpec& other = a.radius >= b.radius ? b : a;
            big.radius =
                std::max(0.05 * big.radius, detail::admissible_radius(other.radius, d, mq));
        });

    for (std::uint32_t id = 0; id < qref.size(); ++id) { // the box edges, as walls
        PebbleSpec& q = qpeb(id);
        const double edge = std::min({q.center.x, q.center.y, W - q.center.x, H - q.center.y});
        q.radius = std::min(q.radius, edge / (1.0 - mq));
    }

    const auto world = [&](Vec2 px) { return Vec2{px.x * s, (H - px.y) * s}; };
    double quartz_area = 0.0;
    for (std::int32_t g = 0; g < n_grains; ++g) {
        const auto& peb = grain_pebbles[std::size_t(g)];
        if (peb.empty()) {
            ++out.grains_too_small;
            continue;
        }
        std::vector<PebbleSpec> w;
        for (const auto& p : peb) w.push_back({world(p.center), p.radius * s, phase::quartz});
        const MassProperties mp = clump_mass_properties(w, opt.quartz_density, opt.thickness);
        quartz_area += mp.mass / (opt.quartz_density * opt.thickness);
        out.assembly.add_rigid_body(w, mp);
        ++out.grains;
        out.quartz_pebbles += w.size();
    }

    // Bitumen discs (pixel units), placed until their area equals the bitumen pixel area.
    // First a hexagonal lattice of radius r_b and spacing a = r_b sqrt(2 pi / sqrt 3): disc area
    // = cell area, so open bitumen keeps its area; lattice neighbours overlap by 0.095 r_b.
    // Then the largest holes left, down to bitumen_min_fraction r_b. A disc goes wherever the
    // admissible radius (every overlap within max_overlap of the smaller radius, none with the
    // box edges) allows.
    const double rb = opt.bitumen_radius_px;
    const double target_bitumen = double(count[1]);
    const double reach = 2.0 * rb + opt.quartz_fill.max_radius + opt.quartz_fill.max_dilation;
    CellGrid bgrid; // the discs placed so far
    bgrid.cover({0.0, 0.0}, {double(W), double(H)}, reach);
    std::vector<PebbleSpec> bdiscs;
    const auto admissible = [&](Vec2 c) {
        // The box edge is a wall, not a neighbour: a disc crossing it would be cut to fit
        // before the run (oilsand's clean-up), and the bitumen it held outside the box lost.
        double r = std::min({c.x, c.y, W - c.x, H - c.y, rb});
        qgrid.for_each_near(c, reach, [&](std::uint32_t o) {
            const PebbleSpec& q = qpeb(o);
            r = std::min(r, detail::admissible_radius(q.radius, norm(q.center - c), m));
        });
        bgrid.for_each_near(c, reach, [&](std::uint32_t o) {
            r = std::min(
                r, detail::admissible_radius(bdiscs[o].radius, norm(bdiscs[o].center - c), m));
        });
        return r;
    };
    double bitumen_px = 0.0;
    std::vector<double> free(code.size(), 0.0);
    const auto place = [&](Vec2 c, double r) {
        bgrid.insert(c, std::uint32_t(bdiscs.size()));
        bdiscs.push_back({c, r, phase::bitumen});
        bitumen_px += std::numbers::pi * r * r;
        const int R = int(std::ceil(r + 2.0 * rb));
        const int x = int(c.x), y = int(c.y);
        for (int yy = std::max(0, y - R); yy <= std::min(H - 1, y + R); ++yy)
            for (int xx = std::max(0, x - R); xx <= std::min(W - 1, x + R); ++xx) {
                const std::size_t q = std::size_t(yy) * W + xx;
                if (code[q] != 1) continue;
                const double d = std::hypot(xx + 0.5 - c.x, yy + 0.5 - c.y);
                free[q] = std::min(free[q], detail::admissible_radius(r, d, m) + 1e-9);
            }
    };
    std::vector<std::uint32_t> order;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t k = std::size_t(y) * W + x;
            if (code[k] != 1) continue;
            free[k] = admissible({x + 0.5, y + 0.5}) + 1e-9;
            order.push_back(std::uint32_t(k));
        }
    const double a = rb * std::sqrt(2.0 * std::numbers::pi / std::sqrt(3.0));
    for (int j = 0; (j + 0.5) * a * std::sqrt(3.0) / 2.0 < H && bitumen_px < target_bitumen; ++j)
        for (int i = 0; bitumen_px < target_bitumen; ++i) {
            const Vec2 c{(i + 0.5 + 0.5 * (j & 1)) * a, (j + 0.5) * a * std::sqrt(3.0) / 2.0};
            if (c.x >= W) break;
            if (code[std::size_t(c.y) * W + std::size_t(c.x)] != 1) continue;
            if (admissible(c) >= rb) place(c, rb);
        }
    // Largest hole first: free[k] is the exact admissible radius at pixel k (kept up to date by
    // place), so the heap pops the pixel that takes the largest disc; entries made stale by a
    // later disc go back in with their new value.
    const double r_min = opt.bitumen_min_fraction * rb;
    std::priority_queue<std::pair<double, std::uint32_t>> heap;
    for (const auto k : order)
        if (free[k] >= r_min) heap.push({free[k], k});
    while (!heap.empty() && bitumen_px < target_bitumen) {
        const auto [bound, k] = heap.top();
        heap.pop();
        if (bound > free[k]) {
            if (free[k] >= r_min) heap.push({free[k], k});
            continue;
        }
        const Vec2 c{double(k % std::size_t(W)) + 0.5, double(k / std::size_t(W)) + 0.5};
        double r = std::min(admissible(c), rb);
        if (r < r_min) continue;
        // The last disc only as large as the remaining area asks (not below the floor).
        const double rest = std::sqrt((target_bitumen - bitumen_px) / std::numbers::pi);
        r = std::max(std::min(r, rest), r_min);
        place(c, r);
    }
    double bitumen_area = 0.0;
    for (const auto& p : bdiscs) {
        out.assembly.add_disc({.center = world(p.center),
                               .radius = p.radius * s,
                               .density = opt.bitumen_density,
                               .phase = phase::bitumen});
        bitumen_area += std::numbers::pi * p.radius * p.radius * s * s;
        ++out.bitumen_discs;
    }

    // Water regions and what they wet.
    std::vector<std::int32_t> wid(code.size(), -1);
    const std::int32_t n_water = flood(wet, 2, wid, true);
    out.water.resize(std::size_t(n_water));
    Assembly& as = out.assembly;
    CellGrid all;
    all.build(as.pebble_position, 2.0 * std::max(rb, opt.quartz_fill.max_radius) * s);
    double r_max = 0.0;
    for (std::uint32_t p = 0; p < as.pebble_count(); ++p)
        r_max = std::max(r_max, as.pebble_radius[p]);
    std::vector<std::int32_t> seen(as.pebble_count(), -1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const auto w = wid[std::size_t(y) * W + x];
            if (w < 0) continue;
            WaterRegion& reg = out.water[std::size_t(w)];
            const Vec2 c = world({x + 0.5, y + 0.5});
            reg.pixels.push_back(c);
            reg.area += s * s;
            reg.centroid += c;
            all.for_each_near(c, r_max + s, [&](std::uint32_t p) {
                if (seen[p] == w) return;
                if (norm(as.pebble_position[p] - c) <= as.pebble_radius[p] + s) {
                    seen[p] = w;
                    reg.wetted.push_back(p);
                }
            });
        }
    for (auto& reg : out.water) {
        reg.centroid = reg.centroid / double(reg.pixels.size());
        out.water_area += reg.area;
        std::sort(reg.wetted.begin(), reg.wetted.end());
        for (std::size_t u = 0; u < reg.wetted.size(); ++u)
            for (std::size_t v = u + 1; v < reg.wetted.size(); ++v) {
                const auto i = reg.wetted[u], j = reg.wetted[v];
                if (as.pebble_body[i] == as.pebble_body[j]) continue;
                const double gap = norm(as.pebble_position[j] - as.pebble_position[i]) -
                                   as.pebble_radius[i] - as.pebble_radius[j];
                if (gap < opt.bridge_gap_px * s) reg.bridges.push_back({i, j});
            }
    }
    const double box_area = W * s * H * s;
    const double film_area = film_px * s * s;
    out.water_film_area = film_area;
    out.sample_fractions = {
        quartz_area / box_area, (bitumen_area - film_area) / box_area, out.water_area / box_area,
        1.0 - (quartz_area + bitumen_area + out.water_area - film_area) / box_area};
    return out;
}

/// An assembly drawn as a phase map, and the fractions of its pixels.
struct PhaseImage {
    RgbImage image;
    PhaseFractions fractions;
};

/// Rasterises the assembly at `pixel_size` [m] into an image coloured by phase (pixel centres
/// inside a pebble take its phase; quartz drawn over bitumen over water). The frame is
/// [lower, upper], or the bounding box of pebbles and walls when lower == upper. Water regions,
/// when given, are drawn from their pixels. write_phase_png (io/micrograph.hpp) writes it.
inline PhaseImage phase_image(const Assembly& a, double pixel_size,
                              std::span<const WaterRegion> water = {}, Vec2 lower = {},
                              Vec2 upper = {}, const PhaseColours& colours = {}) {
    require_positive("phase image pixel size [m]", pixel_size);
    if (lower == upper) {
        require(a.pebble_count() > 0 || !a.walls.empty(), "phase image: empty assembly");
        lower = {1e300, 1e300};
        upper = {-1e300, -1e300};
        const auto take = [&](Vec2 lo, Vec2 hi) {
            lower = {std::min(lower.x, lo.x), std::min(lower.y, lo.y)};
            upper = {std::max(upper.x, hi.x), std::max(upper.y, hi.y)};
        };
        for (std::size_t p = 0; p < a.pebble_count(); ++p) {
            const Vec2 r{a.pebble_radius[p], a.pebble_radius[p]};
            take(a.pebble_position[p] - r, a.pebble_position[p] + r);
        }
        for (const auto& w : a.walls) {
            take(w.a, w.a);
            take(w.b, w.b);
        }
    }
    const int W = int(std::lround((upper.x - lower.x) / pixel_size));
    const int H = int(std::lround((upper.y - lower.y) / pixel_size));
    require(W > 0 && H > 0 && double(W) * H < 1e8,
            detail::concat("phase image: ", W, " x ", H, " px; choose another pixel size"));
    std::vector<std::uint8_t> code(std::size_t(W) * H, 3);
    const auto paint = [&](Vec2 c, double r, std::uint8_t v) {
        detail::for_pixels_in_disc(W, H, (c.x - lower.x) / pixel_size, (upper.y - c.y) / pixel_size,
                                   r / pixel_size,
                                   [&](std::size_t k) { code[k] = std::min(code[k], v); });
    };
    for (const auto& reg : water)
        for (const Vec2 p : reg.pixels) paint(p, 0.5 * pixel_size, 2);
    for (std::size_t p = 0; p < a.pebble_count(); ++p) {
        const PhaseId ph = a.pebble_phase[p];
        paint(a.pebble_position[p], a.pebble_radius[p],
              ph == phase::quartz    ? 0
              : ph == phase::bitumen ? 1
              : ph == phase::water   ? 2
                                     : 3);
    }
    const std::array<Rgb, 4> col{colours.quartz, colours.bitumen, colours.water, colours.air};
    RgbImage img{W, H, std::vector<std::uint8_t>(std::size_t(W) * H * 3)};
    std::array<std::size_t, 4> n{};
    for (std::size_t k = 0; k < code.size(); ++k) {
        ++n[code[k]];
        for (int c = 0; c < 3; ++c) img.rgb[3 * k + std::size_t(c)] = col[code[k]][std::size_t(c)];
    }
    const double t = double(code.size());
    return {std::move(img), {n[0] / t, n[1] / t, n[2] / t, n[3] / t}};
}

} // namespace viscodem
