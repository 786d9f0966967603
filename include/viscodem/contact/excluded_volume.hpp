#pragma once
// ExcludedVolume<Inner>: a contact law for discs that stand for a nearly incompressible material
// (bitumen). Each such disc keeps its volume: its summed overlap with its partners, S_p, may not
// grow past the overlap it was built with, its budget B_p (Simulation::set_overlap_budgets),
// without meeting a bulk spring k_b. The energy is per disc,
//
//   E = sum_p 1/2 k_b <S_p - B_p>^2,     <x> = max(x, 0),
//
// so each touching contact of the law carries, besides Inner's force,
//
//   f_n = k_b (<S_i - B_i> + <S_j - B_j>)      (dE / d overlap of that contact).
//
// Why per disc and not per contact: the Burgers normal element is a Maxwell fluid in compression,
// so under a constant force its overlap grows without bound and bitumen discs vanish into each
// other and into grains. Real bitumen flows in shear but keeps its volume (bulk modulus of order
// GPa against shear moduli of 1e4-1e8 Pa when warm). A spring per contact would resist every
// compression of a contact, also the one a shear at constant volume makes along its compressive
// axis, and turn the fluid into a stiff elastic packing. The disc's summed overlap does not move
// in such a shear (one contact closes as much as another opens); it grows only when the disc is
// squeezed from all sides, i.e. when volume is lost. Shear, and normal flow that keeps the
// volume, stay the inner law's.
//
// B_p is a disc's summed overlap as built (oilsand::internal::set_as_built_references); a pebble
// with no budget (< 0: quartz, or a disc never given one) adds nothing. Contacts that form or
// break change S_p continuously (a contact enters and leaves at overlap 0), so the budget is a
// property of the disc, not of its contacts.
//
// k_b per disc from the bulk modulus K_b: a hexagonal packing compacted isotropically by an area
// strain e_v has every contact closing by a e_v / 2 (a the spacing), S_p = 3 a e_v, and the
// pressure sqrt(3) f / (a t) with f = 2 k_b S_p; so K_b = 6 sqrt(3) k_b / t, k_b = K_b t / (6
// sqrt(3)) (bulk_stiffness_for).
//
// The law's stiffness for the critical step is the inner law's plus 12 k_b: a disc with n
// contacts sees up to about k_b n (n + 1) when it is pressed from one side (its own budget and
// its partners'), and the engine sums the law's stiffness over the disc's contacts, so this
// bounds discs of up to 11 contacts (a bitumen disc among small quartz pebbles can have that
// many).
//
// A contact enters S_p through phi(overlap), not the overlap itself: phi(d) = d^2 / (2 d_s) up
// to d_s = onset_ratio R*, d - d_s / 2 beyond (R* the pair's reduced radius). With the overlap
// itself a contact that forms beside a compacted disc would carry k_b <S - B> from its first
// step, a jump of force that an explicit step turns into energy (seen: the quick sample's
// energy books off by 14 % at dt = 0.3 dt_crit, 3 % at 0.1); with phi the force
// k_b (c_i + c_j) phi'(d) rises from 0 over d_s and the books close.
//
// Stored energy: the per-disc energy is shared over the disc's contacts in proportion to their
// phi (exact in the sum), 1/2 k_b <S_p - B_p>^2 phi / S_p for each side.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

template <ContactLaw Inner>
struct ExcludedVolume {
    using inner_law = Inner;
    static constexpr bool uses_compaction = true;
    /// The bulk springs' energy is stored exactly; the rest is the inner law's.
    static constexpr bool keeps_energy_books = viscodem::keeps_energy_books<Inner>;

    struct Params {
        typename Inner::Params inner{};
        /// k_b [N/m] > 0 per disc: force per metre of summed overlap past the disc's budget.
        double bulk_stiffness = 0.0;
        /// d_s / R* > 0 (see the header): a numerical onset, small against the overlaps the
        /// discs are built with (0.1 R in the oil-sand samples).
        double onset_ratio = 0.02;
    };
    using State = typename Inner::State;

    /// k_b for a bulk modulus K_b [Pa] and thickness t [m] (hexagonal packing, header).
    static double bulk_stiffness_for(double bulk_modulus, double thickness) {
        return bulk_modulus * thickness / (6.0 * std::numbers::sqrt3);
    }

    static void validate(const Params& p) {
        Inner::validate(p.inner);
        require_positive("excluded volume bulk_stiffness [N/m]", p.bulk_stiffness);
        require_positive("excluded volume onset_ratio", p.onset_ratio);
    }
    static double onset(const Params& p, double r_i, double r_j) {
        const double rs = r_j > 0.0 ? r_i * r_j / (r_i + r_j) : r_i;
        return p.onset_ratio * rs;
    }
    /// phi(overlap): what a touching contact adds to each of its discs' sums [m].
    static double compaction_measure(const Params& p, double overlap, double r_i, double r_j) {
        const double ds = onset(p, r_i, r_j);
        return overlap < ds ? 0.5 * overlap * overlap / ds : overlap - 0.5 * ds;
    }
    static double stiffness(const Params& p) {
        return double(Inner::stiffness(p.inner)) + 12.0 * p.bulk_stiffness;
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

    /// The bulk part of the normal force [N] (> 0 repulsive): k_b (c_i + c_j) phi'(overlap).
    static double bulk_force(const Params& p, const ContactKinematics& k) {
        if (!(k.overlap > 0.0)) return 0.0;
        const double slope = std::min(1.0, k.overlap / onset(p, k.radius_i, k.radius_j));
        return p.bulk_stiffness * (k.compaction_i + k.compaction_j) * slope;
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
            const double phi = compaction_measure(p, k.overlap, k.radius_i, k.radius_j);
            const auto share = [&](double c, double sum) {
                return sum > 0.0 ? 0.5 * p.bulk_stiffness * c * c * phi / sum : 0.0;
            };
            e += share(k.compaction_i, k.overlap_sum_i) + share(k.compaction_j, k.overlap_sum_j);
        }
        if constexpr (HasStoredEnergy<Inner>) e += Inner::stored_energy(p.inner, s, k);
        return e;
    }
};

} // namespace viscodem
