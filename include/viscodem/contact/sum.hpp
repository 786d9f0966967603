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
#include <cmath>
#include <limits>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/contact/linear.hpp"

namespace viscodem {

template <ContactLaw A, ContactLaw B>
struct Sum {
    using first_law = A;
    using second_law = B;
    /// The books close only where both laws keep theirs.
    static constexpr bool keeps_energy_books =
        viscodem::keeps_energy_books<A> && viscodem::keeps_energy_books<B>;
    /// Either law's many-body compaction reaches both through the same kinematics.
    static constexpr bool uses_compaction = UsesCompaction<A> || UsesCompaction<B>;
    struct Params {
        typename A::Params first{};
        typename B::Params second{};
    };
    struct State {
        typename A::State first{};
        typename B::State second{};

        /// Each law's fields under its own prefix (first.*, second.*); a law without a hook
        /// leaves the Sum without one, and saving it stops at check_serializable_law.
        template <class Archive>
        void serialize(Archive& ar) requires(
            Serializable<typename A::State>&& Serializable<typename B::State>) {
            ar("first", first);
            ar("second", second);
        }
    };

    static double compaction_measure(const Params& p, double overlap, double r_i,
                                     double r_j) requires(UsesCompaction<A> || UsesCompaction<B>) {
        if constexpr (UsesCompaction<A>)
            return A::compaction_measure(p.first, overlap, r_i, r_j);
        else
            return B::compaction_measure(p.second, overlap, r_i, r_j);
    }

    static void validate(const Params& p) {
        A::validate(p.first);
        B::validate(p.second);
    }
    static double stiffness(const Params& p) {
        return double(A::stiffness(p.first)) + double(B::stiffness(p.second));
    }
    /// The shorter of the two laws' own step limits.
    static double time_step_limit(const Params& p) requires(HasTimeStepLimit<A> ||
                                                            HasTimeStepLimit<B>) {
        double dt = std::numeric_limits<double>::infinity();
        if constexpr (HasTimeStepLimit<A>) dt = std::fmin(dt, A::time_step_limit(p.first));
        if constexpr (HasTimeStepLimit<B>) dt = std::fmin(dt, B::time_step_limit(p.second));
        return dt;
    }
    static double reach(const Params& p, double r_i, double r_j) {
        return std::max(double(A::reach(p.first, r_i, r_j)), double(B::reach(p.second, r_i, r_j)));
    }

    /// The two dashpots in parallel against the summed stiffness, c_A + c_B over 2 sqrt(m k):
    /// without it a Sum's dashpot would be invisible to the critical time step.
    static double damping_ratio(const Params& p,
                                double m) requires(HasDampingRatio<A> || HasDampingRatio<B>) {
        const double ka = A::stiffness(p.first), kb = B::stiffness(p.second);
        double root_c = 0.0; // c / (2 sqrt(m)) of both dashpots
        if constexpr (HasDampingRatio<A>) root_c += A::damping_ratio(p.first, m) * std::sqrt(ka);
        if constexpr (HasDampingRatio<B>) root_c += B::damping_ratio(p.second, m) * std::sqrt(kb);
        return ka + kb > 0.0 ? root_c / std::sqrt(ka + kb) : 0.0;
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
