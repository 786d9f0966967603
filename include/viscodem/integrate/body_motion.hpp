#pragma once
// The moves every explicit integrator is made of, over all bodies. Each body is independent, so
// with several threads the bodies are split statically (results do not depend on the split).
#include <cstddef>

#include "viscodem/core/assembly.hpp"

namespace viscodem {

namespace detail {
/// Below this many bodies a parallel loop costs more than it saves.
inline constexpr std::size_t parallel_bodies = 8192;

inline void drift(Assembly& a, double dt, int threads = 1) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(a.body_count());
#pragma omp parallel for schedule(static)                                                          \
    num_threads(threads) if (threads > 1 && std::size_t(n) > parallel_bodies)
    for (std::ptrdiff_t b = 0; b < n; ++b) {
        a.body_position[b] += dt * a.body_velocity[b];
        a.body_angle[b] += dt * a.body_angular_velocity[b];
    }
}
inline void kick(Assembly& a, double dt, int threads = 1) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(a.body_count());
#pragma omp parallel for schedule(static)                                                          \
    num_threads(threads) if (threads > 1 && std::size_t(n) > parallel_bodies)
    for (std::ptrdiff_t b = 0; b < n; ++b) {
        a.body_velocity[b] += (dt * a.body_inv_mass[b]) * a.body_force[b];
        a.body_angular_velocity[b] += dt * a.body_inv_inertia[b] * a.body_torque[b];
    }
}
/// v += kick_dt F/m, then x += drift_dt v, in one pass over the bodies.
inline void kick_drift(Assembly& a, double kick_dt, double drift_dt, int threads = 1) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(a.body_count());
#pragma omp parallel for schedule(static)                                                          \
    num_threads(threads) if (threads > 1 && std::size_t(n) > parallel_bodies)
    for (std::ptrdiff_t b = 0; b < n; ++b) {
        a.body_velocity[b] += (kick_dt * a.body_inv_mass[b]) * a.body_force[b];
        a.body_angular_velocity[b] += kick_dt * a.body_inv_inertia[b] * a.body_torque[b];
        a.body_position[b] += drift_dt * a.body_velocity[b];
        a.body_angle[b] += drift_dt * a.body_angular_velocity[b];
    }
}
} // namespace detail

} // namespace viscodem
