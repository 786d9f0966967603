#pragma once
// Stress and strain of a boxed sample, compression positive throughout.
//
// Two independent measures of the same stress: the walls (force over length and thickness) and
// the contacts inside (Love-Weber average, sigma_ij = -(1/(A t)) sum_c f_i l_j, with f the force on
// the pebble and l its branch vector). In static equilibrium the two agree, so their difference
// is a check that a consolidated sample has really settled. The box itself (walls, geometry, wall
// stresses, strains) is core/box.hpp; io/box_history.hpp records it to CSV.
#include <array>
#include <cmath>

#include "viscodem/core/box.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

/// A 2x2 stress tensor [Pa], compression positive.
struct StressTensor {
    double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
    double mean() const { return 0.5 * (xx + yy); }
    /// Radius of Mohr's circle of the symmetric part: the largest shear stress.
    double max_shear() const {
        const double s = 0.5 * (xy + yx);
        return std::sqrt(0.25 * (xx - yy) * (xx - yy) + s * s);
    }
};

namespace detail {
/// Adds contact c's force times its body branch (the Love-Weber sum, before the volume).
template <class Contact>
void add_love_weber(StressTensor& s, const Contact& c) {
    s.xx += c.force_on_i.x * c.body_branch.x;
    s.xy += c.force_on_i.x * c.body_branch.y;
    s.yx += c.force_on_i.y * c.body_branch.x;
    s.yy += c.force_on_i.y * c.body_branch.y;
}
// A compressive contact pushes pebble i away from j: f_i . l < 0, hence the minus sign.
inline void divide_by_volume(StressTensor& s, double area, double thickness) {
    const double scale = -1.0 / (area * thickness);
    s.xx *= scale;
    s.xy *= scale;
    s.yx *= scale;
    s.yy *= scale;
}
} // namespace detail

/// Love-Weber average over every active contact of `sim` (pairs: branch between the two bodies'
/// centroids; walls: the body's half only, centroid to contact point), divided by area *
/// thickness. Body branches keep rigid clumps right: their internal forces never enter.
/// `area` [m^2] is the region the contacts fill, e.g. box_geometry(...).area().
template <class Sim>
StressTensor contact_stress(const Sim& sim, double area) {
    require_positive("contact_stress area [m^2]", area);
    StressTensor s;
    sim.for_each_contact([&](const auto& c) { detail::add_love_weber(s, c); });
    detail::divide_by_volume(s, area, sim.assembly().thickness);
    return s;
}

/// contact_stress split by contact law: element r sums the contacts of rule r, and the elements
/// add up to contact_stress. Which phase pairs carry the load (a skeleton of grains in contact,
/// or the binder between them).
template <class Sim>
std::array<StressTensor, Sim::rule_count> contact_stress_by_rule(const Sim& sim, double area) {
    require_positive("contact_stress_by_rule area [m^2]", area);
    std::array<StressTensor, Sim::rule_count> s{};
    sim.for_each_contact([&](const auto& c) { detail::add_love_weber(s[c.rule], c); });
    for (StressTensor& r : s) detail::divide_by_volume(r, area, sim.assembly().thickness);
    return s;
}

} // namespace viscodem
