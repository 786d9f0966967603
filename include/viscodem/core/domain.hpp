#pragma once
// The simulation box: open in a direction unless periodic there. Periodic directions wrap body
// positions and measure separations by the minimum image.
#include <cmath>

#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"

namespace viscodem {

struct Domain {
    bool periodic_x = false;
    bool periodic_y = false;
    Vec2 lower{0.0, 0.0};
    Vec2 upper{0.0, 0.0};

    static Domain periodic(Vec2 lower, Vec2 upper) { return {true, true, lower, upper}; }

    bool any_periodic() const { return periodic_x || periodic_y; }
    Vec2 size() const { return upper - lower; }

    void validate() const {
        if (periodic_x) require_positive("periodic box width (upper.x - lower.x) [m]", size().x);
        if (periodic_y) require_positive("periodic box height (upper.y - lower.y) [m]", size().y);
    }

    Vec2 minimum_image(Vec2 d) const {
        if (periodic_x) d.x -= size().x * std::nearbyint(d.x / size().x);
        if (periodic_y) d.y -= size().y * std::nearbyint(d.y / size().y);
        return d;
    }

    /// The periodic image of p inside [lower, upper).
    Vec2 wrap(Vec2 p) const {
        if (periodic_x) p.x -= size().x * std::floor((p.x - lower.x) / size().x);
        if (periodic_y) p.y -= size().y * std::floor((p.y - lower.y) / size().y);
        return p;
    }
};

} // namespace viscodem
