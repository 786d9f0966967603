#pragma once
// Burgers contact law (PFC "burger"): in each direction a Maxwell unit (spring K_m, dashpot C_m)
// in series with a Kelvin unit (K_k parallel to C_k); a Coulomb slider in series on the shear
// side; tension optional, with a bond that holds across a small gap. PHYSICS.md sections 1-2.
//
// Each direction keeps (force f, Kelvin displacement u_k); the normal input is the change of
// overlap since the committed step (from geometry, so a step in overlap is a step of the Maxwell
// spring), the shear input is tangential velocity x dt. Two updates of the internal ODE:
//   central  the trapezoid rule on the element equations (PFC, FLAC3D "burgers"); second order,
//            A-stable but rings (sign-alternating Kelvin displacement) for dt >> C_k / K_k;
//   exact    the exact solution for a displacement that is linear over the step (matrix
//            exponential of the 2x2 system, whose eigenvalues are the relaxation rates);
//            unconditionally stable, exact for piecewise-linear displacement.
// The energy dissipated in each dashpot and in the slider is returned per step, consistently with
// the update (central: the discrete dashpot work; exact: the integrals of f^2/C over the step).
#include <cmath>
#include <cstdint>
#include <limits>

#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem {

enum class BurgersScheme : std::uint8_t {
    central, ///< trapezoid / central difference (PFC); accurate for dt <~ 0.1 min(C/K)
    exact    ///< exact exponential update for a displacement linear over the step
};

