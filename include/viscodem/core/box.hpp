#pragma once
// The axis-aligned box of four walls that holds a sample: which walls form it, where they are, the
// normal stress on each and the strains of the box. Geometry of walls only, so that the boundary
// controls (servo, platens), the measurements and the recorders all read the box one way.
#include <cmath>
#include <cstddef>
#include <vector>

#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

/// Which walls of Assembly::walls form an axis-aligned box with inward normals. The defaults are
/// the order Assembly::add_box_walls creates them in.
struct BoxWalls {
    std::size_t bottom = 0; ///< normal +y
    std::size_t right = 1;  ///< normal -x
    std::size_t top = 2;    ///< normal -y
    std::size_t left = 3;   ///< normal +x

    /// Throws input_error naming the wall when an index is out of range or a wall is not the
    /// axis-aligned side it is said to be.
    void validate(const std::vector<Wall>& walls) const {
        const std::size_t idx[4] = {bottom, right, top, left};
        const char* names[4] = {"bottom", "right", "top", "left"};
        const Vec2 normals[4] = {{0.0, 1.0}, {-1.0, 0.0}, {0.0, -1.0}, {1.0, 0.0}};
        for (int s = 0; s < 4; ++s) {
            if (idx[s] >= walls.size())
                throw input_error(detail::concat("box ", names[s], " wall index ", idx[s],
                                                 " is not below the wall count ", walls.size()));
            for (int o = 0; o < s; ++o)
                if (idx[o] == idx[s])
                    throw input_error(detail::concat("box ", names[s], " and ", names[o],
                                                     " walls are the same wall ", idx[s]));
            const Wall& w = walls[idx[s]];
            const Vec2 n = w.normal();
            // Axis-aligned to round-off: the end points of a box side share one coordinate.
            if (std::fabs(n.x - normals[s].x) > 1e-12 || std::fabs(n.y - normals[s].y) > 1e-12)
                throw input_error(
                    detail::concat("box ", names[s], " wall ", idx[s], " has normal (", n.x, ", ",
                                   n.y, "), expected (", normals[s].x, ", ", normals[s].y,
                                   "): box walls must be axis-aligned with inward normals"));
        }
    }
};

/// Where the four box walls are [m].
struct BoxGeometry {
    double x_left = 0.0, x_right = 0.0, y_bottom = 0.0, y_top = 0.0;
    double width() const { return x_right - x_left; }
    double height() const { return y_top - y_bottom; }
    double area() const { return width() * height(); }
};

inline BoxGeometry box_geometry(const std::vector<Wall>& walls, const BoxWalls& box = {}) {
    return {walls[box.left].a.x, walls[box.right].a.x, walls[box.bottom].a.y, walls[box.top].a.y};
}

/// Normal stress on each box wall [Pa], compression positive.
struct BoxStress {
    double bottom = 0.0, right = 0.0, top = 0.0, left = 0.0;
    double vertical() const { return 0.5 * (bottom + top); }
    double horizontal() const { return 0.5 * (left + right); }
    double mean() const { return 0.25 * (bottom + right + top + left); }
};

inline BoxStress wall_stresses(const std::vector<Wall>& walls, double thickness,
                               const BoxWalls& box = {}) {
    return {walls[box.bottom].normal_stress(thickness), walls[box.right].normal_stress(thickness),
            walls[box.top].normal_stress(thickness), walls[box.left].normal_stress(thickness)};
}

/// Engineering strains from the box geometry, compression positive: (L0 - L) / L0.
struct BoxStrain {
    double vertical = 0.0;   ///< (H0 - H) / H0
    double horizontal = 0.0; ///< (W0 - W) / W0
    double volumetric = 0.0; ///< (A0 - A) / A0
};

inline BoxStrain box_strain(const BoxGeometry& initial, const BoxGeometry& now) {
    require_positive("initial box width [m]", initial.width());
    require_positive("initial box height [m]", initial.height());
    return {(initial.height() - now.height()) / initial.height(),
            (initial.width() - now.width()) / initial.width(),
            (initial.area() - now.area()) / initial.area()};
}

} // namespace viscodem
