#pragma once
// ExcludedVolume<Inner>: a contact law for discs that stand for a nearly incompressible material
// (bitumen). Each such disc keeps its area: the area it shares with its partners, S_p (the
// lenses of its touching contacts), may not grow past what it shared as built, its budget B_p
// (Simulation::set_overlap_budgets), without meeting the material's bulk modulus K_b. The energy
// is per disc,
//
//   E = sum_p 1/2 K_b t <S_p - B_p>^2 / A_p,     <x> = max(x, 0),  A_p = pi r_p^2,
//
// i.e. the disc's pressure is p_p = K_b <S_p - B_p> / A_p (its area strain times K_b), and each
// touching contact of the law carries, besides Inner's force, that pressure over its chord,
//
//   f_n = t s L'(overlap) (p_i + p_j),      L' = dL / d overlap = the lens' chord,
//
// (dE / d overlap of that contact; s the contact's share, below).
//
// Why per disc and not per contact: the Burgers normal element is a Maxwell fluid in compression,
// so under a constant force its overlap grows without bound and bitumen discs vanish into each
// other and into grains. Real bitumen flows in shear but keeps its volume (bulk modulus of order
// GPa against shear moduli of 1e4-1e8 Pa when warm). A spring per contact would resist every
// compression of a contact, also the one a shear at constant volume makes along its compressive
// axis, and turn the fluid into a stiff elastic packing. The disc's shared area barely moves in
// such a shear (one lens grows about as much as another shrinks); it grows when the disc is
// squeezed from all sides, i.e. when volume is lost. Shear, and normal flow that keeps the
// volume, stay the inner law's.
//
// Why the lens area and not the overlap: the room the material takes is the union of its discs
// less what grains cover, and a contact takes the lens area L ~ (4/3) sqrt(2 R*) d^1.5 out of it,
// not an amount proportional to its overlap d. With the summed overlap held instead (the first
// version of this law), overlap moved from a bitumen pair (small R*) onto a bitumen-quartz
// contact (R* about the disc radius) at a constant sum still lost area: 2.3 % of the oil sand's
// bitumen at 10 degC in consolidation.
//
// The share s: a lens between two discs of the material is area both have, but the union loses
// it once, so each disc books half of it (share = 0.5 on such a rule); against a grain the disc
// loses the whole lens (share = 1, the default). Then sum_p S_p is the area the material lost,
// exactly for pairwise overlaps.
//
// B_p is a disc's shared area as built (oilsand::detail::set_as_built_references); a pebble
// with no budget (< 0: quartz, or a disc never given one) adds nothing. Contacts that form or
// break change S_p continuously (a contact enters and leaves at overlap 0), so the budget is a
// property of the disc, not of its contacts.
//
// A contact enters S_p through a smoothed lens, Lt(d): below the onset d_s = onset_ratio R* the
// cubic a d^2 + b d^3 that meets L and L' at d_s (it has L' >= 0, and Lt' rises from 0). With
// the lens itself a contact that forms beside a compacted disc would take the disc's pressure
// with an infinite stiffness at first touch (L' ~ sqrt(d)), which an explicit step turns into
// energy (seen with the overlap measure and no onset: the quick sample's energy books off by
// 14 % at dt = 0.3 dt_crit).
//
// The law's stiffness for the critical step is the inner law's plus 3 K_b t: a contact's own
// term is K_b t s^2 L'^2 (1 / A_i + 1 / A_j), and L'^2 / A is at most 0.25 for a disc against a
// plane up to an overlap of a tenth of its radius; a disc pressed from one side sees that of all
// its contacts (a rank-one coupling), and the engine sums the law's stiffness over the disc's
// contacts, so this bounds discs of up to 11 contacts.
//
// Stored energy: the per-disc energy is shared over the disc's contacts in proportion to their
// measure s Lt (exact in the sum), 1/2 K_b t <S_p - B_p>^2 / A_p * s Lt / S_p for each side.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

