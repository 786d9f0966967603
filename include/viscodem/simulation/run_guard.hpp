#pragma once
// RunGuard: the checks that stop a run that went wrong, with one sentence that names the step,
// the time, the body or contact, the quantity and its value (run_stopped_error, core/error.hpp).
// Simulation::step() calls after_step(); every RunGuardSettings::interval steps it checks, in
// this order:
//   finite     every contact's state (laws whose State lists its fields), the load on every body
//              and, where one is not finite, the contact forces on that body; then every body's
//              pose and velocity and every wall;
//   time step  where a body mass or a law parameter changed since the last check other than by
//              the engine's own mass rescaling (which checks itself at neighbour rebuilds): dt
//              against every body's critical step and every law's own step limit. An automatic
//              time step (Settings::auto_time_step) changes only at the end of a step, after
//              these checks, so the work booked for a step is always that of the dt it took;
//   domain     every body within the bounds: periodic directions (their box widened by its own
//              size: bodies are wrapped only at rebuilds), open directions whose Domain bounds are
//              set, and the bounding box of walls that close on themselves around most bodies;
//   energy     where every law in use keeps its energy (keeps_energy_books): the kinetic and
//              stored energy against what came in since the books were opened,
//                E - E0 <= W_walls + W_gravity + W_kinematic - R (+ what laws book as put in),
//              (R removed by mass rescaling; dissipation is not credited, see check_energy); the
//              run stops when the left side exceeds the right by more than energy_tolerance
//              times the energy turnover E0 + W_walls + W_gravity + W_kinematic + |R|, each
//              work summed as |work| check by check (a fall and the climb back both count).
// The books are opened at the end of the first step after construction, the start of a run, a
// restore, a change of masses or walls through the Simulation, or new overlap budgets; and again
// whenever a check finds masses (not rescaled by the engine) or parameters changed. A program
// that changes the state from outside between the steps of a run (velocities, positions, radii)
// calls restart_books(), or its change reads as energy from nowhere.
//
// Cost: a check reads every body, wall and contact state once and, with the energy check,
// evaluates the stored energy once (about a force pass without the law's update); the work of
// kinematic bodies is booked every step, over those bodies only.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "viscodem/contact/concepts.hpp"
#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/phase.hpp"

namespace viscodem {

struct RunGuardSettings {
    /// Steps between two checks; 0: none (the time step is still refused at the start of every
    /// run and at neighbour rebuilds). 1 stops a run at the step a non-finite value appears.
    std::size_t interval = 64;
    /// The energy check trips when kinetic + stored energy exceeds what came in by more than
    /// this fraction of the energy turnover (see the header); infinity: no energy check.
    /// Leapfrog's energy at whole steps swings above the one it conserves by up to
    /// (omega dt)^2 / 4 of a mode's energy: at the engine's critical step a quarter for discs
    /// (their rotation sets it), up to half where translation alone does. 1 leaves a factor 2
    /// above that; an instability grows past any bound.
    double energy_tolerance = 1.0;
    /// A body has left the domain when its centroid lies beyond the bounds by more than its own
    /// extent (its pebbles' farthest point from the centroid) plus this margin [m]; infinity: no
    /// domain check.
    double escape_margin = 0.0;

    void validate() const {
        if (!(energy_tolerance > 0.0))
            throw input_error(detail::concat(
                "run guard energy_tolerance must be > 0 (infinity: no energy check), got ",
                energy_tolerance));
        if (!(escape_margin >= 0.0))
            throw input_error(detail::concat(
                "run guard escape_margin [m] must be >= 0 (infinity: no domain check), got ",
                escape_margin));
    }
};

namespace detail {
/// The name of a type as the compiler spells it (GCC and clang), for diagnostics.
template <class T>
std::string_view type_name() {
    std::string_view f = __PRETTY_FUNCTION__;
    const auto at = f.find("T = ");
    if (at == std::string_view::npos) return "a contact law";
    f.remove_prefix(at + 4);
    return f.substr(0, f.find_first_of(";]"));
}

template <class T>
struct is_field_array : std::false_type {};
template <class T, std::size_t N>
struct is_field_array<std::array<T, N>> : std::true_type {};

/// An archive for the serialize hooks (contact/concepts.hpp) that finds the first field that is
/// not a finite number.
struct FiniteProbe {
    static constexpr bool reading = false;
    bool found = false;
    std::string field;
    double value = 0.0;

