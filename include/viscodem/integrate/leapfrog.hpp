#pragma once
// The default time integrator (what an integrator is: integrate/integrator_policy.hpp).
#include "viscodem/integrate/body_motion.hpp"
#include "viscodem/integrate/integrator_policy.hpp"

namespace viscodem {

/// Central difference as in PFC: velocities live at half steps. The forces at x(n+1) see the
/// velocity v(n+1/2) that carried the bodies there; then v(n+3/2) = v(n+1/2) + a(n+1) dt.
/// Second order; one force evaluation per step. The given initial velocity is taken as v(1/2).
struct Leapfrog {
    static constexpr const char* name = "leapfrog";
    /// Body velocities are v(n + 1/2) beside the positions x(n) (energy balances correct for it).
    static constexpr bool velocities_at_half_steps = true;
    template <class Engine>
    void step(Engine& e, double dt) {
        detail::drift(e.assembly(), dt, e.threads());
        e.compute_forces(true, dt);
        detail::kick(e.assembly(), dt, e.threads());
    }
};
static_assert(IntegratorPolicy<Leapfrog>);

} // namespace viscodem