namespace detail {
/// Area L [m^2] shared by two discs of radii r_i, r_j >= 0 whose overlap is d (r_j = 0: disc i
/// and a half-plane), and its derivative dL/dd, the chord [m].
struct Lens {
    double area = 0.0, chord = 0.0;
};
inline Lens lens(double d, double r_i, double r_j) {
    if (!(d > 0.0)) return {};
    if (r_j <= 0.0) {
        if (d >= 2.0 * r_i) return {std::numbers::pi * r_i * r_i, 0.0};
        const double h = std::sqrt(d * (2.0 * r_i - d)); // half chord
        const double theta = std::acos((r_i - d) / r_i);
        return {r_i * r_i * theta - (r_i - d) * h, 2.0 * h};
    }
    const double dist = r_i + r_j - d;
    const double r_small = std::min(r_i, r_j);
    if (dist <= std::fabs(r_i - r_j)) return {std::numbers::pi * r_small * r_small, 0.0};
    // x_i: from centre i to the radical line; the half-angles seen from each centre.
    const double x_i = (dist * dist + r_i * r_i - r_j * r_j) / (2.0 * dist);
    const double x_j = dist - x_i;
    const double h = std::sqrt(std::max(0.0, r_i * r_i - x_i * x_i));
    const double th_i = std::atan2(h, x_i), th_j = std::atan2(h, x_j);
    // r^2 (theta - sin theta cos theta) per side, with sin 2 theta / 2 = h x / r^2.
    return {r_i * r_i * th_i - h * x_i + r_j * r_j * th_j - h * x_j, 2.0 * h};
}
} // namespace detail

template <ContactLaw Inner>
struct ExcludedVolume {
    using inner_law = Inner;
    static constexpr bool uses_compaction = true;
    /// The bulk springs' energy is stored exactly; the rest is the inner law's.
    static constexpr bool keeps_energy_books = viscodem::keeps_energy_books<Inner>;

    struct Params {
        typename Inner::Params inner{};
        /// K_b t [N/m] > 0: the material's bulk modulus times the thickness (bulk_stiffness_for).
        double bulk_stiffness = 0.0;
        /// d_s / R* > 0 (see the header): a numerical onset, small against the overlaps the
        /// discs are built with (0.1 R in the oil-sand samples).
        double onset_ratio = 0.02;
        /// The part of a contact's lens each disc books (header): 0.5 where both discs are the
        /// material, 1 against a grain.
        double share = 1.0;
    };
    using State = typename Inner::State;

    /// K_b t for a bulk modulus K_b [Pa] and thickness t [m].
    static double bulk_stiffness_for(double bulk_modulus, double thickness) {
        return bulk_modulus * thickness;
    }

