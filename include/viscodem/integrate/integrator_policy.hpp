#pragma once
// The IntegratorPolicy concept: what Simulation asks of a time integrator.
//
// An integrator is a type with
//   static constexpr const char* name      printed in the run log (NamedPolicy),
//   template <class Engine>
//   void step(Engine& e, double dt)        advances every body by dt through the engine's
//                                          interface below, nothing else of the Simulation,
// and it is move-constructible (the Simulation keeps it by value). The engine offers
//   e.assembly()                  the bodies, to read and write (Assembly&),
//   e.compute_forces(commit, dt)  refreshes pebbles, rebuilds neighbour lists when needed,
//                                 evaluates every contact with dt since the committed state and
//                                 leaves the unbalanced force and torque in the bodies; commits
//                                 the contact histories only when commit,
//   e.threads()                   the thread count, for integrate/body_motion.hpp's loops.
// Optional hooks, each a named concept below:
//   MultiStageIntegrator  static constexpr bool multi_stage = true: the step evaluates forces at
//                         trial states and then writes the bodies back from its own copy
//                         (Runge-Kutta). Refused with boundary controls that integrate their own
//                         motion and with mass rescaling (simulation_policies.hpp says why).
//   ReusesBodyForces      bool forces_current() const, void set_forces_current(bool): the next
//                         step starts from the body forces the last one left (velocity Verlet's
//                         first half kick); a sample handed over to a new stage tells it so.
//   Serializable          template <class Archive> void serialize(Archive&): state a resumed run
//                         needs (contact/concepts.hpp).
#include <concepts>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/policy_name.hpp"

namespace viscodem {

namespace detail {
/// The engine as an integrator sees it; Simulation provides these (and more, which an integrator
/// must not need). Declarations only: the concept checks calls, it runs nothing.
struct IntegratorEngine {
    Assembly& assembly();
    void compute_forces(bool commit, double dt_since_commit);
    int threads() const;
};

template <class I>
concept integrator_steps = requires(I& integrator, IntegratorEngine& engine, double dt) {
    integrator.step(engine, dt);
};
} // namespace detail

template <class I>
concept IntegratorPolicy =
    NamedPolicy<I> && detail::integrator_steps<I> && std::move_constructible<I>;

template <class I>
concept MultiStageIntegrator = IntegratorPolicy<I> && requires {
    requires bool(I::multi_stage);
};

template <class I>
concept ReusesBodyForces = IntegratorPolicy<I> && requires(I& i, const I& ci, bool current) {
    { ci.forces_current() } -> std::same_as<bool>;
    i.set_forces_current(current);
};

/// Reads better than a template error from inside Simulation::step when an integrator misses
/// part of the concept.
template <class I>
constexpr bool check_integrator() {
    static_assert(NamedPolicy<I>, "an integrator needs static constexpr const char* name (printed "
                                  "in the run log, e.g. \"leapfrog\")");
    static_assert(detail::integrator_steps<I>,
                  "an integrator needs template <class Engine> void step(Engine& e, double dt), "
                  "moving the bodies through e.assembly(), e.compute_forces(commit, dt) and "
                  "e.threads() (integrate/integrator_policy.hpp)");
    static_assert(std::move_constructible<I>,
                  "an integrator must be move-constructible: the Simulation keeps it by value");
    return IntegratorPolicy<I>;
}

namespace detail {
/// Density scaling (Settings::mass_rescaling_safety) raises masses and lowers velocities at a
/// neighbour rebuild, which may fall inside a stage of a multi-stage step: the stepper then
/// writes its own copy of the velocities back over the lowered ones, and the energy the ledger
/// booked as removed is not.
inline void refuse_mass_rescaling_in_stages(const char* integrator, double safety) {
    if (safety > 0.0)
        throw input_error(concat(
            "mass_rescaling_safety = ", safety, " cannot be used with the integrator '", integrator,
            "': it evaluates forces at trial stages and writes the bodies back from its own copy, "
            "so velocities lowered by a mass rescaling inside a stage would be overwritten; use "
            "Leapfrog or VelocityVerlet, or set mass_rescaling_safety = 0 and a time step below "
            "the critical one"));
}
} // namespace detail

} // namespace viscodem
