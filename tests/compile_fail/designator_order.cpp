// Compile-fail test: designated initialisers must follow the members' declaration order (a C++20
// rule, docs/user-guide.md). No library sentence can replace the compiler's here; the test keeps
// the guide's quote of g++'s message true. Built twice by tests/compile_fail.cmake; with
// VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main() {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 2650.0});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e6}},
#ifdef VISCODEM_SHOULD_FAIL
                           {.log = nullptr, .time_step = 1e-6}); // log is declared after time_step
#else
                           {.time_step = 1e-6, .log = nullptr});
#endif
    sim.run(1);
    return sim.step_count() == 1 ? 0 : 1;
}