    static void validate(const Params& p) {
        Inner::validate(p.inner);
        require_positive("excluded volume bulk_stiffness [N/m]", p.bulk_stiffness);
        require_positive("excluded volume onset_ratio", p.onset_ratio);
        require(p.share > 0.0 && p.share <= 1.0,
                detail::concat("excluded volume share must be in (0, 1], got ", p.share));
    }
    static double onset(const Params& p, double r_i, double r_j) {
        const double rs = r_j > 0.0 ? r_i * r_j / (r_i + r_j) : r_i;
        return p.onset_ratio * rs;
    }
    /// The smoothed lens Lt(overlap) and its slope (header) [m^2, m], before the share.
    static detail::Lens smoothed_lens(const Params& p, double overlap, double r_i, double r_j) {
        if (!(overlap > 0.0)) return {};
        const double ds = onset(p, r_i, r_j);
        if (overlap >= ds) return detail::lens(overlap, r_i, r_j);
        const detail::Lens at = detail::lens(ds, r_i, r_j);
        const double a = (3.0 * at.area - at.chord * ds) / (ds * ds);
        const double b = (at.chord * ds - 2.0 * at.area) / (ds * ds * ds);
        return {overlap * overlap * (a + b * overlap), overlap * (2.0 * a + 3.0 * b * overlap)};
    }
    /// What a touching contact adds to each of its discs' shared areas: s Lt(overlap) [m^2].
    static double compaction_measure(const Params& p, double overlap, double r_i, double r_j) {
        return p.share * smoothed_lens(p, overlap, r_i, r_j).area;
    }
    static double stiffness(const Params& p) {
        return double(Inner::stiffness(p.inner)) + 3.0 * p.bulk_stiffness;
    }
    static double reach(const Params& p, double r_i, double r_j) {
        return Inner::reach(p.inner, r_i, r_j);
    }
    /// The bulk term is algebraic: only the inner law's update has a step limit of its own.
    static double time_step_limit(const Params& p) requires HasTimeStepLimit<Inner> {
        return Inner::time_step_limit(p.inner);
    }
    /// The inner law's dashpot seen against the summed stiffness (for the critical step).
    static double damping_ratio(const Params& p, double m) requires HasDampingRatio<Inner> {
        return Inner::damping_ratio(p.inner, m) *
               std::sqrt(double(Inner::stiffness(p.inner)) / stiffness(p));
    }

    /// A disc's pressure over K_b: its excess shared area over its own area [-].
    static double area_strain(double excess, double radius) {
        return radius > 0.0 ? excess / (std::numbers::pi * radius * radius) : 0.0;
    }
    /// The bulk part of the normal force [N] (> 0 repulsive): K_b t s Lt' (e_i + e_j), e the
    /// discs' area strains past their budgets.
    static double bulk_force(const Params& p, const ContactKinematics& k) {
        if (!(k.overlap > 0.0)) return 0.0;
        const double e =
            area_strain(k.compaction_i, k.radius_i) + area_strain(k.compaction_j, k.radius_j);
        if (!(e > 0.0)) return 0.0;
        return p.bulk_stiffness * p.share *
               smoothed_lens(p, k.overlap, k.radius_i, k.radius_j).chord * e;
    }
    /// The bulk spring of a touching contact of discs compacted past their budgets, d f_n / d
    /// overlap at fixed pressures' partners [N/m]: K_b t s^2 Lt'^2 (1 / A_i + 1 / A_j) (the
    /// network solve's spring; 0 where the overlap is not positive).
    static double bulk_contact_stiffness(const Params& p, double overlap, double r_i, double r_j) {
        const double c = smoothed_lens(p, overlap, r_i, r_j).chord;
        const double inv_area = (r_i > 0.0 ? 1.0 / (std::numbers::pi * r_i * r_i) : 0.0) +
                                (r_j > 0.0 ? 1.0 / (std::numbers::pi * r_j * r_j) : 0.0);
        return p.bulk_stiffness * p.share * p.share * c * c * inv_area;
    }

    static ContactResponse<State> evaluate(const Params& p, const State& s,
                                           const ContactKinematics& k) {
        ContactResponse<State> r = Inner::evaluate(p.inner, s, k);
        r.normal_force += bulk_force(p, k);
        return r;
    }

    static double stored_energy(const Params& p, const State& s, const ContactKinematics& k) {
        double e = 0.0;
        if (k.overlap > 0.0) {
            const double x = compaction_measure(p, k.overlap, k.radius_i, k.radius_j);
            const auto part = [&](double c, double sum, double radius) {
                return sum > 0.0 && radius > 0.0
                           ? 0.5 * p.bulk_stiffness * c * area_strain(c, radius) * x / sum
                           : 0.0;
            };
            e += part(k.compaction_i, k.overlap_sum_i, k.radius_i) +
                 part(k.compaction_j, k.overlap_sum_j, k.radius_j);
        }
        if constexpr (HasStoredEnergy<Inner>) e += Inner::stored_energy(p.inner, s, k);
        return e;
    }
};

} // namespace viscodem
