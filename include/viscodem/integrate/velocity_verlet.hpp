#pragma once
#include "viscodem/integrate/body_motion.hpp"
#include "viscodem/integrate/integrator_policy.hpp"

namespace viscodem {

/// Velocity Verlet (LAMMPS fix nve/sphere): half kick, drift, forces, half kick. Dashpots see the
/// half-step velocity, so trajectories equal Leapfrog's after the first step; velocities are
/// reported at whole steps (energies at the same instant as positions).
struct VelocityVerlet {
    static constexpr const char* name = "velocity Verlet";
    bool primed = false;

    /// Primed: the body forces hold a(n), and the next step starts with its half kick.
    template <class Archive>
    void serialize(Archive& ar) {
        ar("primed", primed);
    }
    /// ReusesBodyForces: a sample handed over to a new stage says whether the body forces it
    /// carries are a(n), so that the first step does not evaluate them again.
    bool forces_current() const { return primed; }
    void set_forces_current(bool current) { primed = current; }
    template <class Engine>
    void step(Engine& e, double dt) {
        if (!primed) {
            e.compute_forces(false, 0.0); // a(0) without advancing any history
            primed = true;
        }
        detail::kick_drift(e.assembly(), 0.5 * dt, dt, e.threads());
        e.compute_forces(true, dt);
        detail::kick(e.assembly(), 0.5 * dt, e.threads());
    }
};
static_assert(ReusesBodyForces<VelocityVerlet>);

} // namespace viscodem
