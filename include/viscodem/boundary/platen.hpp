#pragma once
// Stress-controlled walls with mass ("platens"), the dynamic alternative to the servo of
// servo.hpp (docs/numerics.md).
//
// Each controlled wall is a rigid platen of mass m_p that moves along its normal n (n points into
// the sample). Its normal velocity v (positive: towards the sample) follows Newton's law
//   m_p dv/dt = sigma(t) L t - F_p,      F_p = -force . n = normal_stress(t) L t,
// the applied load sigma(t) L t (compression positive) against what the particles push back
// with (Wall::force from the last evaluation). Leapfrog, like the bodies: the force measured at
// x_n (and sigma(t_n)) kicks v_{n-1/2} to v_{n+1/2}, with which the engine then moves the wall;
// the wall's velocity is the platen's state, so a saved and restored run continues it.
//
// Why a platen instead of the servo: the servo moves a wall by alpha dF / K_c per step, K_c the
// wall contacts' stiffness. Behind stiff wall contacts (quartz, 4e9 N/m) a soft sample (bitumen,
// ~1e6 N/m) needs dF / K_sample, so the servo takes ~ K_c / (alpha K_sample) steps. A platen on
// the sample is a mass on a spring: period 2 pi sqrt(m_p / K_sample), which for the automatic
// mass below is 2 pi sqrt(K_c / K_sample) steps, the square root of the servo's count.
//
// Damping: optional PFC local damping on the platen's own motion, F <- F - alpha |F| sign(v)
// (alpha in [0, 1)): for consolidation; use alpha = 0 for a cyclic test (it is rate-independent
// and biases the phase angle).
//
// Mass (PlatenSettings::mass = 0: automatic): an explicit platen on contacts of summed stiffness
// K_c is stable on its own for dt < 2 sqrt(m_p / K_c), i.e. m_p > dt^2 K_c / 4 (the pebbles it
// pushes lower that limit); a contact dashpot c in parallel adds the explicit-damping limit
// c dt / m_p < 2 per contact. The automatic mass takes a wide margin on both,
// m_p = 4 dt N (k dt + c) (N = max(contacts now, min_contacts), k = contact_stiffness,
// c = contact_dashpot, and at least 4 dt^2 K_c with the measured K_c). A fixed mass below the
// limit stops the run (run_stopped_error) at the step its contacts' stiffness crosses it.
// It only grows, keeping the momentum (so a jump never adds energy). With the engine's step
// dt = s sqrt(m / k) (s the safety factor, m a pebble mass, k the wall contact stiffness) this
// is m_p = 4 s^2 N_c m: at s = 0.3 about a third of the mass of the row of N_c pebbles that
// touch the wall, small against the sample. For a cyclic test give a fixed mass (the inertia
// shows in the response: keep f << sqrt(K_sample / m_p) / 2 pi).
//
// Boxes stay boxes exactly as with Servo (detail::close_box): end points follow the neighbours.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <numbers>
#include <utility>
#include <vector>

#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/core/box.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

struct PlatenSettings {
    double mass = 0.0;    ///< m_p per controlled wall [kg] >= 0; 0: automatic (see header)
    double damping = 0.0; ///< local damping alpha of the platen motion, in [0, 1)
    /// k of one wall contact [N/m] the automatic mass is sized with; > 0 when mass = 0.
    double contact_stiffness = 0.0;
    /// c of the stiffest wall-contact dashpot [N s/m] (Linear: 2 beta_n sqrt(m k), m the
    /// heaviest pebble, scaled masses included); 0: none. The dashpot acts on the platen
    /// explicitly: c dt / m_p per contact must stay small, as k dt^2 / m_p does.
    double contact_dashpot = 0.0;
    /// The automatic mass counts at least this many contacts (a wall that meets a row of
    /// pebbles at once needs the mass before it has seen them).
    std::size_t min_contacts = 1;
    /// Cap on the platen's |v| [m/s]; 0: none. A light platen falls freely across a gap and
    /// hits the first pebbles at sqrt(2 sigma L t g / m_p); the cap bounds the impact force
    /// (about v sqrt(k m) per contact) for consolidation. Leave 0 for a cyclic test.
    double max_velocity = 0.0;
    /// The walls that are platens; every other wall is held fixed.
    std::vector<std::size_t> walls{0, 1, 2, 3};
    BoxWalls box{};
    bool keep_box_closed = true;

    void validate() const {
        require_non_negative("platen mass [kg]", mass);
        if (!(damping >= 0.0 && damping < 1.0))
            throw input_error(
                detail::concat("platen damping alpha must be in [0, 1), got ", damping));
        require_non_negative("platen contact_stiffness [N/m]", contact_stiffness);
        require_non_negative("platen max_velocity [m/s]", max_velocity);
        require_non_negative("platen contact_dashpot [N s/m]", contact_dashpot);
        if (mass == 0.0 && !(contact_stiffness > 0.0))
            throw input_error(detail::concat(
                "platen contact_stiffness [N/m] must be > 0 for the automatic mass (mass = 0), "
                "got ",
                contact_stiffness));
        require(!walls.empty(), "platen walls must name at least one wall");
    }
};

