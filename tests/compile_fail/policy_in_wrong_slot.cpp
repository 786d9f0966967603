// Compile-fail test: a damping policy given in the integrator's place (Simulation<Laws,
// LocalDamping>, meant as "Linear with local damping") is refused with a sentence naming the slot
// and the order of the policies. Built twice by tests/compile_fail.cmake; with
// VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main() {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 2650.0});
    const Linear::Params p{.normal_stiffness = 1e6};
#ifdef VISCODEM_SHOULD_FAIL
    Simulation<Linear, LocalDamping> sim(a, {p}, {.time_step = 1e-6, .log = nullptr}, {0.7});
#else
    Simulation<Linear, Leapfrog, PrescribedWalls, LocalDamping> sim(
        a, {p}, {.time_step = 1e-6, .log = nullptr}, {}, {}, {0.7});
#endif
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
