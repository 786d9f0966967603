#pragma once
// Stress-controlled walls (docs/numerics.md, "Servo walls").
//
// A servo wall moves along its inward normal at v = G (sigma_target - sigma_measured) L t with
// PFC's adaptive gain G = alpha / (K_c dt): K_c is the summed stiffness of the wall's contacts in
// the last step, so a wall pressing on springs that did not move would close the fraction alpha
// of its force error in one step. |v| is capped at max_velocity, which also sets the approach
// speed of a wall without contacts (K_c = 0).
//
// A dashpot in parallel with the contact spring (Linear's normal damping) answers a change of
// wall velocity at once with c dv, which over one step is a stiffness c / dt: at beta_n = 0.3 that
// is about 3 k_n, and a gain that ignores it overshoots every step (a limit cycle). Give the
// dashpot of one wall contact as wall_contact_dashpot and the gain becomes
// G = alpha / (K_c dt + N_c c) (N_c the wall's contacts). Series viscosity (Burgers' C_m, C_k)
// adds nothing instantaneous: leave it 0 there and let K_c be the Maxwell spring.
//
// Boxes stay boxes: with keep_box_closed, each step the end points of every box wall are put on
// the lines where its two neighbours will be after the move, so the walls keep meeting at the
// corners, Wall::length() stays the side of the box, and Wall::normal_stress() stays the stress
// on that side. (Walls longer than the box would need the contact length for the stress.)
#include <cmath>
#include <cstddef>
#include <numbers>
#include <utility>
#include <vector>

#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/core/box.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

namespace detail {
inline void validate_servo_gain(double gain_factor, double max_velocity, double dashpot) {
    if (!(gain_factor > 0.0 && gain_factor <= 1.0))
        throw input_error(
            detail::concat("servo gain_factor alpha must be in (0, 1], got ", gain_factor));
    require_positive("servo max_velocity [m/s]", max_velocity);
    require_non_negative("servo wall_contact_dashpot [N s/m]", dashpot);
}

/// Normal velocity [m/s] (positive: towards the sample) that drives `w` to `target` [Pa].
inline double servo_speed(const Wall& w, double target, double gain_factor, double max_velocity,
                          double dashpot, const StepInfo& info) {
    const double force_error =
        (target - w.normal_stress(info.thickness)) * w.length() * info.thickness;
    const double response = w.contact_stiffness * info.dt + w.contact_count * dashpot;
    double v = response > 0.0 ? gain_factor * force_error / response
                              : std::copysign(max_velocity, force_error);
    if (v > max_velocity) v = max_velocity;
    if (v < -max_velocity) v = -max_velocity;
    return v;
}

/// Puts the end points of the box walls where their neighbours will be after this step's move
/// (the engine adds velocity * dt to both end points), keeping each wall's direction.
inline void close_box(std::vector<Wall>& walls, const BoxWalls& box, double dt) {
    const double x_left = walls[box.left].a.x + dt * walls[box.left].velocity.x;
    const double x_right = walls[box.right].a.x + dt * walls[box.right].velocity.x;
    const double y_bottom = walls[box.bottom].a.y + dt * walls[box.bottom].velocity.y;
    const double y_top = walls[box.top].a.y + dt * walls[box.top].velocity.y;
    for (std::size_t w : {box.bottom, box.top}) {
        Wall& h = walls[w];
        const double shift = dt * h.velocity.x;
        Vec2& lo = h.a.x < h.b.x ? h.a : h.b;
        Vec2& hi = h.a.x < h.b.x ? h.b : h.a;
        lo.x = x_left - shift;
        hi.x = x_right - shift;
    }
    for (std::size_t w : {box.left, box.right}) {
        Wall& v = walls[w];
        const double shift = dt * v.velocity.y;
        Vec2& lo = v.a.y < v.b.y ? v.a : v.b;
        Vec2& hi = v.a.y < v.b.y ? v.b : v.a;
        lo.y = y_bottom - shift;
        hi.y = y_top - shift;
    }
}
} // namespace detail

