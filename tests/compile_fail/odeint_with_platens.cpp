// Compile-fail test: Odeint with stress platens is refused: the platens integrate their own
// motion once per step inside the boundary control while the Runge-Kutta stages move the bodies,
// so the two would see each other at the wrong times. Built twice by tests/compile_fail.cmake;
// with VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/boundary/platen.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/odeint.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

#ifdef VISCODEM_SHOULD_FAIL
using Sim = Simulation<Linear, Odeint<>, StressPlatens>;
#else
using Sim = Simulation<Linear, Leapfrog, StressPlatens>;
#endif

int main() {
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.01, 0.01});
    a.add_disc({.center = {0.005, 0.005}, .radius = 1e-3, .density = 2650.0});
    const PlatenSettings platens{.mass = 1e-3, .walls = {2}};
    Sim sim(a, {Linear::Params{.normal_stiffness = 1e6}}, {.time_step = 1e-6, .log = nullptr}, {},
            StressPlatens(1e3, platens));
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
