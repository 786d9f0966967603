#pragma once
// A library of random grain outlines as clump shapes, for samples generated from a sieve curve
// (pack.hpp): sand grains are neither discs nor all alike. Each outline is an ellipse of aspect
// ratio b/a drawn uniformly in [aspect_min, aspect_max], its radius perturbed by three low
// Fourier modes (k = 2, 3, 4, random phases, amplitude `roughness`), turned into a polygon and
// filled with pebbles (clump.hpp, clump_from_polygon). The defaults describe subangular to
// subrounded quartz (ASSUMED: Athabasca sand grains are mostly subangular with aspect ratios
// around 0.6-0.8); shapes are normalised to unit minimum width, the sieve size.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/sample/clump.hpp"

namespace viscodem {

struct GrainShapeOptions {
    std::size_t count = 8;                      ///< distinct outlines
    double aspect_min = 0.55, aspect_max = 0.9; ///< minor / major axis [-]
    double roughness = 0.06;                    ///< relative amplitude of each Fourier mode [-]
    int vertices = 48;                          ///< polygon vertices per outline
    int max_pebbles = 8;                        ///< per grain: the cost of a grain in contacts
    double min_pebble = 0.12;                   ///< smallest pebble radius / grain width [-]
    std::uint64_t seed = 1;

    void validate() const {
        require(count <= 1000, detail::concat("grain shapes: count must be <= 1000, got ", count));
        require(aspect_min > 0.0 && aspect_min <= aspect_max && aspect_max <= 1.0,
                detail::concat("grain shapes: need 0 < aspect_min <= aspect_max <= 1, got ",
                               aspect_min, " and ", aspect_max));
        // Three modes of 0.15 bend the radius by up to 45 % and make the outline deeply
        // concave (concavities start near 0.07): beyond that the outlines stop looking like sand.
        require(roughness >= 0.0 && roughness <= 0.15,
                detail::concat("grain shapes: roughness must be in [0, 0.15], got ", roughness));
        require(vertices >= 8,
                detail::concat("grain shapes: vertices must be >= 8, got ", vertices));
        require(max_pebbles >= 2 && max_pebbles <= 64,
                detail::concat("grain shapes: max_pebbles must be in [2, 64] (1 is a disc: "
                               "shapes = 0), got ",
                               max_pebbles));
        require(min_pebble > 0.0 && min_pebble <= 0.5,
                detail::concat("grain shapes: min_pebble must be in (0, 0.5], got ", min_pebble));
    }
};

/// `count` outlines as clump shapes of minimum width 1 (see the header comment).
inline std::vector<ClumpShape> random_grain_shapes(const GrainShapeOptions& o) {
    o.validate();
    require(o.count >= 1, "grain shapes: count must be >= 1");
    std::mt19937_64 rng(o.seed);
    const auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };
    std::vector<ClumpShape> shapes;
    for (std::size_t s = 0; s < o.count; ++s) {
        const double aspect = o.aspect_min + (o.aspect_max - o.aspect_min) * uniform();
        double phase[3];
        for (double& p : phase) p = 2.0 * std::numbers::pi * uniform();
        std::vector<Vec2> polygon;
        for (int v = 0; v < o.vertices; ++v) {
            const double t = 2.0 * std::numbers::pi * v / o.vertices;
            double f = 1.0;
            for (int k = 0; k < 3; ++k) f += o.roughness * std::cos((k + 2) * t + phase[k]);
            polygon.push_back({f * std::cos(t), f * aspect * std::sin(t)});
        }
        // Filled at 1/60 of the major axis: a few cells per smallest pebble.
        const FillOptions fill{.max_radius = 0.5 * aspect,
                               .min_radius = o.min_pebble * aspect,
                               .coverage = 0.95,
                               .max_pebbles = o.max_pebbles,
                               .match_area = true,
                               .max_dilation = 0.05 * aspect};
        const Clump c = clump_from_polygon(polygon, 2.0 / 60.0, fill, 1.0, 1.0);
        ClumpShape shape = ClumpShape::from_pebbles(c.pebbles);
        const double w = shape.width;
        for (auto& p : shape.pebbles) {
            p.center = p.center / w;
            p.radius /= w;
        }
        shape.area /= w * w;
        shape.polar /= w * w * w * w;
        shape.width = 1.0;
        shapes.push_back(std::move(shape));
    }
    return shapes;
}

} // namespace viscodem