struct ServoSettings {
    double target_stress = 0.0; ///< sigma_0 [Pa] on every box wall, compression positive, > 0
    double gain_factor = 0.5;   ///< alpha in (0, 1]; PFC uses 0.5 (3.x-4.x) to 0.8 (5+)
    double max_velocity = 0.0;  ///< cap on |v_wall| [m/s], > 0
    /// Normal dashpot c [N s/m] of one wall contact in parallel with its spring (Linear: c_n, or
    /// 2 beta_n sqrt(m k_n) with a typical pebble mass m); 0 for none.
    double wall_contact_dashpot = 0.0;
    BoxWalls box{};
    bool keep_box_closed = true;
};

/// Isotropic servo of the four box walls to one target stress.
class Servo {
public:
    static constexpr const char* name = "servo";
    explicit Servo(ServoSettings s) : s_(s) {
        require_positive("servo target_stress [Pa]", s_.target_stress);
        detail::validate_servo_gain(s_.gain_factor, s_.max_velocity, s_.wall_contact_dashpot);
    }

    void operator()(std::vector<Wall>& walls, const StepInfo& info) {
        if (!checked_) {
            s_.box.validate(walls);
            checked_ = true;
        }
        for (std::size_t w : {s_.box.bottom, s_.box.right, s_.box.top, s_.box.left}) {
            Wall& wall = walls[w];
            wall.velocity = detail::servo_speed(wall, s_.target_stress, s_.gain_factor,
                                                s_.max_velocity, s_.wall_contact_dashpot, info) *
                            wall.normal();
        }
        if (s_.keep_box_closed) detail::close_box(walls, s_.box, info.dt);
    }

    const ServoSettings& settings() const { return s_; }
    void set_target_stress(double target) {
        require_positive("servo target_stress [Pa]", target);
        s_.target_stress = target;
    }

    /// The gain is re-derived every step from what the walls measured (saved with them); the
    /// target is the one setting a run may change on the way.
    template <class Archive>
    void serialize(Archive& ar) {
        ar("target_stress", s_.target_stress);
        if constexpr (Archive::reading)
            require_positive("servo target_stress [Pa]", s_.target_stress);
    }

private:
    ServoSettings s_;
    bool checked_ = false;
};

struct HaversineSettings {
    double seating_stress = 0.0;       ///< sigma_c [Pa] >= 0: the stress between pulses
    double amplitude = 0.0;            ///< sigma_0 [Pa] > 0: peak stress above seating
    double frequency = 0.0;            ///< f [Hz] > 0
    double start_time = 0.0;           ///< t0 [s]: the pulse train starts here (sigma_c before)
    double gain_factor = 0.5;          ///< alpha in (0, 1]
    double max_velocity = 0.0;         ///< cap on |v_wall| [m/s], > 0
    double wall_contact_dashpot = 0.0; ///< as ServoSettings::wall_contact_dashpot [N s/m]
    /// Walls servoed to the haversine target (default: the top platen of add_box_walls); every
    /// other wall is held fixed.
    std::vector<std::size_t> loaded_walls{2};
    BoxWalls box{};
    bool keep_box_closed = true;
};

/// Stress-controlled haversine loading: sigma(t) = sigma_c + sigma_0 (1 - cos 2 pi f (t - t0)) / 2
/// on the loaded walls; the others do not move. A proportional servo lags a moving target by
/// about tau = dt K_c / (alpha K_sample) (K_sample: the sample's own stiffness behind the wall
/// contacts), so keep the load period >> tau; tests/test_servo.cpp tracks within 3.3 % of the
/// amplitude at an estimated f tau ~ 0.01 (20 Hz).
class Haversine {
public:
    static constexpr const char* name = "haversine servo";
    explicit Haversine(HaversineSettings s) : s_(std::move(s)) {
        require_non_negative("haversine seating_stress [Pa]", s_.seating_stress);
        require_positive("haversine amplitude [Pa]", s_.amplitude);
        require_positive("haversine frequency [Hz]", s_.frequency);
        require_finite("haversine start_time [s]", s_.start_time);
        detail::validate_servo_gain(s_.gain_factor, s_.max_velocity, s_.wall_contact_dashpot);
        require(!s_.loaded_walls.empty(), "haversine loaded_walls must name at least one wall");
    }

