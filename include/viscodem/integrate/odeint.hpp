#pragma once
// Boost.odeint as the integrator policy: any explicit first-order stepper (runge_kutta4,
// runge_kutta_dopri5 used with do_step, euler, ...) advances the state of all bodies,
// y = [x, y, angle, vx, vy, omega] per body.
//
// Why and when it is slower: every stage calls the full force routine (RK4: four contact passes
// per step, against one for Leapfrog), and the stage evaluations must not advance contact
// history, so after the step one more pass commits the history at the new state. Histories are
// advanced by tangential velocity x dt at that pass: the contact history stays first order in
// time whatever the stepper, so high order pays off only for smooth, history-free forces
// (normal springs, dashpots, gravity). For DEM production runs use Leapfrog; use this to check
// time-step convergence or for smooth bonded problems.
#include <vector>

#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include "viscodem/core/assembly.hpp"
#include "viscodem/integrate/integrator_policy.hpp"

namespace viscodem {

template <class Stepper = boost::numeric::odeint::runge_kutta4<std::vector<double>>>
struct Odeint {
    static constexpr const char* name = "Boost.odeint";
    /// The stages evaluate forces at trial states and the stepper writes the bodies back from its
    /// own copy (MultiStageIntegrator): no stress platens, no mass rescaling.
    static constexpr bool multi_stage = true;
    Stepper stepper{};

    /// Nothing carries over between steps for steppers without memory (runge_kutta4, euler: the
    /// default), so a resumed run continues bit for bit. A first-same-as-last stepper (dopri5
    /// through do_step) keeps the last derivative inside; after a resume it evaluates it afresh
    /// at the committed contact states, which differs by the contact history's first-order
    /// advance, not a bit-identical continuation.
    template <class Archive>
    void serialize(Archive&) {}

    template <class Engine>
    void step(Engine& e, double dt) {
        Assembly& a = e.assembly();
        pack(a, y_);
        const auto system = [&](const std::vector<double>& y, std::vector<double>& dydt, double t) {
            unpack(y, a);
            e.compute_forces(false, t); // t runs from 0 at the start of the step
            dydt.resize(y.size());
            for (std::size_t b = 0; b < a.body_count(); ++b) {
                const double* s = &y[6 * b];
                double* d = &dydt[6 * b];
                d[0] = s[3];
                d[1] = s[4];
                d[2] = s[5];
                d[3] = a.body_force[b].x * a.body_inv_mass[b];
                d[4] = a.body_force[b].y * a.body_inv_mass[b];
                d[5] = a.body_torque[b] * a.body_inv_inertia[b];
            }
        };
        stepper.do_step(system, y_, 0.0, dt);
        unpack(y_, a);
        e.compute_forces(true, dt);
    }

private:
    static void pack(const Assembly& a, std::vector<double>& y) {
        y.resize(6 * a.body_count());
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            double* s = &y[6 * b];
            s[0] = a.body_position[b].x;
            s[1] = a.body_position[b].y;
            s[2] = a.body_angle[b];
            s[3] = a.body_velocity[b].x;
            s[4] = a.body_velocity[b].y;
            s[5] = a.body_angular_velocity[b];
        }
    }
    static void unpack(const std::vector<double>& y, Assembly& a) {
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            const double* s = &y[6 * b];
            a.body_position[b] = {s[0], s[1]};
            a.body_angle[b] = s[2];
            a.body_velocity[b] = {s[3], s[4]};
            a.body_angular_velocity[b] = s[5];
        }
    }
    std::vector<double> y_;
};

} // namespace viscodem