namespace burgers {

/// Internal state of one element: the force it carries and its Kelvin displacement.
struct ElementState {
    double force = 0.0;  ///< f [N]
    double kelvin = 0.0; ///< u_k [m]
};

/// One step of one element.
struct ElementStep {
    ElementState next;
    double maxwell_dissipation = 0.0;  ///< integral of f^2 / C_m over the step [J]
    double kelvin_dissipation = 0.0;   ///< integral of C_k (du_k/dt)^2 over the step [J]
    double dashpot_displacement = 0.0; ///< increment of the Maxwell dashpot u_mC [m]
};

namespace detail {
/// phi1(z) = (e^z - 1) / z, exact at z = 0.
inline double phi1(double z) {
    return z == 0.0 ? 1.0 : std::expm1(z) / z;
}
/// phi2(z) = (e^z - 1 - z) / z^2, by its series where the quotient would cancel.
inline double phi2(double z) {
    if (std::fabs(z) < 0.5) {
        double term = 0.5, sum = 0.5; // z^k / (k + 2)!
        for (int k = 1; k < 18; ++k) {
            term *= z / double(k + 2);
            sum += term;
        }
        return sum;
    }
    return (std::expm1(z) - z) / (z * z);
}
/// psi(a, b) = int_0^1 expm1(a s) expm1(b s) / (a b) ds. The closed form cancels when both
/// arguments are small, so there the double series sum a^(k-1) b^(l-1) / (k! l! (k + l + 1)),
/// truncated at k + l <= 18 (error < 1e-16 for |a|, |b| <= 0.5), is used. The closed form loses
/// about log10(1 / min(|a|, |b|)) digits when only one argument is small: 1e-10 relative at worst
/// for rate ratios up to 1e6.
inline double psi(double a, double b) {
    if (std::fabs(a) <= 0.5 && std::fabs(b) <= 0.5) {
        constexpr int n = 18;
        double inv_fact[n + 1];
        inv_fact[0] = 1.0;
        for (int k = 1; k <= n; ++k) inv_fact[k] = inv_fact[k - 1] / double(k);
        double sum = 0.0, ak = 1.0;
        for (int k = 1; k < n; ++k) {
            double bl = 1.0, inner = 0.0;
            for (int l = 1; k + l <= n; ++l) {
                inner += bl * inv_fact[l] / double(k + l + 1);
                bl *= b;
            }
            sum += ak * inv_fact[k] * inner;
            ak *= a;
        }
        return sum;
    }
    return (phi1(a + b) - phi1(a) - phi1(b) + 1.0) / (a * b);
}
/// int_0^dt (h0 + sum_i h_i y_i(t))^2 dt with y_i(t) = (e^(l_i t) - 1) / l_i, i = 1..m (m <= 2).
inline double integral_of_square(double h0, const double* h, const double* l, int m, double dt) {
    double s = h0 * h0 * dt;
    for (int i = 0; i < m; ++i) {
        s += 2.0 * h0 * h[i] * dt * dt * phi2(l[i] * dt);
        for (int j = 0; j < m; ++j) s += h[i] * h[j] * dt * dt * dt * psi(l[i] * dt, l[j] * dt);
    }
    return s;
}
} // namespace detail

/// Advances one element by a displacement increment du over dt (> 0).
inline ElementStep advance(const BurgersElement& e, BurgersScheme scheme, const ElementState& s,
                           double du, double dt) {
    const double km = e.maxwell_stiffness, cm = e.maxwell_viscosity;
    const double kk = e.kelvin_stiffness, ck = e.kelvin_viscosity;
    ElementStep out;
    if (scheme == BurgersScheme::central) {
        const double a = 1.0 + kk * dt / (2.0 * ck), b = 1.0 - kk * dt / (2.0 * ck);
        const double x = 1.0 / km + dt / (2.0 * cm) + dt / (2.0 * a * ck);
        const double y = 1.0 / km - dt / (2.0 * cm) - dt / (2.0 * a * ck);
        const double f1 = (du + (1.0 - b / a) * s.kelvin + y * s.force) / x;
        const double uk1 = (b * s.kelvin + dt / (2.0 * ck) * (f1 + s.force)) / a;
        const double fbar = 0.5 * (s.force + f1);
        // The discrete work fbar du splits exactly into the change of the spring energies and
        // these two terms: the trapezoid rule conserves a discrete energy balance.
        out.next = {f1, uk1};
        out.maxwell_dissipation = dt * fbar * fbar / cm;
        out.kelvin_dissipation = ck * (uk1 - s.kelvin) * (uk1 - s.kelvin) / dt;
        out.dashpot_displacement = dt * fbar / cm;
        return out;
    }
    // x = (f, u_k), dx/dt = M x + (K_m, 0) v. Eigenvalues -r1, -r2; eigenvectors (w_i, 1) with
    // w_i = K_k + l_i C_k (second row of M). x(t) = x0 + sum_i c_i (w_i, 1) y_i(t), where
    // c are the modal components of dx/dt(0) and y_i(t) = (e^(l_i t) - 1) / l_i: written around
    // x0 rather than the steady flow C_m v, so a large v (a step spread over one dt) does not
    // cancel.
    const auto r = relaxation_rates(e);
    const double l[2] = {-r.r1, -r.r2};
    const double w[2] = {kk + l[0] * ck, kk + l[1] * ck};
    const double v = du / dt;
    const double g0 = s.force - kk * s.kelvin; // Kelvin dashpot force C_k du_k/dt at t = 0
    const double rf = km * (v - s.force / cm - g0 / ck);
    const double ru = g0 / ck;
    double c[2];
    c[0] = (rf - w[1] * ru) / (w[0] - w[1]);
    c[1] = ru - c[0];
    const double y[2] = {dt * detail::phi1(l[0] * dt), dt * detail::phi1(l[1] * dt)};
    const double hf[2] = {c[0] * w[0], c[1] * w[1]};
    const double hg[2] = {c[0] * l[0] * ck, c[1] * l[1] * ck}; // (w_i - K_k) c_i
    out.next.force = s.force + hf[0] * y[0] + hf[1] * y[1];
    out.next.kelvin = s.kelvin + c[0] * y[0] + c[1] * y[1];
    out.maxwell_dissipation = detail::integral_of_square(s.force, hf, l, 2, dt) / cm;
    out.kelvin_dissipation = detail::integral_of_square(g0, hg, l, 2, dt) / ck;
    out.dashpot_displacement =
        (s.force * dt +
         dt * dt * (hf[0] * detail::phi2(l[0] * dt) + hf[1] * detail::phi2(l[1] * dt))) /
        cm;
    return out;
}

/// Advances one element whose force is prescribed to go linearly from s.force to f1 over dt
/// (a slipping shear element, or a force-controlled one); the displacement the element takes is
/// returned through the Maxwell spring, dashpot and Kelvin increments.
struct ForcedStep {
    ElementStep step;
    double displacement = 0.0; ///< du_mK + du_mC + du_k [m]
};
inline ForcedStep advance_with_force(const BurgersElement& e, BurgersScheme scheme,
                                     const ElementState& s, double f1, double dt) {
    const double km = e.maxwell_stiffness, cm = e.maxwell_viscosity;
    const double kk = e.kelvin_stiffness, ck = e.kelvin_viscosity;
    ForcedStep out;
    out.step.next.force = f1;
    const double fbar = 0.5 * (s.force + f1);
    out.step.dashpot_displacement = dt * fbar / cm;
    if (scheme == BurgersScheme::central) {
        const double a = 1.0 + kk * dt / (2.0 * ck), b = 1.0 - kk * dt / (2.0 * ck);
        const double uk1 = (b * s.kelvin + dt / (2.0 * ck) * (f1 + s.force)) / a;
        out.step.next.kelvin = uk1;
        out.step.maxwell_dissipation = dt * fbar * fbar / cm;
        out.step.kelvin_dissipation = ck * (uk1 - s.kelvin) * (uk1 - s.kelvin) / dt;
    } else {
        // C_k u' + K_k u = f0 + q t: u(t) = u0 + y(t) g0 / C_k + t^2 phi2(l t) q / C_k, and the
        // dashpot force g(t) = g0 + (l g0 + q) y(t), l = -K_k / C_k.
        const double lam = -kk / ck, q = (f1 - s.force) / dt;
        const double g0 = s.force - kk * s.kelvin;
        const double yk = dt * detail::phi1(lam * dt);
        out.step.next.kelvin = s.kelvin + yk * g0 / ck + dt * dt * detail::phi2(lam * dt) * q / ck;
        const double h = lam * g0 + q;
        out.step.kelvin_dissipation = detail::integral_of_square(g0, &h, &lam, 1, dt) / ck;
        out.step.maxwell_dissipation =
            dt * (s.force * s.force + s.force * f1 + f1 * f1) / (3.0 * cm);
    }
    out.displacement =
        (f1 - s.force) / km + out.step.dashpot_displacement + (out.step.next.kelvin - s.kelvin);
    return out;
}

/// Elastic energy in the two springs, f^2 / (2 K_m) + K_k u_k^2 / 2 [J].
inline double element_energy(const BurgersElement& e, const ElementState& s) {
    return 0.5 * s.force * s.force / e.maxwell_stiffness +
           0.5 * e.kelvin_stiffness * s.kelvin * s.kelvin;
}

} // namespace burgers