    template <class T>
    void operator()(std::string_view name, T& v) {
        if (found) return;
        if constexpr (std::is_floating_point_v<T>) {
            if (!std::isfinite(v)) {
                found = true;
                field = name;
                value = double(v);
            }
        } else if constexpr (std::is_same_v<T, Vec2>) {
            if (!std::isfinite(v.x)) (*this)(concat(name, ".x"), v.x);
            if (!std::isfinite(v.y)) (*this)(concat(name, ".y"), v.y);
        } else if constexpr (is_field_array<T>::value) {
            for (std::size_t k = 0; k < v.size() && !found; ++k)
                (*this)(concat(name, "[", k, "]"), v[k]);
        } else if constexpr (requires(FiniteProbe & p) { v.serialize(p); }) {
            FiniteProbe inner;
            v.serialize(inner);
            if (inner.found) {
                found = true;
                field = concat(name, ".", inner.field);
                value = inner.value;
            }
        }
        // bools, integers and enums are always finite
    }
};

template <class Sim, class F>
void for_each_rule_of(F&& f) {
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (f(std::integral_constant<std::size_t, R>{}), ...);
    }
    (std::make_index_sequence<Sim::rule_count>{});
}

inline std::string phase_text(PhaseId p) {
    if (p == phase::any) return "any";
    const std::string_view n = phase::name(p);
    return n == "phase" ? concat("phase ", int(p)) : std::string(n);
}

template <class Sim>
std::string rule_description(std::size_t rule) {
    std::string out;
    for_each_rule_of<Sim>([&](auto r) {
        constexpr std::size_t R = decltype(r)::value;
        using Rule = std::tuple_element_t<R, typename Sim::rules>;
        if (R == rule)
            out = concat("rule ", R, " (", phase_text(Rule::first), "-", phase_text(Rule::second),
                         ", ", type_name<typename Rule::law>(), ")");
    });
    return out;
}

inline std::string pebble_description(const Assembly& a, std::uint32_t p) {
    return concat("pebble ", p, " (body ", a.pebble_body[p], ", ", phase_text(a.pebble_phase[p]),
                  a.is_kinematic(a.pebble_body[p]) ? ", kinematic" : "", ")");
}

template <class Sim>
std::string contact_description(const Assembly& a, std::size_t rule, std::uint32_t i,
                                std::uint32_t j, bool wall) {
    return concat("contact of ", rule_description<Sim>(rule), " between ", pebble_description(a, i),
                  " and ", wall ? concat("wall ", j) : pebble_description(a, j));
}

inline std::string body_description(const Assembly& a, std::size_t b) {
    return concat("body ", b, a.is_kinematic(b) ? " (kinematic)" : "");
}
} // namespace detail

class RunGuard {
public:
    explicit RunGuard(RunGuardSettings s = {}) : s_(s) { s_.validate(); }
    const RunGuardSettings& settings() const { return s_; }

    /// The energy books open again at the end of the next step: call it after changing the state
    /// from outside the engine within a run.
    void restart_books() { pending_ = true; }

    /// The largest ratio of the energy beyond what came in to the turnover that the energy
    /// checks have found so far (negative: the energy stayed below what came in; -infinity:
    /// none ran), and how many ran: the margin a run kept below energy_tolerance.
    double largest_energy_ratio() const { return largest_ratio_; }
    std::size_t energy_checks() const { return energy_checks_; }

