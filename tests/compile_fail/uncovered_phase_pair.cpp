// Compile-fail test: ByPhase refuses rules that leave a pair of the phases they name uncovered
// (here quartz-bitumen). Built twice by tests/compile_fail.cmake; with VISCODEM_SHOULD_FAIL it
// must not build.
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/linear.hpp"

using namespace viscodem;

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>,
#ifndef VISCODEM_SHOULD_FAIL
            Rule<phase::quartz, phase::bitumen, Linear>,
#endif
            Rule<phase::bitumen, phase::bitumen, Linear>, Rule<phase::any, phase::wall, Linear>>;

int main() {
    return Laws::rule_for(phase::bitumen, phase::quartz) == 1 ? 0 : 1;
}
