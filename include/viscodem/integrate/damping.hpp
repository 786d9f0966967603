#pragma once
// Damping policies act on the unbalanced force and torque of each body after the contact pass
// (what one is: integrate/damping_policy.hpp). Viscous contact damping lives in the laws; these
// are the body-level kinds.
#include <cmath>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/integrate/damping_policy.hpp"

namespace viscodem {

/// No body damping: the choice for dynamic-modulus runs.
struct NoDamping {
    static constexpr const char* name = "no damping";
    double apply(Assembly&, double) const { return 0.0; }
};

/// PFC's local (non-viscous) damping: each degree of freedom loses alpha |F| against its velocity,
/// F_k <- F_k - alpha |F_k| sign(v_k). Rate-independent, so it biases a phase angle: use it for
/// packing and consolidation only. Returns the energy it removed this step.
struct LocalDamping {
    static constexpr const char* name = "local damping";
    double alpha = 0.7;

    /// alpha is a parameter, given again when a run is resumed, as the contact laws' are.
    template <class Archive>
    void serialize(Archive&) {}

    void validate() const { require_in_range("local damping coefficient alpha", alpha, 0.0, 1.0); }

    double apply(Assembly& a, double dt) const {
        double removed = 0.0;
        const auto sgn = [](double v) { return (v > 0.0) - (v < 0.0); };
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            if (a.is_kinematic(b)) continue;
            Vec2& f = a.body_force[b];
            const Vec2 v = a.body_velocity[b];
            const double fx = -alpha * std::fabs(f.x) * sgn(v.x);
            const double fy = -alpha * std::fabs(f.y) * sgn(v.y);
            const double tz =
                -alpha * std::fabs(a.body_torque[b]) * sgn(a.body_angular_velocity[b]);
            f.x += fx;
            f.y += fy;
            a.body_torque[b] += tz;
            removed -= (fx * v.x + fy * v.y + tz * a.body_angular_velocity[b]) * dt;
        }
        return removed;
    }
};

static_assert(DampingPolicy<NoDamping>);
static_assert(ValidatedDamping<LocalDamping>);

} // namespace viscodem
