#pragma once
// Phases are small integers so a pebble carries one byte of material identity. Walls are a phase
// too: a wall contact is dispatched to its law by the same rules as a pebble pair.
#include <cstdint>

namespace viscodem {

using PhaseId = std::uint8_t;

namespace phase {
inline constexpr PhaseId quartz = 0;
inline constexpr PhaseId bitumen = 1;
inline constexpr PhaseId water = 2;
inline constexpr PhaseId wall = 3;
/// Matches every phase in a dispatch rule.
inline constexpr PhaseId any = 255;
/// Phases 0..max_phases-1 may be used; rules are resolved into a table of this size.
inline constexpr int max_phases = 16;

constexpr const char* name(PhaseId p) {
    switch (p) {
    case quartz:
        return "quartz";
    case bitumen:
        return "bitumen";
    case water:
        return "water";
    case wall:
        return "wall";
    default:
        return "phase";
    }
}
} // namespace phase

} // namespace viscodem
