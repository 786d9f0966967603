// Compile-fail test: an integrator without step(engine, dt) is refused with the Integrator
// concept's sentence at the Simulation, not deep inside it. Built twice by
// tests/compile_fail.cmake; with VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
/// Symplectic Euler: kick, then drift with the new velocity.
struct SymplecticEuler {
    static constexpr const char* name = "symplectic Euler";
#ifndef VISCODEM_SHOULD_FAIL
    template <class Engine>
    void step(Engine& e, double dt) {
        e.compute_forces(true, dt);
        detail::kick(e.assembly(), dt, e.threads());
        detail::drift(e.assembly(), dt, e.threads());
    }
#endif
};
} // namespace

int main() {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 2650.0});
    Simulation<Linear, SymplecticEuler> sim(a, {Linear::Params{.normal_stiffness = 1e6}},
                                            {.time_step = 1e-6, .log = nullptr});
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