/// Where the energy of one Burgers step went [J]; ContactResponse::dissipated is total().
struct BurgersDissipation {
    double normal_maxwell = 0.0; ///< normal Maxwell dashpot
    double normal_kelvin = 0.0;  ///< normal Kelvin dashpot
    double shear_maxwell = 0.0;  ///< shear Maxwell dashpot
    double shear_kelvin = 0.0;   ///< shear Kelvin dashpot
    double slider = 0.0;         ///< Coulomb slider: mean force x slip
    /// Spring energy let go when the contact cannot hold it: a tension-free contact pulled into
    /// tension (forces and Kelvin displacements reset), or a bond broken by the law itself.
    double released = 0.0;
    double total() const {
        return normal_maxwell + normal_kelvin + shear_maxwell + shear_kelvin + slider + released;
    }
};

struct Burgers {
    struct Params {
        BurgersElement normal; ///< K_mn, C_mn, K_kn, C_kn [N/m, N s/m]
        BurgersElement shear;  ///< K_ms, C_ms, K_ks, C_ks
        /// Coulomb slider coefficient mu [-]: |f_s| <= mu max(f_n, 0). Infinity: no slider.
        double friction = 0.0;
        /// The normal element may carry tension (PFC M_t = 0); false clips f_n at 0 (M_t = 1).
        bool tension = false;
        /// With tension: a bond that holds while the gap is below this [m] (oil-sand bitumen:
        /// 0.1 R, ASSUMED, PHYSICS.md 9). It forms when the surfaces touch, breaks beyond the gap
        /// and forms again only at the next touch. 0: tension only while overlapping.
        double bond_gap = 0.0;
        BurgersScheme scheme = BurgersScheme::central;
    };

    struct State {
        double overlap = 0.0;       ///< overlap at the committed step [m]
        double normal_force = 0.0;  ///< [N], > 0 repulsive
        double normal_kelvin = 0.0; ///< normal Kelvin displacement [m]
        double shear_force = 0.0;   ///< [N], on pebble i along +t
        double shear_kelvin = 0.0;  ///< shear Kelvin displacement [m]
        bool engaged = false;       ///< touching, or bonded across a gap
    };

    struct Step {
        ContactResponse<State> response;
        BurgersDissipation dissipation;
    };

    static void validate(const Params& p) {
        check_element("burgers normal", p.normal);
        check_element("burgers shear", p.shear);
        if (!(p.friction >= 0.0))
            throw input_error(
                detail::concat("burgers friction coefficient mu must be >= 0, got ", p.friction));
        require_non_negative("burgers bond_gap [m]", p.bond_gap);
        if (p.bond_gap > 0.0 && !p.tension)
            throw input_error(detail::concat("burgers bond_gap = ", p.bond_gap,
                                             " m needs tension = true (a bond carries tension)"));
        require(p.scheme == BurgersScheme::central || p.scheme == BurgersScheme::exact,
                "burgers scheme must be central or exact");
    }

