// Compile-fail test: one rule, two parameter sets (left over from a law set with a wall rule) is
// refused with a sentence saying one Params per rule is needed, instead of "no matching
// function". The sets are designated initialisers without their type, as docs/architecture.md
// writes them. Built twice by tests/compile_fail.cmake; with VISCODEM_SHOULD_FAIL it must not
// build.
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main() {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 2650.0});
    Simulation<Linear> sim(a,
                           {{.normal_stiffness = 1e6, .friction = 0.5}
#ifdef VISCODEM_SHOULD_FAIL
                            ,
                            {.normal_stiffness = 2e6}
#endif
                           },
                           {.time_step = 1e-6, .log = nullptr});
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
