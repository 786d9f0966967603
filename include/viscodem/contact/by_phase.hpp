#pragma once
// Compile-time dispatch of unordered phase pairs to contact laws.
//
//   using Laws = ByPhase<Rule<phase::quartz, phase::quartz, Linear>,
//                        Rule<phase::bitumen, phase::any, Burgers>,
//                        Rule<phase::any, phase::wall, Linear>>;
//
// The first rule matching (a, b) or (b, a) wins, so dispatch is symmetric by construction. Every
// pair of the phases named in the rules must be covered, or the program does not compile. Each
// rule owns its parameters and its own contiguous contact storage, so two rules with the same
// law (bitumen-bitumen and bitumen-quartz Burgers) keep separate parameters.
#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <utility>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/phase.hpp"

namespace viscodem {

template <PhaseId A, PhaseId B, class Law>
struct Rule {
    static_assert(check_contact_law<Law>());
    using law = Law;
    static constexpr PhaseId first = A;
    static constexpr PhaseId second = B;
    static constexpr bool matches_ordered(PhaseId x, PhaseId y) {
        return (A == phase::any || A == x) && (B == phase::any || B == y);
    }
    static constexpr bool matches(PhaseId x, PhaseId y) {
        return matches_ordered(x, y) || matches_ordered(y, x);
    }
};

namespace detail {
template <class T>
struct is_rule : std::false_type {};
template <PhaseId A, PhaseId B, class L>
struct is_rule<Rule<A, B, L>> : std::true_type {};

template <PhaseId A, PhaseId B, bool Covered>
struct phase_pair_check {
    static_assert(Covered, "ByPhase: no rule covers the phase pair (A, B) named in this "
                           "instantiation; add a Rule for it or a Rule with phase::any");
    static constexpr bool value = Covered;
};
} // namespace detail

template <class... Rules>
struct ByPhase {
    static_assert(sizeof...(Rules) > 0, "ByPhase needs at least one Rule");
    static_assert((detail::is_rule<Rules>::value && ...),
                  "every argument of ByPhase must be a Rule<PhaseA, PhaseB, Law>");

    using rules = std::tuple<Rules...>;
    using params_type = std::tuple<typename Rules::law::Params...>;
    static constexpr std::size_t size = sizeof...(Rules);

    /// Index of the first rule matching (x, y), or -1.
    static constexpr int rule_for(PhaseId x, PhaseId y) {
        int index = 0;
        int found = -1;
        ((found < 0 && Rules::matches(x, y) ? (found = index, ++index) : ++index), ...);
        return found;
    }

    /// rule_for resolved into a table over all phases, for the broad phase.
    static constexpr std::array<std::int8_t, phase::max_phases* phase::max_phases> table = [] {
        std::array<std::int8_t, phase::max_phases * phase::max_phases> t{};
        for (int x = 0; x < phase::max_phases; ++x)
            for (int y = 0; y < phase::max_phases; ++y)
                t[x * phase::max_phases + y] =
                    static_cast<std::int8_t>(rule_for(PhaseId(x), PhaseId(y)));
        return t;
    }();

private:
    static constexpr std::array<PhaseId, 2 * sizeof...(Rules)> named = {Rules::first...,
                                                                        Rules::second...};
    template <std::size_t I, std::size_t J>
    static constexpr bool check_pair() {
        constexpr PhaseId a = named[I], b = named[J];
        // Walls never touch walls, so (wall, wall) needs no rule.
        if constexpr (a == phase::any || b == phase::any ||
                      (a == phase::wall && b == phase::wall)) {
            return true;
        } else {
            return detail::phase_pair_check<a, b, rule_for(a, b) >= 0>::value;
        }
    }
    // Row by row: one fold over all n^2 pairs exceeds clang's nesting limit (256) from nine
    // rules on (18 named phases, 324 pairs).
    template <std::size_t I, std::size_t... J>
    static constexpr bool check_row(std::index_sequence<J...>) {
        return (check_pair<I, J>() && ...);
    }
    template <std::size_t... I>
    static constexpr bool check_all(std::index_sequence<I...>) {
        return (check_row<I>(std::make_index_sequence<named.size()>{}) && ...);
    }

public:
    static constexpr bool covers_named_pairs = check_all(std::make_index_sequence<named.size()>{});
    static_assert(covers_named_pairs);
};

/// One law for every pair (and every wall).
template <class Law>
using Uniform = ByPhase<Rule<phase::any, phase::any, Law>>;

namespace detail {
template <class T>
struct is_by_phase : std::false_type {};
template <class... R>
struct is_by_phase<ByPhase<R...>> : std::true_type {};

template <class T>
struct as_law_set {
    using type = Uniform<T>;
};
template <class... R>
struct as_law_set<ByPhase<R...>> {
    using type = ByPhase<R...>;
};
} // namespace detail

/// A plain ContactLaw becomes Uniform<Law>; a ByPhase stays as it is.
template <class T>
using law_set_t = typename detail::as_law_set<T>::type;

} // namespace viscodem
