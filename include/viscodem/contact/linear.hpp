#pragma once
// Linear spring-dashpot with Coulomb friction and incremental tangential history (Cundall &
// Strack; PFC "linear", LAMMPS gran/hooke/history, Yade ViscElPhys): the quartz-quartz and
// wall law of the oil-sand model.
#include <cmath>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

struct Linear {
    struct Params {
        double normal_stiffness = 0.0;     ///< k_n [N/m]
        double tangential_stiffness = 0.0; ///< k_t [N/m]; 0: no tangential spring
        double friction = 0.0;             ///< Coulomb coefficient mu [-]
        // Normal dashpot: give at most one of the three (c_n = c, 2 beta sqrt(m* k_n), m* gamma).
        double normal_damping = 0.0;       ///< c_n [N s/m]
        double normal_damping_ratio = 0.0; ///< beta_n in [0, 1) [-]
        double normal_damping_rate = 0.0;  ///< gamma_n [1/s] (LAMMPS convention, c_n = m* gamma_n)
        // Tangential dashpot while sticking, likewise.
        double tangential_damping = 0.0;       ///< c_t [N s/m]
        double tangential_damping_ratio = 0.0; ///< beta_t in [0, 1) [-]
        double tangential_damping_rate = 0.0;  ///< gamma_t [1/s]
        bool no_tension = true;                ///< clip the total normal force at 0 (no attraction)
        /// Friction limit against the total normal force including its dashpot (LAMMPS), or
        /// against the spring force only.
        bool friction_on_total_normal_force = true;
    };

    struct State {
        double tangential_spring_force = 0.0; ///< [N], along +t on pebble i

        template <class Archive>
        void serialize(Archive& ar) {
            ar("tangential_spring_force", tangential_spring_force);
        }
    };

    static void validate(const Params& p) {
        require_positive("linear normal_stiffness [N/m]", p.normal_stiffness);
        require_non_negative("linear tangential_stiffness [N/m]", p.tangential_stiffness);
        require_non_negative("linear friction coefficient mu", p.friction);
        require_non_negative("linear normal_damping [N s/m]", p.normal_damping);
        require_in_range("linear normal_damping_ratio", p.normal_damping_ratio, 0.0, 1.0);
        require_non_negative("linear normal_damping_rate [1/s]", p.normal_damping_rate);
        require_non_negative("linear tangential_damping [N s/m]", p.tangential_damping);
        require_in_range("linear tangential_damping_ratio", p.tangential_damping_ratio, 0.0, 1.0);
        require_non_negative("linear tangential_damping_rate [1/s]", p.tangential_damping_rate);
        require(count_set(p.normal_damping, p.normal_damping_ratio, p.normal_damping_rate) <= 1,
                "linear: give only one of normal_damping, normal_damping_ratio, "
                "normal_damping_rate");
        require(count_set(p.tangential_damping, p.tangential_damping_ratio,
                          p.tangential_damping_rate) <= 1,
                "linear: give only one of tangential_damping, tangential_damping_ratio, "
                "tangential_damping_rate");
    }

    static double stiffness(const Params& p) {
        return p.normal_stiffness > p.tangential_stiffness ? p.normal_stiffness
                                                           : p.tangential_stiffness;
    }
    static double reach(const Params&, double, double) { return 0.0; }

    /// Damping ratio of the normal path at effective mass m (the critical time step uses it).
    static double damping_ratio(const Params& p, double m) {
        const double c = dashpot(p.normal_damping, p.normal_damping_ratio, p.normal_damping_rate,
                                 p.normal_stiffness, m);
        return c / (2.0 * std::sqrt(m * p.normal_stiffness));
    }

    static double dashpot(double c, double ratio, double rate, double k, double m) {
        return ratio != 0.0 ? 2.0 * ratio * std::sqrt(m * k) : c + rate * m;
    }

    VISCODEM_ALWAYS_INLINE static ContactResponse<State> evaluate(const Params& p, const State& s,
                                                                  const ContactKinematics& k) {
        ContactResponse<State> r;
        if (k.overlap <= 0.0) return r; // apart: fresh state, no force
        const double m = k.effective_mass;
        const double cn = dashpot(p.normal_damping, p.normal_damping_ratio, p.normal_damping_rate,
                                  p.normal_stiffness, m);
        const double ct = dashpot(p.tangential_damping, p.tangential_damping_ratio,
                                  p.tangential_damping_rate, p.tangential_stiffness, m);
        const double spring_n = p.normal_stiffness * k.overlap;
        double fn = spring_n + cn * k.overlap_rate;
        if (p.no_tension && fn < 0.0) fn = 0.0;
        // Dashpot power: only the part actually transmitted (after the clip) dissipates.
        r.dissipated = (fn - spring_n) * k.overlap_rate * k.dt;

        const double spring_t =
            s.tangential_spring_force + p.tangential_stiffness * k.tangential_velocity * k.dt;
        double ft = spring_t + ct * k.tangential_velocity;
        const double limit =
            p.friction * std::fabs(p.friction_on_total_normal_force ? fn : spring_n);
        if (std::fabs(ft) > limit) {
            // Slip: spring + dashpot carry exactly the limit (LAMMPS); the rest of this step's
            // tangential motion is slider displacement, in the direction of the force.
            ft = std::copysign(limit, ft);
            const double damping_part = ct * k.tangential_velocity;
            r.state.tangential_spring_force = ft - damping_part;
            // The slider is in series with the spring, so it carries the spring's force, not the
            // limit: booked with ft, the dashpot's share ct v of it counted twice (a sliding
            // block dissipated more than gravity put in).
            if (p.tangential_stiffness > 0.0)
                r.dissipated += r.state.tangential_spring_force *
                                (spring_t - r.state.tangential_spring_force) /
                                p.tangential_stiffness;
            r.dissipated += damping_part * k.tangential_velocity * k.dt;
        } else {
            r.state.tangential_spring_force = spring_t;
            r.dissipated += ct * k.tangential_velocity * k.tangential_velocity * k.dt;
        }
        r.normal_force = fn;
        r.tangential_force = ft;
        return r;
    }

    /// evaluate() for the vectorized lone-disc loop (concepts.hpp): every branch above is a
    /// select there.
    VISCODEM_ALWAYS_INLINE static LaneResponse evaluate_lane(const Params& p, const State& s,
                                                             const ContactKinematics& k, bool keep,
                                                             State& next) {
        const ContactResponse<State> r = evaluate(p, s, k);
        next.tangential_spring_force = keep ? r.state.tangential_spring_force : 0.0;
        return {keep ? r.normal_force : 0.0, keep ? r.tangential_force : 0.0,
                keep ? r.dissipated : 0.0};
    }

    static double stored_energy(const Params& p, const State& s, const ContactKinematics& k) {
        if (k.overlap <= 0.0) return 0.0;
        double e = 0.5 * p.normal_stiffness * k.overlap * k.overlap;
        if (p.tangential_stiffness > 0.0)
            e += 0.5 * s.tangential_spring_force * s.tangential_spring_force /
                 p.tangential_stiffness;
        return e;
    }

private:
    static int count_set(double a, double b, double c) {
        return (a != 0.0) + (b != 0.0) + (c != 0.0);
    }
};

static_assert(check_contact_law<Linear>());

} // namespace viscodem
