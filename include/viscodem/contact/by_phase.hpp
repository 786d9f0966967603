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
#include <type_traits>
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

/// A phase as a template argument that g++ prints by name (phase_label{"quartz"}), so that the
/// diagnostic of an uncovered pair names its phases rather than their ids.
struct phase_label {
    char text[12]{};
    constexpr explicit phase_label(PhaseId p) {
        const char* name = phase::name(p);
        std::size_t n = 0;
        for (; name[n] != '\0'; ++n) text[n] = name[n];
        if (p != phase::quartz && p != phase::bitumen && p != phase::water && p != phase::wall) {
            text[n++] = ' '; // an unnamed phase: "phase 7"
            if (p >= 10) text[n++] = char('0' + p / 10 % 10);
            text[n] = char('0' + p % 10);
        }
    }
};

template <phase_label...>
inline constexpr bool never = false;

template <phase_label A, phase_label B>
struct no_rule_covers {
    static_assert(
        never<A, B>,
        "ByPhase: no rule covers the phase pair named in 'no_rule_covers<phase_label{...}, "
        "phase_label{...}>' above; add a Rule<PhaseA, PhaseB, Law> for it or a Rule with "
        "phase::any");
    static constexpr bool value = false;
};

struct phase_pair {
    PhaseId first = 0, second = 0;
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
    /// Each unordered pair of named phases that no rule covers, once.
    struct Uncovered {
        std::array<detail::phase_pair, named.size() * named.size()> pairs{};
        std::size_t count = 0;
    };
    static constexpr Uncovered uncovered = [] {
        Uncovered u;
        for (std::size_t i = 0; i < named.size(); ++i)
            for (std::size_t j = i; j < named.size(); ++j) {
                const PhaseId a = named[i], b = named[j];
                // Walls never touch walls, so (wall, wall) needs no rule.
                if (a == phase::any || b == phase::any || (a == phase::wall && b == phase::wall) ||
                    rule_for(a, b) >= 0)
                    continue;
                bool seen = false;
                for (std::size_t k = 0; k < u.count; ++k)
                    seen = seen || (u.pairs[k].first == a && u.pairs[k].second == b) ||
                           (u.pairs[k].first == b && u.pairs[k].second == a);
                if (!seen) u.pairs[u.count++] = {a, b};
            }
        return u;
    }();
    template <std::size_t... K>
    static constexpr bool report_uncovered(std::index_sequence<K...>) {
        return (detail::no_rule_covers<detail::phase_label(uncovered.pairs[K].first),
                                       detail::phase_label(uncovered.pairs[K].second)>::value &&
                ...);
    }

public:
    static constexpr bool covers_named_pairs = uncovered.count == 0;
    static_assert(covers_named_pairs ||
                  !report_uncovered(std::make_index_sequence<uncovered.count>{}));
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

namespace detail {
template <std::size_t N>
struct rules {};
template <std::size_t N>
struct given {};

template <class Rules, class Given>
struct law_parameter_sets;
template <std::size_t R, std::size_t G>
struct law_parameter_sets<rules<R>, given<G>> {
    static_assert(R == G,
                  "Simulation needs one law parameter set (the law's Params) per contact rule, in "
                  "rule order: {grains, walls} for ByPhase<Rule<..., Linear>, Rule<..., Linear>>, "
                  "{p} for a single law; the counts are in 'law_parameter_sets<rules<R>, "
                  "given<G>>' above");
};

/// Fewer sets than rules, written as designated initialisers without their type
/// ({{.normal_stiffness = 1e6}}): only a constructor with the rules' own types can take them.
template <class Tuple, std::size_t K, class = std::make_index_sequence<K>>
struct too_few_rule_params;
template <class... P, std::size_t K, std::size_t... I>
struct too_few_rule_params<std::tuple<P...>, K, std::index_sequence<I...>> {
    too_few_rule_params() = default;
    template <class Given = given<K>>
    too_few_rule_params(const std::tuple_element_t<I, std::tuple<P...>>&...) {
        static_cast<void>(law_parameter_sets<rules<sizeof...(P)>, Given>{});
    }
};

template <class Tuple, class = std::make_index_sequence<std::tuple_size_v<Tuple> - 1>>
class rule_params;
template <class... P, std::size_t... K>
class rule_params<std::tuple<P...>, std::index_sequence<K...>>
    : public std::tuple<P...>, private too_few_rule_params<std::tuple<P...>, K + 1>... {
    using last = std::tuple_element_t<sizeof...(P) - 1, std::tuple<P...>>;

public:
    using too_few_rule_params<std::tuple<P...>, K + 1>::too_few_rule_params...;
    rule_params() = default;
    rule_params(std::tuple<P...> sets) : std::tuple<P...>(std::move(sets)) {}
    rule_params(P... sets) : std::tuple<P...>(std::move(sets)...) {}

    /// One set too many, of the last rule's type (typed or not).
    template <class Given = given<sizeof...(P) + 1>>
    rule_params(const P&..., const last&) {
        static_cast<void>(law_parameter_sets<rules<sizeof...(P)>, Given>{});
    }
    /// Typed sets of another count, or of other laws than the rules'.
    template <class... A>
    requires(sizeof...(A) > 0 &&
             !(sizeof...(A) == sizeof...(P) && (std::is_convertible_v<A, P> && ...)) &&
             !(sizeof...(A) == 1 && (std::is_convertible_v<A, std::tuple<P...>> && ...)))
        rule_params(A&&...) {
        if constexpr (sizeof...(A) != sizeof...(P))
            static_cast<void>(law_parameter_sets<rules<sizeof...(P)>, given<sizeof...(A)>>{});
        else
            static_assert(sizeof...(A) != sizeof...(P),
                          "Simulation: a law parameter set is not the Params of its rule's law "
                          "(A = the sets given, P = the rules' Params, above): give one per rule, "
                          "in rule order");
    }
};
} // namespace detail

/// What Simulation's constructor takes for the laws: one Params per rule, in rule order, as a
/// brace list ({grains, walls}, {{.normal_stiffness = 1e6}}) or a params_type tuple. It is the
/// tuple (std::get works); a list of the wrong length or types fails with a sentence instead of
/// "no matching function".
template <class ParamsTuple>
using RuleParams = detail::rule_params<ParamsTuple>;

} // namespace viscodem