    /// The Maxwell spring: the stiffest instantaneous path (the Kelvin dashpot is rigid at high
    /// frequency), for the critical time step and servo gains.
    static double stiffness(const Params& p) {
        return std::fmax(p.normal.maxwell_stiffness, p.shear.maxwell_stiffness);
    }
    static double reach(const Params& p, double, double) { return p.tension ? p.bond_gap : 0.0; }

    static ContactResponse<State> evaluate(const Params& p, const State& s,
                                           const ContactKinematics& k) {
        return step(p, s, k).response;
    }

    /// evaluate() with the energy breakdown.
    static Step step(const Params& p, const State& s, const ContactKinematics& k) {
        Step out;
        auto& r = out.response;
        auto& d = out.dissipation;
        const bool apart = k.overlap <= -p.bond_gap || (!s.engaged && k.overlap < 0.0) ||
                           (!p.tension && k.overlap <= 0.0);
        if (apart) {
            // A bond broken here (rather than dropped by the engine beyond reach) lets its
            // spring energy go; the fresh state cannot re-form until the surfaces touch.
            if (s.engaged && k.dt > 0.0) d.released = stored(p, s);
            r.dissipated = d.total();
            return out;
        }
        // A fresh contact starts from touching: its overlap so far is this step's increment.
        const double previous = s.engaged ? s.overlap : 0.0;
        const double dn = k.overlap - previous;
        if (k.dt == 0.0) {
            // Setup evaluation: the instantaneous (Maxwell spring) response, nothing advances.
            r.normal_force = s.normal_force + p.normal.maxwell_stiffness * dn;
            if (!p.tension && r.normal_force < 0.0) r.normal_force = 0.0;
            const double limit = p.friction * std::fmax(r.normal_force, 0.0);
            r.tangential_force = std::fabs(s.shear_force) > limit
                                     ? std::copysign(limit, s.shear_force)
                                     : s.shear_force;
            r.state = s;
            return out;
        }
        const double ds = k.tangential_velocity * k.dt;
        const burgers::ElementState n0{s.normal_force, s.normal_kelvin};
        const burgers::ElementState s0{s.shear_force, s.shear_kelvin};
        burgers::ElementStep n = burgers::advance(p.normal, p.scheme, n0, dn, k.dt);
        burgers::ElementStep t = burgers::advance(p.shear, p.scheme, s0, ds, k.dt);
        d.normal_maxwell = n.maxwell_dissipation;
        d.normal_kelvin = n.kelvin_dissipation;
        d.shear_maxwell = t.maxwell_dissipation;
        d.shear_kelvin = t.kelvin_dissipation;
        if (!p.tension && n.next.force < 0.0) {
            // Pulled into tension: the contact lets go of both directions (PFC M_t = 1); the
            // springs' energy is released and the overlap now is the new reference.
            d.released = burgers::element_energy(p.normal, n.next) +
                         burgers::element_energy(p.shear, t.next);
            n.next = {};
            t.next = {};
        } else {
            const double limit = p.friction * std::fmax(n.next.force, 0.0);
            if (std::fabs(t.next.force) > limit) {
                // Slip: the springs and dashpots carry the capped force, the rest of this
                // step's shear displacement goes to the slider (PHYSICS.md 2.2).
                const double f1 = std::copysign(limit, t.next.force);
                const auto forced = burgers::advance_with_force(p.shear, p.scheme, s0, f1, k.dt);
                t = forced.step;
                d.shear_maxwell = t.maxwell_dissipation;
                d.shear_kelvin = t.kelvin_dissipation;
                d.slider = 0.5 * (s0.force + f1) * (ds - forced.displacement);
            }
        }
        r.normal_force = n.next.force;
        r.tangential_force = t.next.force;
        r.state = {k.overlap, n.next.force, n.next.kelvin, t.next.force, t.next.kelvin, true};
        r.dissipated = d.total();
        return out;
    }

    /// Spring energy of the committed state [J].
    static double stored_energy(const Params& p, const State& s, const ContactKinematics&) {
        return stored(p, s);
    }

private:
    static double stored(const Params& p, const State& s) {
        return burgers::element_energy(p.normal, {s.normal_force, s.normal_kelvin}) +
               burgers::element_energy(p.shear, {s.shear_force, s.shear_kelvin});
    }
    static void check_element(const char* which, const BurgersElement& e) {
        require_positive(detail::concat(which, " maxwell_stiffness [N/m]"), e.maxwell_stiffness);
        require_positive(detail::concat(which, " maxwell_viscosity [N s/m]"), e.maxwell_viscosity);
        require_positive(detail::concat(which, " kelvin_stiffness [N/m]"), e.kelvin_stiffness);
        require_positive(detail::concat(which, " kelvin_viscosity [N s/m]"), e.kelvin_viscosity);
    }
};

static_assert(check_contact_law<Burgers>());

} // namespace viscodem
