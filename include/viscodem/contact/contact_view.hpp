#pragma once
// ContactView: what the engine shows of one active contact (Simulation::for_each_contact), in a
// header of its own so that what reads contacts (measurements, writers) needs no engine.
#include <cstddef>
#include <cstdint>

#include "viscodem/core/vec2.hpp"

namespace viscodem {

/// What for_each_contact shows of one active contact.
struct ContactView {
    std::size_t rule = 0;
    std::uint32_t i = 0; ///< pebble
    std::uint32_t j = 0; ///< other pebble, or the wall index when is_wall
    bool is_wall = false;
    Vec2 point{};         ///< contact point [m]
    Vec2 normal{};        ///< unit normal from i to j (or the wall)
    Vec2 branch{};        ///< centre of i to centre of j (or to the contact point) [m]
    double overlap = 0.0; ///< [m], negative across a gap
    Vec2 force_on_i{};    ///< [N]
    /// Centroid of i's body to centroid of j's body (or to the contact point) [m]: the branch of
    /// the Love-Weber stress, which for clumps must span the bodies, not the pebbles.
    Vec2 body_branch{};
};

} // namespace viscodem
