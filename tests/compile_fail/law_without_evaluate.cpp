// Compile-fail test: a contact law without evaluate() is refused with check_contact_law's
// sentence. Built twice by tests/compile_fail.cmake; with VISCODEM_SHOULD_FAIL it must not build.
#include "viscodem/contact/by_phase.hpp"

namespace {
struct Spring {
    struct Params {
        double k = 1.0;
    };
    struct State {};
#ifndef VISCODEM_SHOULD_FAIL
    static viscodem::ContactResponse<State> evaluate(const Params& p, const State&,
                                                     const viscodem::ContactKinematics& k) {
        viscodem::ContactResponse<State> r;
        r.normal_force = k.overlap > 0.0 ? p.k * k.overlap : 0.0;
        return r;
    }
#endif
    static double stiffness(const Params& p) {
        return p.k;
    }
    static double reach(const Params&, double, double) {
        return 0.0;
    }
    static void validate(const Params&) {}
};
} // namespace

using Laws = viscodem::ByPhase<viscodem::Rule<viscodem::phase::any, viscodem::phase::any, Spring>>;

int main() {
    return int(Laws::size) - 1;
}
