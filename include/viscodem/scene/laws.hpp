#pragma once
// The contact laws a scene (scene/spec.hpp, examples/scene) picks from, per phase pair, at run
// time: laws are types, so the set is compiled in (OneOf, contact/one_of.hpp) and a scene's
// config says which of them acts on each pair, with its parameters.
//
// The rules cover every pair of the three disc phases (quartz, bitumen, water) and of each with
// the walls: nine rules, each OneOf the four compositions below. More compositions or phases
// cost compile time in proportion (each rule has its own force loop; measured in
// docs/user-guide.md, "Scenes without C++").
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "viscodem/boundary/switchable.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/capillary.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/contact/one_of.hpp"
#include "viscodem/contact/sum.hpp"
#include "viscodem/core/phase.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/simulation.hpp"

namespace viscodem::scene {

/// linear, burgers, linear+capillary, burgers+capillary (Willett's bridge, Capillary<>).
using Law = OneOf<Linear, Burgers, Sum<Linear, Capillary<>>, Sum<Burgers, Capillary<>>>;
/// The names a config uses, in the order of Law's alternatives 1, 2, ...
inline constexpr std::array<std::string_view, Law::size> law_names = {
    "linear", "burgers", "linear+capillary", "burgers+capillary"};

/// The phases a scene's discs may have; walls are phase::wall.
inline constexpr std::array<PhaseId, 3> disc_phases = {phase::quartz, phase::bitumen, phase::water};

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Law>, Rule<phase::quartz, phase::bitumen, Law>,
            Rule<phase::quartz, phase::water, Law>, Rule<phase::bitumen, phase::bitumen, Law>,
            Rule<phase::bitumen, phase::water, Law>, Rule<phase::water, phase::water, Law>,
            Rule<phase::quartz, phase::wall, Law>, Rule<phase::bitumen, phase::wall, Law>,
            Rule<phase::water, phase::wall, Law>>;

/// One Law::Params per rule of Laws, unset where the scene gives none.
using LawParams = std::array<Law::Params, Laws::size>;

/// Every stage of a scene runs in this one type: the stages swap its boundary control and set
/// its local damping.
using SceneSimulation = Simulation<Laws, Leapfrog, SwitchableBoundary, LocalDamping>;

/// The rule of the phase pair (a, b), either order.
constexpr std::size_t rule_of(PhaseId a, PhaseId b) {
    return std::size_t(Laws::rule_for(a, b));
}

inline std::optional<PhaseId> parse_phase(std::string_view name) {
    for (PhaseId p : disc_phases)
        if (name == phase::name(p)) return p;
    return std::nullopt;
}

/// The parameters in the form the Simulation takes them.
inline SceneSimulation::params_type as_tuple(const LawParams& p) {
    return [&]<std::size_t... R>(std::index_sequence<R...>) {
        return SceneSimulation::params_type{p[R]...};
    }
    (std::make_index_sequence<Laws::size>{});
}

} // namespace viscodem::scene