/// sigma(t) = sigma_c + sigma_0 (1 - cos 2 pi f (t - t0)) / 2 for t > t0, sigma_c before.
struct HaversineStress {
    double seating_stress = 0.0; ///< sigma_c [Pa] >= 0
    double amplitude = 0.0;      ///< sigma_0 [Pa] > 0
    double frequency = 0.0;      ///< f [Hz] > 0
    double start_time = 0.0;     ///< t0 [s]

    void validate() const {
        require_non_negative("haversine seating_stress [Pa]", seating_stress);
        require_positive("haversine amplitude [Pa]", amplitude);
        require_positive("haversine frequency [Hz]", frequency);
        require_finite("haversine start_time [s]", start_time);
    }
    double operator()(double t) const {
        if (t <= start_time) return seating_stress;
        const double phase = 2.0 * std::numbers::pi * frequency * (t - start_time);
        return seating_stress + 0.5 * amplitude * (1.0 - std::cos(phase));
    }
};

/// Boundary control: the walls of PlatenSettings::walls are platens loaded by sigma(t) [Pa].
class StressPlatens {
public:
    static constexpr const char* name = "stress platens";
    /// Each platen's velocity is its own leapfrog state, kicked once per step from the force of
    /// the last committed evaluation (SelfIntegratingBoundary): refused with Odeint.
    static constexpr bool integrates_own_motion = true;
    using StressHistory = std::function<double(double)>;

    StressPlatens(StressHistory stress, PlatenSettings s)
        : stress_(std::move(stress)), s_(std::move(s)) {
        s_.validate();
        require(bool(stress_), "platen stress history must be callable");
    }
    /// One history per controlled wall, in the order of PlatenSettings::walls (a triaxial test:
    /// the axial platen cycles while the side platens hold the confining stress).
    StressPlatens(std::vector<StressHistory> per_wall, PlatenSettings s)
        : per_wall_(std::move(per_wall)), s_(std::move(s)) {
        s_.validate();
        require(per_wall_.size() == s_.walls.size(),
                detail::concat("platen stress histories: ", per_wall_.size(), " given for ",
                               s_.walls.size(), " controlled walls"));
        for (const auto& h : per_wall_) require(bool(h), "platen stress history must be callable");
        stress_ = per_wall_.front();
    }
    /// Constant stress [Pa] > 0.
    StressPlatens(double stress, PlatenSettings s)
        : StressPlatens(constant(stress), std::move(s)) {}

    void operator()(std::vector<Wall>& walls, const StepInfo& info) {
        if (!checked_) check(walls, info);
        const bool fresh = !started_;
        started_ = true;
        const double common = per_wall_.empty() ? stress_(info.time) : 0.0;
        for (std::size_t k = 0; k < walls.size(); ++k)
            if (!controlled_[k]) walls[k].velocity = {};
        for (std::size_t k = 0; k < s_.walls.size(); ++k) {
            const double sigma = per_wall_.empty() ? common : per_wall_[k](info.time);
            require_finite("platen target stress [Pa]", sigma);
            Wall& w = walls[s_.walls[k]];
            const Vec2 n = w.normal();
            double v = dot(w.velocity, n);
            if (s_.mass == 0.0) {
                const double nc = double(std::max<std::size_t>(s_.min_contacts, w.contact_count));
                const double m =
                    4.0 * info.dt *
                    std::max(nc * (info.dt * s_.contact_stiffness + s_.contact_dashpot),
                             info.dt * w.contact_stiffness);
                if (m > mass_[k]) {
                    v *= mass_[k] / m; // momentum kept
                    mass_[k] = m;
                }
            }
            // A platen above its own critical step rings up without bound within a few steps.
            const double dt2_k = info.dt * info.dt * w.contact_stiffness;
            if (dt2_k > 0.0 && !(dt2_k < 4.0 * mass_[k]))
                throw run_stopped_error(
                    info.step, info.time, detail::concat("platen on wall ", s_.walls[k]),
                    "dt^2 K_c / m_p", dt2_k / mass_[k],
                    detail::concat(
                        "the platen of ", mass_[k], " kg on contacts of ", w.contact_stiffness,
                        " N/m is above its critical step 2 "
                        "sqrt(m_p / K_c) = ",
                        2.0 * std::sqrt(mass_[k] / w.contact_stiffness), " s (dt = ", info.dt,
                        " s): give a heavier platen, 0 for the automatic "
                        "mass, or a smaller time step"));
            // Kick with the force at the walls' position now. A platen's first step comes before
            // the engine's first force evaluation: a wall that carries no force yet would get the
            // whole load unopposed (a jump of dt^2 sigma L t / m_p, a quarter of the final
            // overlap with the automatic mass), so its first kick waits, as the bodies' first
            // drift does. Walls handed over with their forces (a saved sample) kick at once.
            if (fresh && w.force == Vec2{}) {
                w.velocity = v * n;
                continue;
            }
            double f = sigma * w.length() * info.thickness + dot(w.force, n);
            if (s_.damping > 0.0 && v != 0.0) f -= s_.damping * std::fabs(f) * (v > 0.0 ? 1 : -1);
            v += info.dt * f / mass_[k];
            if (s_.max_velocity > 0.0) v = std::clamp(v, -s_.max_velocity, s_.max_velocity);
            w.velocity = v * n;
        }
        if (s_.keep_box_closed) detail::close_box(walls, s_.box, info.dt);
    }

