#pragma once
// The bridges of a capillary rule in a running Simulation: how many there are, and the water
// content shared over them (V_b = V_w / N_b, docs/parameters.md). Engine-side bookkeeping: it walks
// the rule's contact list (Simulation::contacts<R>) and rebuilds the neighbour lists, which the
// law (contact/capillary.hpp) knows nothing of.
#include <cstddef>
#include <type_traits>

#include "viscodem/contact/capillary.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

namespace capillary {
namespace detail {
template <class P>
concept is_capillary_params = requires(const P& p) {
    p.bridge_volume;
    p.surface_tension;
    p.contact_angle_deg;
};

template <class P>
constexpr bool holds_capillary() {
    if constexpr (is_capillary_params<P>)
        return true;
    else if constexpr (requires {
                           &P::first;
                           &P::second;
                       })
        return holds_capillary<decltype(P::first)>() || holds_capillary<decltype(P::second)>();
    else
        return false;
}

/// The capillary parameters inside a rule's parameters (a Capillary, or a Sum holding one).
template <class P>
auto& find_params(P& p) {
    if constexpr (is_capillary_params<P>)
        return p;
    else if constexpr (holds_capillary<decltype(P::first)>())
        return find_params(p.first);
    else
        return find_params(p.second);
}
template <class S>
bool has_bridge(const S& s) {
    if constexpr (requires { bool(s.bridge); }) {
        return s.bridge;
    } else if constexpr (requires {
                             s.first;
                             s.second;
                         }) {
        return has_bridge(s.first) || has_bridge(s.second);
    } else {
        return false;
    }
}
} // namespace detail

/// Bridges of rule R now: contacts that touch, or whose state holds a bridge.
template <std::size_t R, class Sim>
std::size_t count_bridges(const Sim& sim) {
    const auto& a = sim.assembly();
    const auto& L = sim.template contacts<R>();
    std::size_t n = 0;
    for (std::size_t k = 0; k < L.i.size(); ++k) {
        const auto i = L.i[k], j = L.j[k];
        const double dist =
            norm(a.domain.minimum_image(a.pebble_position[j] - a.pebble_position[i]));
        if (detail::has_bridge(L.state[k]) || dist <= a.pebble_radius[i] + a.pebble_radius[j]) ++n;
    }
    for (std::size_t k = 0; k < L.wall_pebble.size(); ++k) {
        const auto p = L.wall_pebble[k];
        const Wall& w = a.walls[L.wall_index[k]];
        const double dist =
            norm(closest_point_on_segment(w.a, w.b, a.pebble_position[p]) - a.pebble_position[p]);
        if (detail::has_bridge(L.wall_state[k]) || dist <= a.pebble_radius[p]) ++n;
    }
    return n;
}

/// Water content shared over the bridges (V_b = V_w / N_b, docs/parameters.md): sets the bridge
/// volume of rule R to total_volume / count_bridges and returns the count. Call it when the
/// bridges exist (after packing); the neighbour lists are rebuilt for the new reach.
template <std::size_t R, class Sim>
std::size_t share_water(Sim& sim, double total_volume) {
    require_positive("capillary total water volume [m^3]", total_volume);
    const std::size_t n = count_bridges<R>(sim);
    if (n == 0)
        throw input_error(viscodem::detail::concat("capillary: no bridges to share ", total_volume,
                                                   " m^3 of water over (rule ", R,
                                                   " has no touching contacts)"));
    using P = std::remove_cvref_t<decltype(sim.template params<R>())>;
    static_assert(detail::holds_capillary<P>(), "share_water: rule R holds no Capillary law");
    auto& p = detail::find_params(sim.template params<R>());
    p.bridge_volume = total_volume / double(n);
    require_positive("capillary bridge_volume [m^3]", p.bridge_volume);
    sim.force_rebuild();
    return n;
}
} // namespace capillary

} // namespace viscodem