    /// Called by Simulation::step() after every step.
    template <class Sim>
    void after_step(const Sim& sim) {
        if (s_.interval == 0) return;
        if (pending_ || sim.assembly().body_count() != body_count_) {
            open_books(sim);
            if (sim.step_count() % s_.interval == 0) check(sim, false);
            return;
        }
        if (!kinematic_.empty()) book_kinematic_work(sim);
        if (sim.step_count() % s_.interval == 0) check(sim, true);
    }

    /// The smallest own step limit (HasTimeStepLimit) of the laws that a pair of the phases
    /// present can meet [s]; infinity where none has one. The automatic time step keeps below it.
    template <class Sim>
    static double law_step_limit(const Sim& sim) {
        const auto used = rules_in_use(sim);
        double limit = std::numeric_limits<double>::infinity();
        detail::for_each_rule_of<Sim>([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = typename Sim::template law_t<R>;
            if constexpr (HasTimeStepLimit<Law>) {
                if (used[R])
                    limit =
                        std::fmin(limit, Law::time_step_limit(sim.template contacts<R>().params));
            }
        });
        return limit;
    }

    /// Throws when dt exceeds the own step limit (HasTimeStepLimit) of a law that a pair of the
    /// phases present can meet: input_error before a run, run_stopped_error within one.
    template <class Sim>
    void refuse_law_limits(const Sim& sim, bool running) const {
        const auto used = rules_in_use(sim);
        const double dt = sim.time_step();
        detail::for_each_rule_of<Sim>([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = typename Sim::template law_t<R>;
            if constexpr (HasTimeStepLimit<Law>) {
                const double limit = Law::time_step_limit(sim.template contacts<R>().params);
                if (!used[R] || !(dt > limit)) return;
                const std::string why = detail::concat(
                    "the law's own update is stable up to ", limit, " s (dt = ", dt,
                    " s), whatever the masses of the bodies, so also between kinematic bodies: "
                    "reduce the time step or change the law's parameters");
                if (running)
                    stop(sim, detail::rule_description<Sim>(R), "time step / law's step limit",
                         dt / limit, why);
                throw input_error(detail::concat("time_step ", dt, " s is above the step limit of ",
                                                 detail::rule_description<Sim>(R), ": ", why));
            }
        });
    }

private:
    template <class Sim>
    [[noreturn]] static void stop(const Sim& sim, std::string subject, std::string quantity,
                                  double value, std::string_view explanation) {
        throw run_stopped_error(sim.step_count(), sim.time(), std::move(subject),
                                std::move(quantity), value, explanation);
    }

    template <class Sim>
    static std::string time_step_note(const Sim& sim) {
        return detail::concat("dt/dt_crit = ", sim.time_step() / sim.critical_time_step());
    }

    template <class Sim>
    void check(const Sim& sim, bool books_open) {
        check_finite(sim);
        check_time_step(sim);
        check_escape(sim);
        if (books_open && books_) check_energy(sim);
    }

    /// The rules some present pair of phases (pebble-pebble or pebble-wall) dispatches to.
    template <class Sim>
    static std::array<bool, Sim::rule_count> rules_in_use(const Sim& sim) {
        const Assembly& a = sim.assembly();
        std::array<bool, phase::max_phases> pebble{}, wall{};
        for (PhaseId p : a.pebble_phase)
            if (p < phase::max_phases) pebble[p] = true;
        for (const Wall& w : a.walls)
            if (w.phase < phase::max_phases) wall[w.phase] = true;
        std::array<bool, Sim::rule_count> used{};
        for (int x = 0; x < phase::max_phases; ++x)
            for (int y = 0; y < phase::max_phases; ++y) {
                if (!pebble[x] || !(pebble[y] || wall[y])) continue;
                const int r = Sim::law_set::table[x * phase::max_phases + y];
                if (r >= 0) used[std::size_t(r)] = true;
            }
        return used;
    }

