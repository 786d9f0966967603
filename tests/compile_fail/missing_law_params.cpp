// Compile-fail test: two rules, one parameter set (the walls' forgotten) is refused with a
// sentence saying one Params per rule is needed, in rule order, instead of "no matching
// function". Built twice by tests/compile_fail.cmake; with VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;

int main() {
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.01, 0.01});
    a.add_disc({.center = {0.005, 0.005}, .radius = 1e-3, .density = 2650.0});
    const Linear::Params grains{.normal_stiffness = 1e6, .friction = 0.5};
    const Linear::Params walls{.normal_stiffness = 1e6};
#ifdef VISCODEM_SHOULD_FAIL
    Simulation<Laws> sim(a, {grains}, {.time_step = 1e-6, .log = nullptr});
#else
    Simulation<Laws> sim(a, {grains, walls}, {.time_step = 1e-6, .log = nullptr});
#endif
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
