#pragma once
// Sum<A, B>: two laws acting on the same contact at once, e.g. a contact spring and a water
// bridge, Sum<Linear, Capillary<>>. Members, not inheritance: each law keeps its own parameters
// and its own state and never sees the other's.
//
//   force, dissipation, stored energy: the sums of A's and B's;
//   reach: the larger one, and each law is evaluated only within its own reach (beyond it, it is
//          given a fresh state and contributes nothing), exactly as the engine treats a law alone;
//   stiffness: the sum. Both act on the same relative displacement, like springs in parallel, so
//          the instantaneous stiffness a body feels is k_A + k_B; the max would under-estimate it
//          and let the critical time step through too large.
#include <algorithm>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/contact/linear.hpp"

namespace viscodem {

template <ContactLaw A, ContactLaw B>
struct Sum {
    using first_law = A;
    using second_law = B;

    struct Params {
        typename A::Params first{};
        typename B::Params second{};
    };
    struct State {
        typename A::State first{};
        typename B::State second{};
    };

    static void validate(const Params& p) {
        A::validate(p.first);
        B::validate(p.second);
    }
    static double stiffness(const Params& p) {
        return double(A::stiffness(p.first)) + double(B::stiffness(p.second));
    }
    static double reach(const Params& p, double r_i, double r_j) {
        return std::max(double(A::reach(p.first, r_i, r_j)), double(B::reach(p.second, r_i, r_j)));
    }

    static ContactResponse<State> evaluate(const Params& p, const State& s,
                                           const ContactKinematics& k) {
        const auto a = within<A>(p.first, k) ? A::evaluate(p.first, s.first, k)
                                             : ContactResponse<typename A::State>{};
        const auto b = within<B>(p.second, k) ? B::evaluate(p.second, s.second, k)
                                              : ContactResponse<typename B::State>{};
        ContactResponse<State> r;
        r.normal_force = a.normal_force + b.normal_force;
        r.tangential_force = a.tangential_force + b.tangential_force;
        r.state = {a.state, b.state};
        r.dissipated = a.dissipated + b.dissipated;
        return r;
    }

    /// Defined when either law defines it; a law without stored energy contributes 0.
    static double stored_energy(const Params& p, const State& s,
                                const ContactKinematics& k) requires(HasStoredEnergy<A> ||
                                                                     HasStoredEnergy<B>) {
        double e = 0.0;
        if constexpr (HasStoredEnergy<A>)
            if (within<A>(p.first, k)) e += A::stored_energy(p.first, s.first, k);
        if constexpr (HasStoredEnergy<B>)
            if (within<B>(p.second, k)) e += B::stored_energy(p.second, s.second, k);
        return e;
    }

private:
    /// The engine's own rule for one law: evaluated while overlap > -reach.
    template <class L>
    static bool within(const typename L::Params& p, const ContactKinematics& k) {
        return k.overlap > -double(L::reach(p, k.radius_i, k.radius_j));
    }
};

static_assert(check_contact_law<Sum<Linear, Linear>>());
static_assert(HasStoredEnergy<Sum<Linear, Linear>>);

} // namespace viscodem