    // ---- the energy books ---------------------------------------------------------------------

    template <class Sim>
    void open_books(const Sim& sim) {
        const Assembly& a = sim.assembly();
        pending_ = false;
        body_count_ = a.body_count();
        kinematic_.clear();
        for (std::size_t b = 0; b < a.body_count(); ++b)
            if (a.is_kinematic(b)) kinematic_.push_back(b);
        kinematic_force_.resize(kinematic_.size());
        kinematic_torque_.resize(kinematic_.size());
        for (std::size_t k = 0; k < kinematic_.size(); ++k) {
            kinematic_force_[k] = a.body_force[kinematic_[k]];
            kinematic_torque_[k] = a.body_torque[kinematic_[k]];
        }
        extent_.assign(a.body_count(), 0.0);
        for (std::size_t p = 0; p < a.pebble_count(); ++p) {
            double& e = extent_[a.pebble_body[p]];
            e = std::fmax(e, norm(a.pebble_local[p]) + a.pebble_radius[p]);
        }
        walls_closed_ = walls_close(a);
        const auto used = rules_in_use(sim);
        books_ = std::isfinite(s_.energy_tolerance);
        detail::for_each_rule_of<Sim>([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            if (used[R] && !keeps_energy_books<typename Sim::template law_t<R>>) books_ = false;
        });
        if (!books_) return;
        open_step_ = sim.step_count();
        open_time_ = sim.time();
        energy0_ = kinetic_energy(sim) + sim.stored_energy();
        const auto& l = sim.energy_ledger();
        wall_work0_ = l.wall_work;
        lost0_ = l.contact_dissipation + l.damping_dissipation;
        rescaled0_ = l.mass_rescaling;
        gravity_work_ = kinematic_work_ = 0.0;
        gravity_gross_ = kinematic_gross_ = walls_gross_ = walls_last_ = 0.0;
        if (sim.settings().gravity != Vec2{}) position_ = a.body_position;
    }

    /// Work done by the kinematic bodies on the others over the step just taken: the trapezoid
    /// of the last two committed loads on the velocity that moved them, as the engine books a
    /// wall's work.
    template <class Sim>
    void book_kinematic_work(const Sim& sim) {
        const Assembly& a = sim.assembly();
        const double dt = sim.time_step();
        double w = 0.0;
        for (std::size_t k = 0; k < kinematic_.size(); ++k) {
            const std::size_t b = kinematic_[k];
            const Vec2 f = a.body_force[b];
            const double t = a.body_torque[b];
            w -= (dot(0.5 * (kinematic_force_[k] + f), a.body_velocity[b]) +
                  0.5 * (kinematic_torque_[k] + t) * a.body_angular_velocity[b]) *
                 dt;
            kinematic_force_[k] = f;
            kinematic_torque_[k] = t;
        }
        kinematic_work_ += w;
        kinematic_gross_ += std::fabs(w);
    }

    /// Kinetic energy of the dynamic bodies at the instant of the positions. Leapfrog keeps
    /// v(n + 1/2) beside x(n): v(n) = v(n + 1/2) - a(n) dt / 2 is taken, or a body falling from
    /// rest would show m g^2 dt^2 n / 2 more kinetic energy than the potential it lost.
    template <class Sim>
    static double kinetic_energy(const Sim& sim) {
        using Integrator = std::remove_cvref_t<decltype(sim.integrator())>;
        const Assembly& a = sim.assembly();
        if constexpr (requires { Integrator::velocities_at_half_steps; }) {
            if (Integrator::velocities_at_half_steps) {
                const double h = 0.5 * sim.time_step();
                double e = 0.0;
                for (std::size_t b = 0; b < a.body_count(); ++b) {
                    if (a.is_kinematic(b)) continue;
                    const Vec2 v = a.body_velocity[b] - (h * a.body_inv_mass[b]) * a.body_force[b];
                    const double w =
                        a.body_angular_velocity[b] - h * a.body_inv_inertia[b] * a.body_torque[b];
                    e += 0.5 * a.body_mass[b] * squared_norm(v) + 0.5 * a.body_inertia[b] * w * w;
                }
                return e;
            }
        }
        return a.kinetic_energy();
    }