    /// The platen mass of controlled wall s_.walls[k] now [kg] (0 before the first step in the
    /// automatic mode).
    double mass(std::size_t k) const { return mass_.empty() ? s_.mass : mass_.at(k); }
    /// Target stress at time t [Pa] (of the first controlled wall).
    double stress(double t) const { return stress_(t); }
    const PlatenSettings& settings() const { return s_; }
    void set_stress(StressHistory stress) {
        require(bool(stress), "platen stress history must be callable");
        stress_ = std::move(stress);
        per_wall_.clear();
    }
    void set_stress(double stress) {
        stress_ = constant(stress);
        per_wall_.clear();
    }

    /// The automatic masses grow with the contacts a platen meets: a resumed run that started
    /// them again at 0 would scale the platens' momentum to nothing at its first step. The
    /// velocities are the walls' (saved with the assembly); the stress histories are given
    /// again, as parameters are.
    template <class Archive>
    void serialize(Archive& ar) {
        ar("mass", mass_);
        if constexpr (Archive::reading) {
            if (!mass_.empty() && mass_.size() != s_.walls.size())
                throw input_error(detail::concat("platen state holds ", mass_.size(),
                                                 " masses for ", s_.walls.size(),
                                                 " controlled walls"));
            for (double m : mass_)
                if (!(std::isfinite(m) && m >= 0.0))
                    throw input_error(detail::concat("platen state holds a mass of ", m, " kg"));
            checked_ = false; // the walls are checked again at the next step; the masses stay
            started_ = true;  // and the walls carry their forces
        }
    }

private:
    static StressHistory constant(double stress) {
        require_positive("platen stress [Pa]", stress);
        return [stress](double) { return stress; };
    }

    void check(const std::vector<Wall>& walls, const StepInfo& info) {
        controlled_.assign(walls.size(), false);
        for (std::size_t w : s_.walls) {
            if (w >= walls.size())
                throw input_error(detail::concat("platen wall index ", w,
                                                 " is not below the wall count ", walls.size()));
            if (controlled_[w])
                throw input_error(detail::concat("platen wall ", w, " is listed twice"));
            controlled_[w] = true;
        }
        if (s_.keep_box_closed) s_.box.validate(walls);
        require_positive("time_step [s]", info.dt);
        if (mass_.empty()) mass_.assign(s_.walls.size(), s_.mass); // a resumed run keeps its own
        checked_ = true;
    }

    StressHistory stress_;
    std::vector<StressHistory> per_wall_; ///< empty: stress_ for every controlled wall
    PlatenSettings s_;
    std::vector<double> mass_;
    std::vector<bool> controlled_;
    bool checked_ = false;
    bool started_ = false; ///< a step was taken (or the state restored)
};

static_assert(SelfIntegratingBoundary<StressPlatens>);

/// Isotropic consolidation: the four box walls of s.box as platens under one constant stress.
inline StressPlatens isotropic_platens(double stress, PlatenSettings s) {
    s.walls = {s.box.bottom, s.box.right, s.box.top, s.box.left};
    return StressPlatens(stress, std::move(s));
}

/// A biaxial (2D triaxial) test: the top platen (s.box.top) under the haversine, the side
/// platens (s.box.left, s.box.right) held at the confining stress [Pa], the bottom fixed.
inline StressPlatens triaxial_platens(const HaversineStress& h, double confining,
                                      PlatenSettings s) {
    h.validate();
    require_positive("triaxial confining stress [Pa]", confining);
    s.walls = {s.box.top, s.box.left, s.box.right};
    const StressPlatens::StressHistory side = [confining](double) { return confining; };
    return StressPlatens(std::vector<StressPlatens::StressHistory>{h, side, side}, std::move(s));
}

/// Haversine loading of the top platen (s.box.top); every other wall fixed. Give s.damping = 0
/// (the default) for a cyclic test: it wants the undamped response.
inline StressPlatens haversine_platens(const HaversineStress& h, PlatenSettings s) {
    h.validate();
    s.walls = {s.box.top};
    return StressPlatens(StressPlatens::StressHistory(h), std::move(s));
}

} // namespace viscodem
