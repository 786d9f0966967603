#pragma once
// SwitchableBoundary: one boundary policy type whose control is replaced between the stages of a
// run (a pour with fixed walls, then platens to a stress, then a haversine load), so that one
// Simulation type serves every stage. The boundary is a template argument of the Simulation;
// a run that changed its type per stage would compile the engine once per control.
//
//   Simulation<Laws, Leapfrog, SwitchableBoundary, LocalDamping> sim(...);
//   sim.boundary().set(isotropic_platens(5e3, {...}));   // before the stage's run
//   sim.boundary().hold();                                // every wall stands still
//
// Unset (or after hold()), every wall stands still. The control is called through one indirect
// call per step, not per contact.
#include <functional>
#include <utility>
#include <vector>

#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

class SwitchableBoundary {
public:
    static constexpr const char* name = "switchable boundary";
    using Control = std::function<void(std::vector<Wall>&, const StepInfo&)>;

    /// The control of the next steps: any boundary policy (Servo, StressPlatens, a callable).
    template <class B>
    void set(B control) {
        control_ = Control(std::move(control));
        require(bool(control_), "SwitchableBoundary::set: the control must be callable");
    }
    /// Every wall stands still from the next step.
    void hold() { control_ = nullptr; }
    bool holding() const { return !control_; }
    /// The control set, if it is a B (its state: a platen's mass); null otherwise.
    template <class B>
    B* get() {
        return control_.template target<B>();
    }

    void operator()(std::vector<Wall>& walls, const StepInfo& info) {
        if (control_) {
            control_(walls, info);
        } else {
            for (auto& w : walls) w.velocity = {};
        }
    }

private:
    Control control_;
};

} // namespace viscodem