    template <class Sim>
    void check_energy(const Sim& sim) {
        const Assembly& a = sim.assembly();
        const Vec2 g = sim.settings().gravity;
        if (g != Vec2{}) {
            // Displacements by the minimum image: a periodic wrap is no fall.
            double w = 0.0;
            for (std::size_t b = 0; b < a.body_count(); ++b) {
                if (!a.is_kinematic(b))
                    w += a.body_mass[b] *
                         dot(g, a.domain.minimum_image(a.body_position[b] - position_[b]));
                position_[b] = a.body_position[b];
            }
            gravity_work_ += w;
            gravity_gross_ += std::fabs(w);
        }
        const auto& l = sim.energy_ledger();
        const double kinetic = kinetic_energy(sim), stored = sim.stored_energy();
        const double walls = l.wall_work - wall_work0_;
        walls_gross_ += std::fabs(walls - walls_last_);
        walls_last_ = walls;
        const double lost = l.contact_dissipation + l.damping_dissipation - lost0_;
        const double rescaled = l.mass_rescaling - rescaled0_;
        // Dissipation is not credited: the explicit step lags a dashpot by half a step, so a law
        // books c v^2 dt from the velocity it sees while the bodies, whose velocity may have
        // turned, feel less, or even take energy from it (a packing at rest whose velocities
        // flip every step under local damping booked twice the work its walls did). What laws
        // book as energy they put in (negative dissipation) counts as input.
        const double came_in =
            gravity_work_ + walls + kinematic_work_ - rescaled - std::fmin(lost, 0.0);
        const double excess = kinetic + stored - energy0_ - came_in;
        // The work counted both ways, check by check: a body that falls and climbs back has
        // turned over what it fell, though the net work since the books opened is near 0 then.
        const double turnover = energy0_ + gravity_gross_ + walls_gross_ + kinematic_gross_ +
                                std::fabs(rescaled) + std::fmax(-lost, 0.0);
        ++energy_checks_;
        if (turnover > 0.0) largest_ratio_ = std::fmax(largest_ratio_, excess / turnover);
        if (!(excess > s_.energy_tolerance * turnover)) return;
        stop(
            sim, detail::concat("energy since step ", open_step_, " (t = ", open_time_, " s)"),
            "energy beyond what came in [J]", excess,
            detail::concat("more than energy_tolerance ", s_.energy_tolerance, " of the turnover ",
                           turnover, " J: kinetic ", kinetic, " J + stored ", stored,
                           " J now against ", energy0_, " J then; work by gravity ", gravity_work_,
                           " J, by walls ", walls, " J, by kinematic bodies ", kinematic_work_,
                           " J, removed by mass rescaling ", rescaled, " J (dissipated ", lost,
                           " J, not credited). Energy grows without input: an unstable time step (",
                           time_step_note(sim),
                           "), a law that makes energy, or a state changed between steps without "
                           "run_guard().restart_books()"));
    }

    // ---- non-finite values ------------------------------------------------------------------

