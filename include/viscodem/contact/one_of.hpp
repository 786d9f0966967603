#pragma once
// OneOf<Laws...>: a contact law picked at run time from a fixed set compiled in, one pick per
// dispatch rule. Laws are types, chosen when the program is compiled; a program whose input
// picks the law of each phase pair (examples/scene) compiles the few compositions it offers,
// gives every rule OneOf<those>, and each rule's Params holds the parameters of the law it acts
// with. The contact's State holds that law's state.
//
//   using Law = OneOf<Linear, Burgers, Sum<Linear, Capillary<>>>;
//   Law::Params quartz = Law::make<Linear>({.normal_stiffness = 1e6, .friction = 0.5});
//   Law::Params bitumen = Law::make<Burgers>(burgers_params);
//
// A Params left default is unset: its contacts carry no force and it does not count for the time
// step. That is for rules of pairs that cannot occur in the model (a fixed ByPhase over every
// pair of the phases offered); a program must refuse a model in which an unset pair occurs, as
// the engine does for a pair no rule covers (examples/scene names the pair and the file).
//
// The pick costs a branch per contact and hook call, and the State is as large as the largest
// law's plus its index. Laws that use compaction (ExcludedVolume) are not supported, nor
// checkpoints: OneOf's State has no serialize hook, so saving a model with it stops at
// check_serializable_law.
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include "viscodem/contact/concepts.hpp"

namespace viscodem {

namespace one_of {
/// No law picked.
struct Unset {};
} // namespace one_of

template <ContactLaw... Laws>
struct OneOf {
    static_assert(sizeof...(Laws) > 0, "OneOf needs at least one law");
    static_assert((!UsesCompaction<Laws> && ...),
                  "OneOf does not support laws that use compaction (ExcludedVolume)");

    /// Alternative 0 is unset; alternative k + 1 is the k-th law's.
    using Params = std::variant<one_of::Unset, typename Laws::Params...>;
    using State = std::variant<one_of::Unset, typename Laws::State...>;
    static_assert(std::is_trivially_copyable_v<State>);

    template <std::size_t I>
    using law = std::tuple_element_t<I - 1, std::tuple<Laws...>>;
    static constexpr std::size_t size = sizeof...(Laws);

    /// Where L is in the set, 1-based (the variants' index).
    template <class L>
    static constexpr std::size_t index_of() {
        constexpr bool same[] = {std::is_same_v<L, Laws>...};
        std::size_t found = 0, count = 0;
        for (std::size_t k = 0; k < sizeof...(Laws); ++k)
            if (same[k]) {
                found = k + 1;
                ++count;
            }
        return count == 1 ? found : 0;
    }
    /// Params that pick law L (which must be in the set once).
    template <class L>
    static Params make(typename L::Params p) {
        constexpr std::size_t i = index_of<L>();
        static_assert(i > 0, "OneOf::make<L>: L is not in the set, or is in it twice");
        return Params(std::in_place_index<i>, p);
    }
    static bool is_set(const Params& p) { return p.index() != 0; }

    static void validate(const Params& p) {
        dispatch(p.index(), [&]<std::size_t I>() { law<I>::validate(std::get<I>(p)); });
    }
    static double stiffness(const Params& p) {
        double k = 0.0;
        dispatch(p.index(), [&]<std::size_t I>() { k = law<I>::stiffness(std::get<I>(p)); });
        return k;
    }
    static double reach(const Params& p, double r_i, double r_j) {
        double r = 0.0;
        dispatch(p.index(), [&]<std::size_t I>() { r = law<I>::reach(std::get<I>(p), r_i, r_j); });
        return r;
    }

    /// The picked law's damping ratio; 0 for one without the hook (a series dashpot).
    static double damping_ratio(const Params& p, double m) requires(HasDampingRatio<Laws> || ...) {
        double z = 0.0;
        dispatch(p.index(), [&]<std::size_t I>() {
            if constexpr (HasDampingRatio<law<I>>) z = law<I>::damping_ratio(std::get<I>(p), m);
        });
        return z;
    }

    static ContactResponse<State> evaluate(const Params& p, const State& s,
                                           const ContactKinematics& k) {
        ContactResponse<State> out;
        dispatch(p.index(), [&]<std::size_t I>() {
            const auto r = law<I>::evaluate(std::get<I>(p), state<I>(s), k);
            out.normal_force = r.normal_force;
            out.tangential_force = r.tangential_force;
            out.dissipated = r.dissipated;
            out.state.template emplace<I>(r.state);
        });
        return out;
    }

    /// The picked law's stored energy; 0 for one without the hook.
    static double stored_energy(const Params& p, const State& s,
                                const ContactKinematics& k) requires(HasStoredEnergy<Laws> || ...) {
        double e = 0.0;
        dispatch(p.index(), [&]<std::size_t I>() {
            if constexpr (HasStoredEnergy<law<I>>)
                e = law<I>::stored_energy(std::get<I>(p), state<I>(s), k);
        });
        return e;
    }

private:
    /// Law I's state; fresh where the contact holds none of it yet.
    template <std::size_t I>
    static typename law<I>::State state(const State& s) {
        const auto* held = std::get_if<I>(&s);
        return held ? *held : typename law<I>::State{};
    }
    /// Calls f.template operator()<I>() for the picked law I (nothing when unset).
    template <class F>
    static void dispatch(std::size_t index, F&& f) {
        [&]<std::size_t... K>(std::index_sequence<K...>) {
            (void)((index == K + 1 ? (f.template operator()<K + 1>(), true) : false) || ...);
        }
        (std::make_index_sequence<sizeof...(Laws)>{});
    }
};

} // namespace viscodem
