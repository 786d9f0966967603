#pragma once
// AutoTimeStep: the time step kept at a fraction of the critical one (Settings::auto_time_step).
//
// A fixed step chosen at the start of a run drifts against dt_crit as the contact network
// changes: in a pour, where each disc gathers neighbours, dt/dt_crit rose from 0.32 to 0.83. With
// an AutoTimeStep the Simulation sets dt = fraction x dt_crit (and below fraction x the step limit
// of every law in use that has one, capped by max_step) when it is built, at every neighbour
// rebuild, at the start of every run and after scale_body_masses(); dt_crit depends only on the
// candidate contacts and the masses, which change only there. The step in which a rebuild happens
// ends with the old dt; the new one holds from the next step. Leapfrog's half-step velocities are
// re-centred on the new step (Simulation::adopt_time_step), which keeps the scheme second order.
#include <cmath>

#include "viscodem/core/error.hpp"

namespace viscodem {

struct AutoTimeStep {
    /// dt / dt_crit kept, in (0, 1]. The engine's dt_crit is half the explicit limit of an
    /// undamped spring (Simulation::critical_time_step), so 1 is stable but rings; 0.1-0.3 is
    /// the usual choice.
    double fraction = 0.3;
    /// Largest step [s]; 0: no cap. Needed where no body has a finite critical step (all
    /// kinematic, or no law with a stiffness).
    double max_step = 0.0;
    /// Smallest step [s] a run may take; 0: no floor. A rebuild that would set dt below it stops
    /// the run (instability_error): a contact far stiffer than expected, or bodies far lighter,
    /// would otherwise slow the run to a crawl without a word.
    double min_step = 0.0;

    bool operator==(const AutoTimeStep&) const = default;

    void validate() const {
        if (!(fraction > 0.0 && fraction <= 1.0))
            throw input_error(detail::concat("auto_time_step.fraction (dt / dt_crit) must be in "
                                             "(0, 1], got ",
                                             fraction));
        if (!(std::isfinite(max_step) && max_step >= 0.0))
            throw input_error(detail::concat(
                "auto_time_step.max_step [s] must be >= 0 and finite (0: no cap), got ", max_step));
        if (!(std::isfinite(min_step) && min_step >= 0.0))
            throw input_error(detail::concat(
                "auto_time_step.min_step [s] must be >= 0 and finite (0: no floor), got ",
                min_step));
        if (max_step > 0.0 && min_step > max_step)
            throw input_error(detail::concat("auto_time_step.min_step = ", min_step,
                                             " s is above max_step = ", max_step, " s"));
    }

    /// The step for a critical step dt_crit and the smallest law step limit `law_limit` [s]
    /// (either may be infinite); 0 where neither is finite and there is no cap.
    double step(double dt_crit, double law_limit) const {
        double dt = fraction * std::fmin(dt_crit, law_limit);
        if (max_step > 0.0) dt = std::fmin(dt, max_step);
        return std::isfinite(dt) ? dt : 0.0;
    }
};

} // namespace viscodem
