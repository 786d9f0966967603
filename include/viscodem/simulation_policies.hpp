#pragma once
// What Simulation<Laws, Integrator, Boundary, Damping> checks of its four arguments before
// anything else, so that a wrong one fails at the top with one sentence instead of a template
// error from deep inside the engine:
//   - each argument satisfies its slot's concept (contact/concepts.hpp ContactLaw or a ByPhase
//     law set, IntegratorPolicy, BoundaryPolicy, DampingPolicy); a policy of another kind in a
//     slot is named as such, with the order of the slots;
//   - the policies go together: a MultiStageIntegrator is refused with a SelfIntegratingBoundary.
//     The stages of a Runge-Kutta step evaluate forces at trial body states with the walls where
//     the control put them for the whole step, while the platen takes one explicit step of its
//     own equation of motion from the force it measured at the last committed state: the bodies
//     would be integrated to high order against a wall integrated to first order at other times,
//     which is wrong rather than merely inaccurate (and the platen's stiffness limit on its mass
//     assumes the leapfrog coupling).
// Only the first problem found is reported, and only once.
#include <type_traits>

#include "viscodem/boundary/boundary_policy.hpp"
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/concepts.hpp"
#include "viscodem/integrate/damping_policy.hpp"
#include "viscodem/integrate/integrator_policy.hpp"

namespace viscodem {

namespace detail {
template <class>
inline constexpr bool wrong_slot = false;

/// A policy of some kind, to tell "wrong slot" from "not a policy".
template <class P>
concept any_policy = IntegratorPolicy<P> || BoundaryPolicy<P> || DampingPolicy<P>;

template <class Laws>
constexpr bool fits_law_slot() {
    if constexpr (is_by_phase<Laws>::value)
        return true; // ByPhase checks its rules itself
    else
        return ContactLaw<Laws>;
}

template <class Laws>
constexpr void explain_law_slot() {
    if constexpr (any_policy<Laws>)
        static_assert(wrong_slot<Laws>,
                      "Simulation's first argument (Laws) is a policy, not a contact law: the "
                      "order is Simulation<Laws, Integrator = Leapfrog, Boundary = "
                      "PrescribedWalls, Damping = NoDamping>");
    else
        check_contact_law<Laws>();
}

template <class I>
constexpr void explain_integrator_slot() {
    if constexpr (DampingPolicy<I>)
        static_assert(wrong_slot<I>,
                      "Simulation's second argument (Integrator) is a damping policy: the order is "
                      "Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>; damping alone is Simulation<Laws, Leapfrog, "
                      "PrescribedWalls, LocalDamping>");
    else if constexpr (BoundaryPolicy<I>)
        static_assert(wrong_slot<I>,
                      "Simulation's second argument (Integrator) is a boundary control: the order "
                      "is Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>; a control alone is Simulation<Laws, Leapfrog, "
                      "YourControl>");
    else if constexpr (ContactLaw<I>)
        static_assert(wrong_slot<I>,
                      "Simulation's second argument (Integrator) is a contact law: several laws "
                      "go into the first argument, as ByPhase<Rule<...>, ...> (one law per phase "
                      "pair) or Sum<LawA, LawB> (both on every contact)");
    else
        check_integrator<I>();
}

template <class B>
constexpr void explain_boundary_slot() {
    if constexpr (DampingPolicy<B>)
        static_assert(wrong_slot<B>,
                      "Simulation's third argument (Boundary) is a damping policy: the order is "
                      "Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>");
    else if constexpr (IntegratorPolicy<B>)
        static_assert(wrong_slot<B>,
                      "Simulation's third argument (Boundary) is an integrator: the order is "
                      "Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>");
    else
        check_boundary<B>();
}

template <class D>
constexpr void explain_damping_slot() {
    if constexpr (BoundaryPolicy<D>)
        static_assert(wrong_slot<D>,
                      "Simulation's fourth argument (Damping) is a boundary control: the order is "
                      "Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>");
    else if constexpr (IntegratorPolicy<D>)
        static_assert(wrong_slot<D>,
                      "Simulation's fourth argument (Damping) is an integrator: the order is "
                      "Simulation<Laws, Integrator = Leapfrog, Boundary = PrescribedWalls, "
                      "Damping = NoDamping>");
    else
        check_damping<D>();
}

template <class I, class B>
inline constexpr bool stages_meet_self_integrating_walls =
    MultiStageIntegrator<I>&& SelfIntegratingBoundary<B>;

template <class I, class B>
constexpr void explain_policies_together() {
    static_assert(!stages_meet_self_integrating_walls<I, B>,
                  "a multi-stage integrator (Odeint) cannot drive a boundary control that "
                  "integrates its own motion (StressPlatens): the Runge-Kutta stages move the "
                  "bodies against walls the control advanced once, explicitly, from the force of "
                  "the last committed step (simulation_policies.hpp); use Leapfrog or "
                  "VelocityVerlet with platens, or a Servo with Odeint");
}

/// Simulation's requires-clause: true, or the first problem's static_assert has stopped the
/// build. It does not answer false after the sentence: a static_assert is a hard error either
/// way, and a rejected Simulation type would make g++ report every later use of the variable
/// as an error of its own (41 lines for examples/first_program with a damping policy in the
/// integrator's place, against 16 this way).
template <class Laws, class I, class B, class D>
constexpr bool check_simulation_policies() {
    if constexpr (!fits_law_slot<Laws>())
        explain_law_slot<Laws>();
    else if constexpr (!IntegratorPolicy<I>)
        explain_integrator_slot<I>();
    else if constexpr (!BoundaryPolicy<B>)
        explain_boundary_slot<B>();
    else if constexpr (!DampingPolicy<D>)
        explain_damping_slot<D>();
    else
        explain_policies_together<I, B>();
    return true;
}
} // namespace detail

} // namespace viscodem
