#pragma once
// Capillary<Formula>: a pendular water bridge (Yade ViscElCapMat, LIGGGHTS
// easo/capillary/viscous). The bridge forms when the two surfaces first touch, pulls them
// together across the gap until the rupture distance, then breaks and forms again only on a new
// touch. It is an attraction only: combine it with a contact law, Sum<Linear, Capillary<>>.
//
// Engine semantics it relies on: a contact is evaluated while overlap > -reach and is reset to a
// fresh State beyond, so reach is the rupture distance and State carries "bridge exists".
//
// Conventions (docs/contact-laws.md):
//  - walls: the wall counts as a pebble of the same radius, so R = R1 (Yade's choice). The plane
//    limit of 2 R1 R2 / (R1 + R2) would be 2 R1: a wall bridge here is half the sphere-plane one.
//  - 2D: by default the sphere formula is applied unchanged to a disc of thickness t
//    (what 2D codes do, presumably the paper too: UNCONFIRMED; docs/contact-laws.md);
//    TwoD::spheres_along_thickness scales it by t / (2R), as if a row of spheres filled the
//    thickness.
//  - while the surfaces overlap the bridge keeps its contact value F(0) (LIGGGHTS); Yade drops it
//    (attract_when_overlapping = false).
#include <cmath>
#include <cstddef>
#include <numbers>

#include "viscodem/contact/capillary_formulas.hpp"
#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

namespace capillary {
/// How a sphere formula becomes a disc force.
enum class TwoD {
    sphere,                 ///< F_2D = F_sphere (paper-faithful default)
    spheres_along_thickness ///< F_2D = F_sphere t / (2R)
};

/// The parameters of a bridge, the same for every formula.
struct Params {
    double bridge_volume = 0.0;    ///< V per bridge [m^3]; share_water() sets it from a total
    double surface_tension = 0.0;  ///< gamma [N/m]
    double contact_angle_deg = 0.; ///< theta in [0, 90) [deg]
    capillary::Rupture rupture = capillary::Rupture::lian;
    /// Viscous bridge force (LIGGGHTS, after Nase et al.): normal 6 pi mu R*^2 v_n / s',
    /// tangential (8/15 ln(R*/s') + 0.9588) 6 pi mu R* v_t, R* = R1 R2 / (R1 + R2),
    /// s' = max(s, min_separation_ratio R*). 0: none.
    double viscosity = 0.0;             ///< mu [Pa s]
    double min_separation_ratio = 0.01; ///< s'_min / R* [-]
    capillary::TwoD two_d = capillary::TwoD::sphere;
    bool attract_when_overlapping = true;
};

/// Per-contact history.
struct State {
    bool bridge = false; ///< a fresh contact has no bridge until the surfaces touch

    template <class Archive>
    void serialize(Archive& ar) {
        ar("bridge", bridge);
    }
};
} // namespace capillary

template <class Formula = capillary::Willett>
struct Capillary {
    using formula = Formula;

    using Params = capillary::Params;
    using State = capillary::State;

    static void validate(const Params& p) {
        require_positive("capillary bridge_volume [m^3]", p.bridge_volume);
        require_positive("capillary surface_tension [N/m]", p.surface_tension);
        require_in_range("capillary contact_angle_deg", p.contact_angle_deg, 0.0, 90.0);
        require_non_negative("capillary viscosity [Pa s]", p.viscosity);
        require_positive("capillary min_separation_ratio", p.min_separation_ratio);
    }

    /// A bridge is a weak attraction (about 2 pi R gamma over a gap of order V^(1/3): ~1 N/m for
    /// 0.1 mm grains, against 1e6..1e9 N/m contact springs), so it does not limit the time step.
    /// The viscous bridge is a dashpot: keep dt below m* s' / (3 pi mu R*^2) yourself.
    static double stiffness(const Params&) { return 0.0; }

    static double reach(const Params& p, double r_i, double r_j) {
        return capillary::rupture_distance(p.rupture, p.bridge_volume,
                                           capillary::effective_radius(r_i, partner(r_i, r_j)),
                                           theta(p));
    }

    /// The bridge at gap s (attractive magnitude, 2D policy applied) [N].
    static double bridge_force(const Params& p, double gap, double r_i, double r_j,
                               double thickness) {
        const double r2 = partner(r_i, r_j);
        capillary::Bridge b;
        b.gap = gap > 0.0 ? gap : 0.0;
        b.radius = capillary::effective_radius(r_i, r2);
        b.radius_1 = r_i;
        b.radius_2 = r2;
        b.volume = p.bridge_volume;
        b.surface_tension = p.surface_tension;
        b.contact_angle = theta(p);
        return Formula::force(b) * scale_2d(p, b.radius, thickness);
    }

    static ContactResponse<State> evaluate(const Params& p, const State& s,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        const bool bridge = s.bridge || k.overlap >= 0.0;
        if (!bridge) return r; // approaching dry: nothing until the surfaces touch
        const double gap = -k.overlap;
        if (gap >= reach(p, k.radius_i, k.radius_j)) return r; // ruptured: fresh state
        r.state.bridge = true;
        double fn = 0.0;
        if (k.overlap <= 0.0 || p.attract_when_overlapping)
            fn = -bridge_force(p, gap, k.radius_i, k.radius_j, k.thickness);
        double ft = 0.0;
        if (p.viscosity > 0.0) {
            const double rr = reduced_radius(k.radius_i, k.radius_j);
            const double sep = std::fmax(gap, p.min_separation_ratio * rr);
            const double scale = scale_2d(
                p, capillary::effective_radius(k.radius_i, partner(k.radius_i, k.radius_j)),
                k.thickness);
            const double stokes = 6.0 * std::numbers::pi * p.viscosity * rr * scale;
            const double cn = stokes * rr / sep;
            const double ct = (8.0 / 15.0 * std::log(rr / sep) + 0.9588) * stokes;
            fn += cn * k.overlap_rate;
            ft = ct * k.tangential_velocity;
            r.dissipated = (cn * k.overlap_rate * k.overlap_rate +
                            ct * k.tangential_velocity * k.tangential_velocity) *
                           k.dt;
        }
        r.normal_force = fn;
        r.tangential_force = ft;
        return r;
    }

private:
    static double theta(const Params& p) { return p.contact_angle_deg * std::numbers::pi / 180.0; }
    /// A wall (radius 0 in the kinematics) counts as a pebble of the same radius.
    static double partner(double r_i, double r_j) { return r_j > 0.0 ? r_j : r_i; }
    static double reduced_radius(double r_i, double r_j) {
        const double r2 = partner(r_i, r_j);
        return r_i * r2 / (r_i + r2);
    }
    static double scale_2d(const Params& p, double radius, double thickness) {
        return p.two_d == capillary::TwoD::sphere ? 1.0 : thickness / (2.0 * radius);
    }
};

static_assert(check_contact_law<Capillary<>>());

} // namespace viscodem
