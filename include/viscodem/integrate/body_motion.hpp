#pragma once
// The two moves every explicit integrator is made of, over all bodies.
#include "viscodem/core/assembly.hpp"

namespace viscodem {

namespace detail {
inline void drift(Assembly& a, double dt) {
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        a.body_position[b] += dt * a.body_velocity[b];
        a.body_angle[b] += dt * a.body_angular_velocity[b];
    }
}
inline void kick(Assembly& a, double dt) {
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        a.body_velocity[b] += (dt * a.body_inv_mass[b]) * a.body_force[b];
        a.body_angular_velocity[b] += dt * a.body_inv_inertia[b] * a.body_torque[b];
    }
}
} // namespace detail

} // namespace viscodem
