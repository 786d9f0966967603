#pragma once
// The BoundaryPolicy concept: what Simulation asks of a boundary control.
//
// A boundary control is a move-constructible callable (a class or a lambda)
//   void operator()(std::vector<Wall>& walls, const StepInfo& info)
// called once per step, before the walls move by velocity x dt. It sets wall velocities (and may
// move end points) from what the walls measured in the last step (force, contact stiffness,
// contact count) and the clock. A stage of a test is a control plus a stop condition.
// Optional hooks:
//   SelfIntegratingBoundary  static constexpr bool integrates_own_motion = true: the control
//                            integrates an equation of motion of its own (a platen's mass), one
//                            explicit update per step from the last measured wall force. Refused
//                            with multi-stage integrators (simulation_policies.hpp says why).
//   NamedPolicy              static constexpr const char* name: tags its state in sample files
//                            (core/policy_name.hpp).
//   Serializable             template <class Archive> void serialize(Archive&): state a resumed
//                            run needs (contact/concepts.hpp).
#include <concepts>
#include <cstddef>
#include <vector>

#include "viscodem/core/wall.hpp"

namespace viscodem {

struct StepInfo {
    double time = 0.0;      ///< [s] at the start of the step
    double dt = 0.0;        ///< [s]
    double thickness = 1.0; ///< [m]
    std::size_t step = 0;
};

template <class B>
concept BoundaryPolicy = std::invocable < B&,
        std::vector<Wall>
&, const StepInfo& > &&std::move_constructible<B>;

template <class B>
concept SelfIntegratingBoundary = BoundaryPolicy<B> && requires {
    requires bool(B::integrates_own_motion);
};

/// Reads better than a template error from inside Simulation::step.
template <class B>
constexpr bool check_boundary() {
    static_assert(std::invocable<B&, std::vector<Wall>&, const StepInfo&>,
                  "a boundary control needs void operator()(std::vector<Wall>& walls, const "
                  "StepInfo& info), setting wall velocities once per step "
                  "(boundary/boundary_policy.hpp)");
    static_assert(std::move_constructible<B>,
                  "a boundary control must be move-constructible: the Simulation keeps it by "
                  "value");
    return BoundaryPolicy<B>;
}

} // namespace viscodem
