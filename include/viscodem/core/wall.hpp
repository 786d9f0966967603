#pragma once
// A wall is a line segment that moves with a prescribed velocity. What the particles do to it
// (force, number and stiffness of contacts) is accumulated every step: those are the stress
// signal of a test and the input of a servo.
#include "viscodem/core/error.hpp"
#include "viscodem/core/phase.hpp"
#include "viscodem/core/vec2.hpp"

namespace viscodem {

struct Wall {
    Vec2 a;          ///< first end point [m]
    Vec2 b;          ///< second end point [m]
    Vec2 velocity{}; ///< prescribed translation velocity [m/s]
    PhaseId phase = phase::wall;

    // Outputs, rewritten every step by the engine.
    Vec2 force{};                   ///< total force the particles exert on the wall [N]
    double contact_stiffness = 0.0; ///< sum of the instantaneous stiffness of its contacts [N/m]
    int contact_count = 0;          ///< active contacts this step
    Vec2 displacement{};            ///< displacement since the assembly was built [m]
    double work = 0.0;              ///< work done by the wall on the particles [J]

    double length() const { return norm(b - a); }
    /// Unit normal on the left of a->b: by convention the side where the sample lies.
    Vec2 normal() const { return perp(b - a) / length(); }
    /// Compression positive: the particles push against the normal.
    double normal_stress(double thickness) const {
        return -dot(force, normal()) / (length() * thickness);
    }

    void validate() const {
        if (!(length() > 0.0))
            throw input_error(detail::concat("wall length must be > 0, got ", length(),
                                             " (end points (", a.x, ", ", a.y, ") and (", b.x, ", ",
                                             b.y, "))"));
        require_finite("wall velocity x [m/s]", velocity.x);
        require_finite("wall velocity y [m/s]", velocity.y);
    }
};

/// Nearest point of segment [a, b] to p, end points included.
inline Vec2 closest_point_on_segment(Vec2 a, Vec2 b, Vec2 p) {
    const Vec2 ab = b - a;
    double s = dot(p - a, ab) / dot(ab, ab);
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    return a + s * ab;
}

} // namespace viscodem
