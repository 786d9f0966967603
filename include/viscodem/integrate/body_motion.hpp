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
/// v += kick_dt F/m, then x += drift_dt v, in one pass over the bodies.
inline void kick_drift(Assembly& a, double kick_dt, double drift_dt) {
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        a.body_velocity[b] += (kick_dt * a.body_inv_mass[b]) * a.body_force[b];
        a.body_angular_velocity[b] += kick_dt * a.body_inv_inertia[b] * a.body_torque[b];
        a.body_position[b] += drift_dt * a.body_velocity[b];
        a.body_angle[b] += drift_dt * a.body_angular_velocity[b];
    }
}
} // namespace detail

} // namespace viscodem