    template <class Sim>
    void check_finite(const Sim& sim) const {
        const Assembly& a = sim.assembly();
        const auto note = [&] {
            if (s_.interval == 1)
                return detail::concat(time_step_note(sim), "; it appeared in this step");
            return detail::concat(
                time_step_note(sim),
                "; a value that is not finite reaches every body it touches within steps, so the "
                "first one found at this check (every ",
                s_.interval,
                " steps) may be a consequence: guard.interval = 1 stops at its "
                "first step");
        };
        detail::for_each_rule_of<Sim>([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using State = typename Sim::template law_t<R>::State;
            if constexpr (requires(State & s, detail::FiniteProbe & p) { s.serialize(p); }) {
                const auto& L = sim.template contacts<R>();
                const auto visit = [&](const std::vector<State>& states,
                                       const std::vector<std::uint32_t>& i,
                                       const std::vector<std::uint32_t>& j, bool wall) {
                    for (std::size_t k = 0; k < states.size(); ++k) {
                        State s = states[k];
                        detail::FiniteProbe probe;
                        s.serialize(probe);
                        if (probe.found)
                            stop(sim, detail::contact_description<Sim>(a, R, i[k], j[k], wall),
                                 detail::concat("state ", probe.field), probe.value, note());
                    }
                };
                visit(L.state, L.i, L.j, false);
                visit(L.wall_state, L.wall_pebble, L.wall_index, true);
            }
        });
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            const Vec2 f = a.body_force[b];
            if (std::isfinite(f.x + f.y + a.body_torque[b])) continue;
            // Contacts sum into bodies: name the first contact on b whose force is not finite.
            bool named = false, wall = false;
            std::size_t rule = 0;
            std::uint32_t i = 0, j = 0;
            Vec2 force{};
            sim.for_each_contact([&](const auto& c) {
                if (named || std::isfinite(c.force_on_i.x + c.force_on_i.y)) return;
                if (a.pebble_body[c.i] == b || (!c.is_wall && a.pebble_body[c.j] == b)) {
                    named = true;
                    rule = c.rule;
                    i = c.i;
                    j = c.j;
                    wall = c.is_wall;
                    force = c.force_on_i;
                }
            });
            if (named) {
                const bool x = !std::isfinite(force.x);
                stop(sim, detail::contact_description<Sim>(a, rule, i, j, wall),
                     detail::concat("force on pebble ", i, x ? " x" : " y", " [N]"),
                     x ? force.x : force.y, note());
            }
            const bool fx = !std::isfinite(f.x), fy = !std::isfinite(f.y);
            stop(sim, detail::body_description(a, b),
                 fx   ? "force x [N]"
                 : fy ? "force y [N]"
                      : "torque [N m]",
                 fx   ? f.x
                 : fy ? f.y
                      : a.body_torque[b],
                 note());
        }
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            const Vec2 x = a.body_position[b], v = a.body_velocity[b];
            const std::pair<const char*, double> q[] = {
                {"position x [m]", x.x},
                {"position y [m]", x.y},
                {"velocity x [m/s]", v.x},
                {"velocity y [m/s]", v.y},
                {"angle [rad]", a.body_angle[b]},
                {"angular velocity [rad/s]", a.body_angular_velocity[b]}};
            for (const auto& [name, value] : q)
                if (!std::isfinite(value))
                    stop(sim, detail::body_description(a, b), name, value, note());
        }
        for (std::size_t w = 0; w < a.walls.size(); ++w) {
            const Wall& wall = a.walls[w];
            const std::pair<const char*, double> q[] = {{"end a x [m]", wall.a.x},
                                                        {"end a y [m]", wall.a.y},
                                                        {"end b x [m]", wall.b.x},
                                                        {"end b y [m]", wall.b.y},
                                                        {"velocity x [m/s]", wall.velocity.x},
                                                        {"velocity y [m/s]", wall.velocity.y},
                                                        {"force x [N]", wall.force.x},
                                                        {"force y [N]", wall.force.y}};
            for (const auto& [name, value] : q)
                if (!std::isfinite(value))
                    stop(sim, detail::concat("wall ", w), name, value, note());
        }
    }

    // ---- the time step ----------------------------------------------------------------------

    static std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
        h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
        return h;
    }
    static std::uint64_t bits(double v) {
        std::uint64_t u;
        std::memcpy(&u, &v, sizeof u);
        return u;
    }
    static std::uint64_t mass_fingerprint(const Assembly& a) {
        std::uint64_t h = a.body_count();
        for (std::size_t b = 0; b < a.body_count(); ++b)
            h = mix(mix(h, bits(a.body_inv_mass[b])), bits(a.body_inv_inertia[b]));
        return h;
    }
    template <class Sim>
    static std::uint64_t params_fingerprint(const Sim& sim) {
        std::uint64_t h = 0;
        detail::for_each_rule_of<Sim>([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using P = typename Sim::template law_t<R>::Params;
            if constexpr (std::is_trivially_copyable_v<P>) {
                unsigned char raw[sizeof(P)];
                std::memcpy(raw, &sim.template contacts<R>().params, sizeof(P));
                for (unsigned char c : raw) h = mix(h, c);
            }
        });
        return h;
    }

    /// Rebuilds and run starts check dt themselves; between them masses written through
    /// assembly() and parameters through params<R>() are seen here.
    template <class Sim>
    void check_time_step(const Sim& sim) {
        const std::uint64_t masses = mass_fingerprint(sim.assembly());
        const std::uint64_t params = params_fingerprint(sim);
        const bool first = !checked_;
        checked_ = true;
        const bool params_changed = params != params_print_ || first;
        // Masses the engine rescaled at a rebuild were checked there and booked.
        const bool masses_changed =
            (masses != mass_print_ && sim.mass_rescalings() == rescalings_) || first;
        mass_print_ = masses;
        params_print_ = params;
        rescalings_ = sim.mass_rescalings();
        if (!params_changed && !masses_changed) return;
        if (params_changed) refuse_law_limits(sim, true);
        const std::vector<double> dt_body = sim.body_critical_time_steps();
        const double dt = sim.time_step();
        for (std::size_t b = 0; b < dt_body.size(); ++b)
            if (dt > dt_body[b])
                stop(sim, detail::body_description(sim.assembly(), b),
                     "time step / the body's critical time step", dt / dt_body[b],
                     detail::concat("dt = ", dt, " s, the body's critical step ", dt_body[b],
                                    " s: masses or law parameters changed outside a neighbour "
                                    "rebuild (through assembly() or params<R>()), and the run "
                                    "would blow up",
                                    sim.settings().auto_time_step
                                        ? "; the automatic time step follows such a change at "
                                          "the next rebuild or run start, or at once after "
                                          "refresh_time_step()"
                                        : ""));
        // A change from outside: the energy it brought is no one's work.
        if (first) return;
        open_books(sim);
    }

    // ---- the domain -------------------------------------------------------------------------

    /// Every end point meets another wall's, and most bodies lie within the walls' bounding box:
    /// the walls enclose the bodies (a closed obstacle that bodies fall past does not; a body
    /// that left in the step before the books opened does not make them open).
    static bool walls_close(const Assembly& a) {
        const std::vector<Wall>& walls = a.walls;
        if (walls.size() < 3 || walls.size() > 4096) return false;
        Vec2 lo = walls[0].a, hi = walls[0].a;
        for (const Wall& w : walls)
            for (Vec2 p : {w.a, w.b}) {
                lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y)};
                hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y)};
            }
        std::size_t inside = 0;
        for (const Vec2 x : a.body_position)
            inside += x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y;
        if (2 * inside < a.body_count()) return false;
        const double tol = 1e-9 * std::fmax(hi.x - lo.x, hi.y - lo.y);
        for (std::size_t k = 0; k < walls.size(); ++k)
            for (Vec2 p : {walls[k].a, walls[k].b}) {
                bool met = false;
                for (std::size_t m = 0; m < walls.size() && !met; ++m)
                    met = m != k && (norm(walls[m].a - p) <= tol || norm(walls[m].b - p) <= tol);
                if (!met) return false;
            }
        return true;
    }

    template <class Sim>
    void check_escape(const Sim& sim) const {
        if (!std::isfinite(s_.escape_margin)) return;
        const Assembly& a = sim.assembly();
        const Domain& d = a.domain;
        struct Axis {
            bool active = false;
            double lo = 0.0, hi = 0.0;
            const char* what = "";
        };
        Axis axis[2];
        Vec2 wall_lo{}, wall_hi{};
        if (walls_closed_) {
            wall_lo = wall_hi = a.walls[0].a;
            for (const Wall& w : a.walls)
                for (Vec2 p : {w.a, w.b}) {
                    wall_lo = {std::fmin(wall_lo.x, p.x), std::fmin(wall_lo.y, p.y)};
                    wall_hi = {std::fmax(wall_hi.x, p.x), std::fmax(wall_hi.y, p.y)};
                }
        }
        const bool periodic[2] = {d.periodic_x, d.periodic_y};
        const double lower[2] = {d.lower.x, d.lower.y}, upper[2] = {d.upper.x, d.upper.y};
        const double wlo[2] = {wall_lo.x, wall_lo.y}, whi[2] = {wall_hi.x, wall_hi.y};
        for (int c = 0; c < 2; ++c) {
            if (periodic[c]) {
                const double size = upper[c] - lower[c];
                axis[c] = {true, lower[c] - size, upper[c] + size,
                           "the periodic box widened by its size (bodies wrap at rebuilds)"};
            } else if (upper[c] > lower[c]) {
                axis[c] = {true, lower[c], upper[c], "the domain bounds"};
            } else if (walls_closed_) {
                axis[c] = {true, wlo[c], whi[c], "the closed walls' bounding box"};
            }
        }
        for (std::size_t b = 0; b < a.body_count(); ++b) {
            const Vec2 x = a.body_position[b];
            const double pos[2] = {x.x, x.y};
            const double allowed = extent_[b] + s_.escape_margin;
            for (int c = 0; c < 2; ++c) {
                if (!axis[c].active) continue;
                const double beyond = std::fmax(axis[c].lo - pos[c], pos[c] - axis[c].hi);
                if (!(beyond > allowed)) continue;
                stop(sim, detail::body_description(a, b),
                     c == 0 ? "position x [m]" : "position y [m]", pos[c],
                     detail::concat(
                         "it left the domain: at (", x.x, ", ", x.y, ") m it lies ", beyond,
                         " m beyond ", axis[c].what, " [", axis[c].lo, ", ", axis[c].hi, "] m in ",
                         c == 0 ? "x" : "y", ", more than its extent ", extent_[b],
                         " m + escape_margin ", s_.escape_margin,
                         " m (through a wall in one step, or thrown out: ", time_step_note(sim),
                         ")"));
            }
        }
    }

    RunGuardSettings s_;
    bool pending_ = true;
    bool books_ = false;
    bool walls_closed_ = false;
    std::size_t body_count_ = 0;
    std::size_t open_step_ = 0;
    double open_time_ = 0.0;
    std::vector<std::size_t> kinematic_;
    std::vector<Vec2> kinematic_force_;
    std::vector<double> kinematic_torque_;
    std::vector<double> extent_;
    std::vector<Vec2> position_; ///< at the last check, for gravity's work
    double energy0_ = 0.0, wall_work0_ = 0.0, lost0_ = 0.0, rescaled0_ = 0.0;
    double gravity_work_ = 0.0, kinematic_work_ = 0.0;
    /// Sums of |work| per check (gravity, walls) or per step (kinematic bodies) [J].
    double gravity_gross_ = 0.0, kinematic_gross_ = 0.0, walls_gross_ = 0.0, walls_last_ = 0.0;
    /// Of the masses and parameters at the last check; 0 before it, so that the first check
    /// compares dt with every body's critical step once (restart_books() leaves them alone).
    std::uint64_t mass_print_ = 0, params_print_ = 0;
    std::size_t rescalings_ = 0;
    bool checked_ = false;
    double largest_ratio_ = -std::numeric_limits<double>::infinity();
    std::size_t energy_checks_ = 0;
};

} // namespace viscodem