    /// Target stress at time t [Pa].
    double target(double t) const {
        if (t <= s_.start_time) return s_.seating_stress;
        const double phase = 2.0 * std::numbers::pi * s_.frequency * (t - s_.start_time);
        return s_.seating_stress + 0.5 * s_.amplitude * (1.0 - std::cos(phase));
    }

    void operator()(std::vector<Wall>& walls, const StepInfo& info) {
        if (!checked_) {
            for (std::size_t w : s_.loaded_walls)
                if (w >= walls.size())
                    throw input_error(detail::concat("haversine loaded wall index ", w,
                                                     " is not below the wall count ",
                                                     walls.size()));
            if (s_.keep_box_closed) s_.box.validate(walls);
            checked_ = true;
        }
        for (auto& w : walls) w.velocity = {};
        // The force this step's move produces is measured at the end of the step.
        const double sigma = target(info.time + info.dt);
        for (std::size_t w : s_.loaded_walls) {
            Wall& wall = walls[w];
            wall.velocity = detail::servo_speed(wall, sigma, s_.gain_factor, s_.max_velocity,
                                                s_.wall_contact_dashpot, info) *
                            wall.normal();
        }
        if (s_.keep_box_closed) detail::close_box(walls, s_.box, info.dt);
    }

    const HaversineSettings& settings() const { return s_; }

    /// Nothing changes during a run but the walls, which are saved with the assembly.
    template <class Archive>
    void serialize(Archive&) {}

private:
    HaversineSettings s_;
    bool checked_ = false;
};
static_assert(BoundaryPolicy<Servo> && BoundaryPolicy<Haversine>);

struct ConsolidationCriteria {
    double target_stress = 0.0; ///< [Pa], > 0
    double tolerance = 0.005;   ///< |sigma_wall - target| / target on every box wall
    /// Kinetic energy / elastic energy stored in the contacts (or, for laws that store none, the
    /// wall work) below which the sample counts as settled.
    double kinetic_ratio = 1e-4;
    std::size_t hold_steps = 50; ///< both conditions must hold this many consecutive steps
    BoxWalls box{};
};

/// Stop condition for sim.run_until: every box wall within tolerance of the target and the
/// kinetic energy settled, for hold_steps steps in a row.
class ConsolidationStop {
public:
    explicit ConsolidationStop(ConsolidationCriteria c) : c_(c) {
        require_positive("consolidation target_stress [Pa]", c_.target_stress);
        require_positive("consolidation tolerance", c_.tolerance);
        require_positive("consolidation kinetic_ratio", c_.kinetic_ratio);
    }

    template <class Sim>
    bool operator()(const Sim& sim) {
        held_ = settled(sim) ? held_ + 1 : 0;
        return held_ >= c_.hold_steps;
    }

    /// Both conditions at this instant (the stress test first: it is the cheap one).
    template <class Sim>
    bool settled(const Sim& sim) const {
        const auto& a = sim.assembly();
        const BoxStress s = wall_stresses(a.walls, a.thickness, c_.box);
        for (double v : {s.bottom, s.right, s.top, s.left})
            if (!(std::fabs(v - c_.target_stress) <= c_.tolerance * c_.target_stress)) return false;
        double reference = sim.stored_energy();
        if (!(reference > 0.0)) reference = sim.energy_ledger().wall_work;
        return a.kinetic_energy() <= c_.kinetic_ratio * reference;
    }

    const ConsolidationCriteria& criteria() const { return c_; }

    /// How many steps in a row the criteria have held: a run resumed without it would wait
    /// hold_steps again.
    template <class Archive>
    void serialize(Archive& ar) {
        ar("held_steps", held_);
    }

private:
    ConsolidationCriteria c_;
    std::size_t held_ = 0;
};

} // namespace viscodem
