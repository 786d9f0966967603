#pragma once
// The composition point: Simulation<Laws, Integrator, Boundary, Damping>.
//
// Data path of one step:
//   boundary control sets wall velocities -> walls move -> integrator.step(engine):
//     bodies move; compute_forces(): pebbles follow bodies, neighbour lists are rebuilt if the
//     largest displacement exceeds half the skin, every candidate contact of every rule is
//     evaluated into its own force slot and next state (evaluate), next states replace states
//     (commit), slots are gathered per body, gravity and damping are added.
// Each rule's contacts live in their own sorted arrays (pairs and pebble-wall contacts), so the
// force loop of a law is a branch-free pass over contiguous memory. Threads split contacts and
// bodies statically and never write to the same slot, so results do not depend on scheduling.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <iostream>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/concepts.hpp"
#include "viscodem/contact/contact_view.hpp"
#include "viscodem/core/assembly.hpp"
#include "viscodem/core/auto_time_step.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/detect/broad_phase.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/simulation/run_guard.hpp"
#include "viscodem/simulation_policies.hpp"

/// GCC only (clang ignores it with a warning): keep the loops of a function scalar.
#if defined(__GNUC__) && !defined(__clang__)
#define VISCODEM_SCALAR_LOOP [[gnu::optimize("no-tree-vectorize")]]
#else
#define VISCODEM_SCALAR_LOOP
#endif

namespace viscodem {

struct Settings {
    /// dt [s], required without auto_time_step; refused above the critical time step. With
    /// auto_time_step it holds the step in force, which the simulation sets (a value given is
    /// replaced when it is built).
    double time_step = 0.0;
    /// Keep dt at a fraction of dt_crit, recomputed at every neighbour rebuild, run start and
    /// scale_body_masses() (core/auto_time_step.hpp); empty: time_step is fixed. Not with
    /// mass_rescaling_safety, which answers the same drift by changing the masses instead.
    std::optional<AutoTimeStep> auto_time_step{};
    Vec2 gravity{}; ///< [m/s^2]
    /// Verlet skin [m]; 0 picks 0.1 of the mean pebble diameter.
    double skin = 0.0;
    /// OpenMP threads; 0: the OpenMP default.
    int threads = 0;
    /// Largest overlap at the start, as a fraction of the smaller radius of the pair.
    double max_initial_overlap = 0.1;
    /// Where each run reports dt/dt_crit; nullptr: silent.
    std::ostream* log = &std::clog;
    /// Density scaling kept current, as PFC does: > 0: at each neighbour rebuild every body
    /// whose critical step is below time_step / mass_rescaling_safety is made heavier (mass and
    /// inertia by one factor) to restore it; its momentum is kept and the kinetic energy this
    /// removes is booked (EnergyLedger::mass_rescaling). 0: masses stay; a rebuild that finds
    /// the time step above critical stops the run.
    double mass_rescaling_safety = 0.0;
    /// Lone discs, laws with evaluate_lane (Linear): the force loop in blocks, the law several
    /// contacts per instruction. Faster only with AVX-512 (measured on AMD Zen 5: 26 % faster
    /// with -march=native, 8-14 % slower on the x86-64 baseline, 11-38 % with AVX2), hence the
    /// default.
    bool lane_loop = lane_loop_pays;
    /// The checks that stop a run that went wrong (simulation/run_guard.hpp): non-finite values, dt
    /// above critical after masses or parameters changed, bodies leaving the domain, energy
    /// growing without input; every guard.interval steps.
    RunGuardSettings guard{};

#if defined(__AVX512F__)
    static constexpr bool lane_loop_pays = true;
#else
    static constexpr bool lane_loop_pays = false;
#endif
};

/// Work and dissipation totals since construction [J].
struct EnergyLedger {
    double contact_dissipation = 0.0; ///< dashpots, sliders, viscous elements of all laws
    double damping_dissipation = 0.0; ///< body (local) damping
    double wall_work = 0.0;           ///< work done by the walls on the particles
    double mass_rescaling = 0.0;      ///< kinetic energy removed by raising masses at rebuilds
};

/// Per-contact force slot: filled by the evaluate pass, read by the gather pass.
struct ContactForce {
    Vec2 force_on_i{};     ///< force on pebble i [N]; pebble j (or the wall) gets the opposite
    double torque_i = 0.0; ///< torque on the body of i about its centroid [N m]
    double torque_j = 0.0; ///< torque on the body of j [N m]
};

/// One rule's contacts: candidate pairs (within reach + skin) with their history, sorted.
template <class Law>
struct ContactList {
    using State = typename Law::State;
    typename Law::Params params{};
    std::vector<std::uint32_t> i, j;    ///< pebble pairs, i < j, sorted by (i, j)
    std::vector<State> state, next;     ///< committed and next history
    std::vector<double> effective_mass; ///< per pair, refreshed at each build and run start [kg]
    /// Periodic image of j seen from i, per pair: (ix + 1) + 3 (iy + 1), 4 = same image.
    std::vector<std::uint8_t> image;
    std::vector<std::uint32_t> wall_pebble, wall_index; ///< pebble-wall pairs, sorted
    std::vector<State> wall_state, wall_next;
    std::size_t offset = 0;  ///< first slot of this rule in the engine's pair force array
    std::size_t active = 0;  ///< contacts within reach at the last evaluation (pairs + walls)
    double dissipated = 0.0; ///< energy dissipated by this rule since construction [J]
};

namespace detail {
template <class Tuple>
struct contact_lists;
template <class... R>
struct contact_lists<std::tuple<R...>> {
    using type = std::tuple<ContactList<typename R::law>...>;
};

template <class Obs, class Sim>
void observer_begin(Obs& o, const Sim& s, std::size_t steps) {
    if constexpr (requires { o.begin(s, steps); }) o.begin(s, steps);
}
template <class Obs, class Sim>
void observer_end(Obs& o, const Sim& s) {
    if constexpr (requires { o.end(s); }) o.end(s);
}
/// True when a contact state equals a fresh one (nothing stored).
template <class State>
bool is_fresh(const State& s) {
    static const State fresh{};
    return std::memcmp(&s, &fresh, sizeof(State)) == 0;
}
inline std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t(a) << 32) | b;
}
} // namespace detail

/// Each argument is checked against its slot's concept first (simulation_policies.hpp): a wrong
/// one fails here with a sentence. (Unformatted: clang-format 14 joins the class head to the
/// requires-clause.)
// clang-format off
template <class Laws, class Integrator = Leapfrog, class Boundary = PrescribedWalls,
          class Damping = NoDamping>
    requires(detail::check_simulation_policies<Laws, Integrator, Boundary, Damping>())
class Simulation {
    // clang-format on
public:
    using law_set = law_set_t<Laws>;
    using rules = typename law_set::rules;
    using params_type = typename law_set::params_type;
    static constexpr std::size_t rule_count = law_set::size;
    template <std::size_t R>
    using law_t = typename std::tuple_element_t<R, rules>::law;
    /// Some law reads the pebbles' summed overlaps (ContactKinematics::compaction_i/j).
    static constexpr bool any_compaction = [] {
        return []<std::size_t... R>(std::index_sequence<R...>) {
            return (UsesCompaction<law_t<R>> || ...);
        }
        (std::make_index_sequence<rule_count>{});
    }();

    Simulation(Assembly assembly, RuleParams<params_type> params, Settings settings,
               Integrator integrator = {}, Boundary boundary = {}, Damping damping = {})
        : a_(std::move(assembly)), settings_(settings), integrator_(std::move(integrator)),
          boundary_(std::move(boundary)), damping_(std::move(damping)), guard_(settings_.guard) {
        if (settings_.auto_time_step) {
            settings_.auto_time_step->validate();
            if (settings_.mass_rescaling_safety > 0.0)
                throw input_error(detail::concat(
                    "auto_time_step (fraction ", settings_.auto_time_step->fraction,
                    ") and mass_rescaling_safety = ", settings_.mass_rescaling_safety,
                    " both answer a critical step that changes during a run, one by changing dt, "
                    "the other the masses: choose one"));
        } else {
            require_positive("time_step [s]", settings_.time_step);
        }
        require_finite("gravity x [m/s^2]", settings_.gravity.x);
        require_finite("gravity y [m/s^2]", settings_.gravity.y);
        require_non_negative("skin [m]", settings_.skin);
        require_non_negative("max_initial_overlap", settings_.max_initial_overlap);
        require_in_range("mass_rescaling_safety", settings_.mass_rescaling_safety, 0.0,
                         1.0 + 1e-12);
        require(settings_.threads >= 0, "threads must be >= 0");
        if constexpr (MultiStageIntegrator<Integrator>)
            detail::refuse_mass_rescaling_in_stages(Integrator::name,
                                                    settings_.mass_rescaling_safety);
        require_positive("thickness [m]", a_.thickness);
        a_.require_thickness_unchanged();
        if constexpr (ValidatedDamping<Damping>) damping_.validate();
        for (const auto& w : a_.walls) w.validate();
        refuse_periodic_walls();
        a_.finalise();
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            std::get<R>(lists_).params = std::get<R>(params);
            law_t<R>::validate(std::get<R>(params));
        });
#ifdef _OPENMP
        threads_ = settings_.threads > 0 ? settings_.threads : omp_get_max_threads();
#else
        threads_ = 1;
#endif
        check_phase_coverage();
        if (settings_.skin == 0.0) {
            double mean = 0.0;
            for (double r : a_.pebble_radius) mean += r;
            skin_ = a_.pebble_count() ? 0.2 * mean / double(a_.pebble_count()) : 0.0;
        } else {
            skin_ = settings_.skin;
        }
        rebuild();
        check_initial_overlaps();
        dt_crit_ = critical_time_step();
        if (settings_.auto_time_step) settings_.time_step = automatic_time_step(false);
        refuse_supercritical();
    }

    // ---- running -------------------------------------------------------------------------

    void step() {
        const StepInfo info{time_, settings_.time_step, a_.thickness, step_};
        boundary_(a_.walls, info);
        for (auto& w : a_.walls) {
            const Vec2 dx = settings_.time_step * w.velocity;
            w.a += dx;
            w.b += dx;
            w.displacement += dx;
        }
        integrator_.step(*this, settings_.time_step);
        time_ += settings_.time_step;
        ++step_;
        guard_.after_step(*this); // it books this step's work with the dt the step took
        if (pending_time_step_ > 0.0) {
            // A rebuild in this step found a new dt_crit: the next step takes the new dt.
            adopt_time_step(pending_time_step_);
            pending_time_step_ = 0.0;
        }
    }

    /// Runs `steps` steps; each observer is called after every step as obs(sim), and, where it
    /// has them, obs.begin(sim, steps) and obs.end(sim).
    template <class... Obs>
    void run(std::size_t steps, Obs&&... obs) {
        begin_run(steps);
        (detail::observer_begin(obs, *this, steps), ...);
        for (std::size_t s = 0; s < steps; ++s) {
            step();
            (obs(*this), ...);
        }
        (detail::observer_end(obs, *this), ...);
    }

    /// Steps until stop(sim) is true (checked after each step) or max_steps; returns the count.
    template <class Stop, class... Obs>
    std::size_t run_until(Stop&& stop, std::size_t max_steps, Obs&&... obs) {
        begin_run(max_steps);
        (detail::observer_begin(obs, *this, max_steps), ...);
        std::size_t s = 0;
        while (s < max_steps) {
            step();
            ++s;
            (obs(*this), ...);
            if (stop(*this)) break;
        }
        (detail::observer_end(obs, *this), ...);
        return s;
    }

    // ---- the engine interface integrators use ---------------------------------------------

    /// Writable for integrators and boundary control; change masses with scale_body_masses().
    Assembly& assembly() {
        return a_;
    }
    const Assembly& assembly() const {
        return a_;
    }

    /// Evaluates every contact with `dt` since the committed state; commits the new states
    /// (and books the energy) only when `commit`. Leaves the unbalanced loads in the bodies.
    void compute_forces(bool commit, double dt) {
        if (a_.walls.size() != wall_reference_.size()) adopt_new_walls();
        if (refresh_pebbles_and_check_skin()) rebuild();
        double dissipated = 0.0;
        const bool periodic = a_.domain.any_periodic(), single = a_.all_single_pebble_bodies();
        const bool gathered = !direct_accumulation_ && !single; // see evaluate_pairs
        if (!gathered) {
            const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(a_.body_count());
            Vec2* force = a_.body_force.data();
            double* torque = a_.body_torque.data();
#pragma omp parallel for schedule(static)                                                          \
    num_threads(threads_) if (threads_ > 1 && std::size_t(nb) > detail::parallel_bodies)
            for (std::ptrdiff_t b = 0; b < nb; ++b) {
                force[b] = Vec2{};
                torque[b] = 0.0;
            }
        }
        if constexpr (any_compaction) {
            if (!overlap_budget_.empty()) overlap_sums(overlap_sum_);
        }
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            if constexpr (HasLaneEvaluate<law_t<R>>) {
                if (single && settings_.lane_loop) {
                    dissipated += periodic ? evaluate_lone_disc_pairs<R, true>(commit, dt)
                                           : evaluate_lone_disc_pairs<R, false>(commit, dt);
                    return;
                }
            }
            if (periodic && single)
                dissipated += evaluate_pairs<R, true, true>(commit, dt);
            else if (periodic)
                dissipated += evaluate_pairs<R, true, false>(commit, dt);
            else if (single)
                dissipated += evaluate_pairs<R, false, true>(commit, dt);
            else
                dissipated += evaluate_pairs<R, false, false>(commit, dt);
        });
        if (gathered) gather();
        // A new or restored model: its walls' forces are those of its last committed step.
        if (wall_force_committed_.size() != a_.walls.size()) {
            wall_force_committed_.clear();
            for (const Wall& w : a_.walls) wall_force_committed_.push_back(w.force);
        }
        for (auto& w : a_.walls) {
            w.force = {};
            w.contact_stiffness = 0.0;
            w.contact_count = 0;
        }
        for_each_rule(
            [&](auto r) { dissipated += evaluate_walls<decltype(r)::value>(commit, dt); });
        const Vec2 g = settings_.gravity;
        if (g != Vec2{})
            for (std::size_t b = 0; b < a_.body_count(); ++b)
                if (!a_.is_kinematic(b)) a_.body_force[b] += a_.body_mass[b] * g;
        const double damped = damping_.apply(a_, dt);
        if (commit) {
            ledger_.contact_dissipation += dissipated;
            ledger_.damping_dissipation += damped;
            // Each wall moved by v dt (Simulation::step) from where it met the last committed
            // force to where it meets this one: the trapezoid of the two is its work, exact on a
            // linear spring. The new force alone overstates the work by k dx^2 / 2 per step,
            // always in the same direction: the energy balance drifted by O(dt) over a run.
            for (std::size_t k = 0; k < a_.walls.size(); ++k) {
                Wall& w = a_.walls[k];
                const double work =
                    -dot(0.5 * (wall_force_committed_[k] + w.force), w.velocity) * dt;
                w.work += work;
                ledger_.wall_work += work;
                wall_force_committed_[k] = w.force;
            }
        }
    }

    // ---- what a run shows -----------------------------------------------------------------

    double time() const {
        return time_;
    }
    std::size_t step_count() const {
        return step_;
    }
    double time_step() const {
        return settings_.time_step;
    }
    const Settings& settings() const {
        return settings_;
    }
    double skin() const {
        return skin_;
    }
    int threads() const {
        return threads_;
    }
    std::size_t neighbour_builds() const {
        return builds_;
    }
    /// Mass rescalings at rebuilds so far (Settings::mass_rescaling_safety): a body counts once
    /// per rebuild that made it heavier.
    std::size_t mass_rescalings() const {
        return mass_rescalings_;
    }
    const EnergyLedger& energy_ledger() const {
        return ledger_;
    }
    Integrator& integrator() {
        return integrator_;
    }
    const Integrator& integrator() const {
        return integrator_;
    }
    Boundary& boundary() {
        return boundary_;
    }
    const Boundary& boundary() const {
        return boundary_;
    }
    Damping& damping() {
        return damping_;
    }
    const Damping& damping() const {
        return damping_;
    }
    /// The run's checks; restart_books() after changing the state from outside within a run.
    RunGuard& run_guard() {
        return guard_;
    }
    const RunGuard& run_guard() const {
        return guard_;
    }

    /// Density scaling of a running model: body b's mass and moment of inertia times factor[b]
    /// (velocities kept, as PFC does). Use this rather than writing the masses through
    /// assembly(): the contact pairs' effective masses, which set the dashpots of laws with a
    /// damping ratio, and dt_crit are derived from the masses and are refreshed here (otherwise
    /// only at the next neighbour rebuild or run()).
    void scale_body_masses(const std::vector<double>& factor) {
        require(factor.size() == a_.body_count(),
                detail::concat("scale_body_masses: ", factor.size(), " factors for ",
                               a_.body_count(), " bodies"));
        for (std::size_t b = 0; b < factor.size(); ++b)
            require(std::isfinite(factor[b]) && factor[b] > 0.0,
                    detail::concat("scale_body_masses: factor for body ", b,
                                   " must be positive and finite, got ", factor[b]));
        for (std::size_t b = 0; b < factor.size(); ++b) a_.scale_body_mass(b, factor[b]);
        refresh_effective_masses();
        dt_crit_ = critical_time_step();
        if (settings_.auto_time_step) adopt_time_step(automatic_time_step(false));
        // Lighter bodies can put dt above critical; the kinetic energy changed by no one's work.
        refuse_supercritical();
        guard_.restart_books();
    }

    /// With Settings::auto_time_step: dt = fraction x dt_crit now (velocities re-centred where
    /// the integrator keeps them at half steps). The engine does this at every neighbour
    /// rebuild, run start and scale_body_masses(); call it after changing law parameters
    /// (params<R>()) or masses through assembly() within a run. Without auto_time_step it only
    /// checks the fixed dt against dt_crit now.
    void refresh_time_step() {
        refresh_effective_masses();
        dt_crit_ = critical_time_step();
        if (settings_.auto_time_step) adopt_time_step(automatic_time_step(false));
        refuse_supercritical();
    }

    template <std::size_t R>
    const ContactList<law_t<R>>& contacts() const {
        return std::get<R>(lists_);
    }
    template <std::size_t R>
    typename law_t<R>::Params& params() {
        return std::get<R>(lists_).params;
    }

    /// Contacts within reach at the last evaluation, all rules.
    std::size_t active_contacts() const {
        std::size_t n = 0;
        for_each_rule([&](auto r) { n += std::get<decltype(r)::value>(lists_).active; });
        return n;
    }
    /// Active contacts of rule R at the last evaluation.
    template <std::size_t R>
    std::size_t active_contacts() const {
        return std::get<R>(lists_).active;
    }

    /// Forces a neighbour-list rebuild at the next force evaluation (histories are kept).
    void force_rebuild() {
        rebuild_requested_ = true;
    }

    // ---- restart (io/sample_file.hpp) -----------------------------------------------------

    /// Engine state beyond the assembly, the contact lists and the integrator. The reference
    /// positions decide when the next neighbour build happens, so a restart that skipped them
    /// would rebuild at another step than the uninterrupted run.
    struct Checkpoint {
        double time = 0.0;
        std::size_t step = 0;
        EnergyLedger ledger{};
        std::vector<Vec2> reference, wall_reference; ///< at the last neighbour build
        /// Last evaluation, list order. Forces always; the torque parts only where a gather
        /// reads them (clumps on several threads): for lone discs they are not kept current.
        std::vector<ContactForce> pair_forces, wall_forces;
        bool rebuild_requested = false;
        /// neighbour_builds() and mass_rescalings(); restored only where has_counters (files of
        /// format version 3 on), otherwise this simulation keeps its own.
        bool has_counters = false;
        std::size_t neighbour_builds = 0, mass_rescalings = 0;
        /// The time step in force [s]. With Settings::auto_time_step restore() takes it (a
        /// resumed run continues with the step the saved one had; 0: fraction x dt_crit of the
        /// restored state); a fixed step is the simulation's own.
        double time_step = 0.0;
    };
    Checkpoint checkpoint() const {
        std::vector<ContactForce> pairs(pair_force_.size());
        for (std::size_t k = 0; k < pairs.size(); ++k)
            pairs[k] = {pair_force_[k], pair_torque_i_[k], pair_torque_j_[k]};
        return {time_,
                step_,
                ledger_,
                reference_,
                wall_reference_,
                pairs,
                wall_forces_,
                rebuild_requested_,
                true,
                builds_,
                mass_rescalings_,
                settings_.time_step};
    }
    /// The contact lists, writable for a restart only: call restore() after changing them.
    template <std::size_t R>
    ContactList<law_t<R>>& contacts_mutable() {
        return std::get<R>(lists_);
    }
    /// Takes the checkpoint and re-derives force-slot offsets and the per-body gather index from
    /// the contact lists as they are, without a broad phase, so that with the same assembly,
    /// lists, settings and thread count the next step is the uninterrupted run's next step.
    void restore(const Checkpoint& c) {
        std::size_t pairs = 0, walls = 0;
        for_each_rule([&](auto r) {
            auto& L = std::get<decltype(r)::value>(lists_);
            require(L.j.size() == L.i.size() && L.state.size() == L.i.size() &&
                        L.wall_index.size() == L.wall_pebble.size() &&
                        L.wall_state.size() == L.wall_pebble.size(),
                    "restore: a contact list has columns of different lengths");
            // History merging at the next build relies on the (i, j) order.
            for (std::size_t k = 0; k < L.i.size(); ++k)
                require(L.i[k] < L.j[k] && L.j[k] < a_.pebble_count() &&
                            a_.pebble_body[L.i[k]] != a_.pebble_body[L.j[k]] &&
                            (k == 0 || detail::pair_key(L.i[k - 1], L.j[k - 1]) <
                                           detail::pair_key(L.i[k], L.j[k])),
                        "restore: contact pairs must be sorted, i < j, pebbles in range and of "
                        "different bodies");
            for (std::size_t k = 0; k < L.wall_pebble.size(); ++k)
                require(L.wall_pebble[k] < a_.pebble_count() && L.wall_index[k] < a_.walls.size() &&
                            (k == 0 || detail::pair_key(L.wall_pebble[k - 1], L.wall_index[k - 1]) <
                                           detail::pair_key(L.wall_pebble[k], L.wall_index[k])),
                        "restore: pebble-wall contacts must be sorted by (pebble, wall) and in "
                        "range");
            L.next.resize(L.i.size());
            L.wall_next.resize(L.wall_pebble.size());
            L.offset = pairs;
            wall_offsets_[decltype(r)::value] = walls;
            pairs += L.i.size();
            walls += L.wall_pebble.size();
        });
        if (c.reference.size() != a_.pebble_count() || c.wall_reference.size() != a_.walls.size() ||
            c.pair_forces.size() != pairs || c.wall_forces.size() != walls)
            throw input_error(detail::concat(
                "restore: checkpoint sizes (", c.reference.size(), " references, ",
                c.wall_reference.size(), " wall references, ", c.pair_forces.size(),
                " pair forces, ", c.wall_forces.size(), " wall forces) do not match the model (",
                a_.pebble_count(), " pebbles, ", a_.walls.size(), " walls, ", pairs, " pairs, ",
                walls, " wall contacts)"));
        time_ = c.time;
        step_ = c.step;
        ledger_ = c.ledger;
        wall_force_committed_.clear(); // taken from the restored walls at the next evaluation
        reference_ = c.reference;
        wall_reference_ = c.wall_reference;
        pair_force_.resize(c.pair_forces.size());
        pair_torque_i_.resize(c.pair_forces.size());
        pair_torque_j_.resize(c.pair_forces.size());
        for (std::size_t k = 0; k < c.pair_forces.size(); ++k) {
            pair_force_[k] = c.pair_forces[k].force_on_i;
            pair_torque_i_[k] = c.pair_forces[k].torque_i;
            pair_torque_j_[k] = c.pair_forces[k].torque_j;
        }
        wall_forces_ = c.wall_forces;
        rebuild_requested_ = c.rebuild_requested;
        if (c.has_counters) {
            // The constructor's build counts too: a restored model has been built at least once.
            builds_ = std::max<std::size_t>(c.neighbour_builds, 1);
            mass_rescalings_ = c.mass_rescalings;
        }
        build_gather_index();
        refresh_effective_masses();
        dt_crit_ = critical_time_step();
        if (settings_.auto_time_step) {
            // The velocities were saved beside this step: taken as they are, not re-centred.
            pending_time_step_ = 0.0;
            settings_.time_step = c.time_step > 0.0 ? c.time_step : automatic_time_step(false);
        }
        guard_.restart_books();
    }

    /// Per body: sqrt(m / K_t) and sqrt(I / K_r), K_t the sum of the stiffness of its candidate
    /// contacts (within reach + skin; law.stiffness, the Maxwell spring for Burgers), K_r the sum
    /// of k |arm|^2, times
    /// sqrt(1 + z^2) - z for the largest damping ratio z of its contacts (laws with a
    /// damping_ratio hook). A body without contacts counts one contact of the stiffest law its
    /// phases can meet. sqrt(m/k) is half the exact limit 2 sqrt(m/k) of an undamped mass on a
    /// spring; with damping the limit is 2 (sqrt(1 + z^2) - z) sqrt(m/k).
    double critical_time_step() const {
        double dt = std::numeric_limits<double>::infinity();
        for (double d : body_critical_time_steps()) dt = std::min(dt, d);
        return dt;
    }

    /// critical_time_step() per body (infinity for kinematic bodies): what density scaling
    /// needs to bring each body to a common step.
    std::vector<double> body_critical_time_steps() const {
        const std::size_t nb = a_.body_count();
        std::vector<double> kt(nb, 0.0), kr(nb, 0.0), damped(nb, 1.0);
        // Every candidate of the neighbour lists counts, not only the contacts touching now: a
        // platen or a wall closing in within the skin is a contact of the next steps.
        const auto add = [&](std::size_t rule, std::uint32_t body, Vec2 arm, double meff) {
            const double k = stiffness_of(rule);
            // A dashpot of ratio z in parallel lowers the explicit limit by sqrt(1 + z^2) - z.
            const double z = damping_ratio_of(rule, meff);
            kt[body] += k;
            kr[body] += k * squared_norm(arm);
            damped[body] = std::min(damped[body], std::sqrt(1.0 + z * z) - z);
        };
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            const auto& L = std::get<R>(lists_);
            for (std::size_t k = 0; k < L.i.size(); ++k) {
                const auto i = L.i[k], j = L.j[k];
                const auto bi = a_.pebble_body[i], bj = a_.pebble_body[j];
                const Vec2 d =
                    a_.domain.minimum_image(a_.pebble_position[j] - a_.pebble_position[i]);
                const double dist = norm(d);
                const Vec2 n = dist > 0.0 ? d / dist : Vec2{1.0, 0.0};
                const double meff = effective_mass(bi, bj);
                add(R, bi, a_.pebble_offset[i] + a_.pebble_radius[i] * n, meff);
                add(R, bj, a_.pebble_offset[j] - a_.pebble_radius[j] * n, meff);
            }
            for (std::size_t k = 0; k < L.wall_pebble.size(); ++k) {
                const auto p = L.wall_pebble[k];
                const auto b = a_.pebble_body[p];
                const Wall& w = a_.walls[L.wall_index[k]];
                const Vec2 d = closest_point_on_segment(w.a, w.b, a_.pebble_position[p]) -
                               a_.pebble_position[p];
                const double dist = norm(d);
                const Vec2 n = dist > 0.0 ? d / dist : Vec2{1.0, 0.0};
                add(R, b, a_.pebble_offset[p] + a_.pebble_radius[p] * n, a_.body_mass[b]);
            }
        });
        std::vector<double> dt(nb, std::numeric_limits<double>::infinity());
        for (std::size_t b = 0; b < nb; ++b) {
            if (a_.is_kinematic(b)) continue;
            if (kt[b] == 0.0) {
                double k = 0.0, arm = 0.0;
                for (auto p = a_.body_first_pebble[b];
                     p < a_.body_first_pebble[b] + a_.body_pebble_count[b]; ++p) {
                    k = std::max(k, phase_stiffness_[a_.pebble_phase[p]]);
                    arm = std::max(arm, norm(a_.pebble_local[p]) + a_.pebble_radius[p]);
                }
                kt[b] = k;
                kr[b] = k * arm * arm;
            }
            if (kt[b] > 0.0)
                dt[b] = std::min(dt[b], damped[b] * std::sqrt(a_.body_mass[b] / kt[b]));
            if (kr[b] > 0.0)
                dt[b] = std::min(dt[b], damped[b] * std::sqrt(a_.body_inertia[b] / kr[b]));
        }
        return dt;
    }

    /// Visits every contact within reach, recomputing its geometry from the current positions.
    template <class F>
    void for_each_contact(F&& f) const {
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            const auto& L = std::get<R>(lists_);
            for (std::size_t k = 0; k < L.i.size(); ++k) {
                const auto i = L.i[k], j = L.j[k];
                const Vec2 d =
                    a_.domain.minimum_image(a_.pebble_position[j] - a_.pebble_position[i]);
                const double ri = a_.pebble_radius[i], rj = a_.pebble_radius[j];
                const double lim = ri + rj + law_t<R>::reach(L.params, ri, rj);
                if (squared_norm(d) >= lim * lim) continue;
                const double dist = norm(d);
                const Vec2 n = dist > 0.0 ? d / dist : Vec2{1.0, 0.0};
                const double overlap = ri + rj - dist;
                f(ContactView{R, i, j, false, a_.pebble_position[i] + (ri - 0.5 * overlap) * n, n,
                              d, overlap, pair_force_[L.offset + k],
                              d + a_.pebble_offset[i] - a_.pebble_offset[j]});
            }
            for (std::size_t k = 0; k < L.wall_pebble.size(); ++k) {
                const auto p = L.wall_pebble[k];
                const Wall& w = a_.walls[L.wall_index[k]];
                const Vec2 x = a_.pebble_position[p];
                const Vec2 d = closest_point_on_segment(w.a, w.b, x) - x;
                const double rp = a_.pebble_radius[p];
                const double lim = rp + law_t<R>::reach(L.params, rp, 0.0);
                if (squared_norm(d) >= lim * lim) continue;
                const double dist = norm(d);
                const Vec2 n = dist > 0.0 ? d / dist : Vec2{1.0, 0.0};
                const double overlap = rp - dist;
                const Vec2 point = x + (rp - 0.5 * overlap) * n;
                f(ContactView{R, p, L.wall_index[k], true, point, n, point - x, overlap,
                              wall_forces_[wall_offset(R) + k].force_on_i,
                              point - x + a_.pebble_offset[p]});
            }
        });
    }

    /// Elastic energy held by the contacts (laws that define stored_energy) [J].
    /// Volume budgets of UsesCompaction laws, one per pebble (the law's unit; ExcludedVolume's
    /// is an area [m^2]): how much compaction measure with partners of such laws a pebble takes
    /// before the law's many-body term engages (< 0: no budget, the term never engages). Empty:
    /// none (the default).
    void set_overlap_budgets(std::vector<double> budget) {
        require(budget.empty() || budget.size() == a_.pebble_count(),
                detail::concat("overlap budgets: ", budget.size(), " given for ", a_.pebble_count(),
                               " pebbles"));
        for (std::size_t p = 0; p < budget.size(); ++p)
            require(std::isfinite(budget[p]),
                    detail::concat("overlap budget of pebble ", p, " is not finite: ", budget[p]));
        overlap_budget_ = std::move(budget);
        guard_.restart_books(); // the stored energy of the bulk springs changed
    }
    const std::vector<double>& overlap_budgets() const {
        return overlap_budget_;
    }
    /// Every pebble's summed compaction measure (Law::compaction_measure of each positive
    /// overlap) with its partners in UsesCompaction laws now (e.g. the as-built budgets:
    /// set_overlap_budgets(sim.current_overlap_sums())).
    std::vector<double> current_overlap_sums() const {
        std::vector<double> sums;
        overlap_sums(sums);
        return sums;
    }

    double stored_energy() const {
        double e = 0.0;
        std::vector<double> sums; // the pebbles' summed overlaps now
        if constexpr (any_compaction) {
            if (!overlap_budget_.empty()) overlap_sums(sums);
        }
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = law_t<R>;
            if constexpr (HasStoredEnergy<Law>) {
                const auto& L = std::get<R>(lists_);
                for (std::size_t k = 0; k < L.i.size(); ++k) {
                    ContactKinematics kin;
                    if (!pair_kinematics(L.i[k], L.j[k],
                                         Law::reach(L.params, a_.pebble_radius[L.i[k]],
                                                    a_.pebble_radius[L.j[k]]),
                                         kin))
                        continue;
                    if constexpr (UsesCompaction<Law>) fill_compaction(kin, L.i[k], L.j[k], sums);
                    e += Law::stored_energy(L.params, L.state[k], kin);
                }
                for (std::size_t k = 0; k < L.wall_pebble.size(); ++k) {
                    const auto p = L.wall_pebble[k];
                    const Wall& w = a_.walls[L.wall_index[k]];
                    const Vec2 x = a_.pebble_position[p];
                    const double dist = norm(closest_point_on_segment(w.a, w.b, x) - x);
                    ContactKinematics kin;
                    kin.overlap = a_.pebble_radius[p] - dist;
                    kin.radius_i = a_.pebble_radius[p];
                    kin.thickness = a_.thickness;
                    kin.effective_mass = a_.body_mass[a_.pebble_body[p]];
                    if (kin.overlap <= -Law::reach(L.params, kin.radius_i, 0.0)) continue;
                    e += Law::stored_energy(L.params, L.wall_state[k], kin);
                }
            }
        });
        return e;
    }

    /// -sum m g.x over dynamic bodies [J] (meaningless across a periodic wrap along g).
    double gravitational_potential() const {
        double e = 0.0;
        for (std::size_t b = 0; b < a_.body_count(); ++b)
            if (!a_.is_kinematic(b))
                e -= a_.body_mass[b] * dot(settings_.gravity, a_.body_position[b]);
        return e;
    }

private:
    template <class F>
    static void for_each_rule(F&& f) {
        [&]<std::size_t... R>(std::index_sequence<R...>) {
            (f(std::integral_constant<std::size_t, R>{}), ...);
        }
        (std::make_index_sequence<rule_count>{});
    }

    /// The law's damping ratio of its stiffest path at this effective mass (0 for laws without
    /// a damping_ratio hook: their viscosity is in series with the spring, as in Burgers).
    double damping_ratio_of(std::size_t rule, double effective_mass) const {
        double z = 0.0;
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = law_t<R>;
            if constexpr (HasDampingRatio<Law>)
                if (R == rule) z = Law::damping_ratio(std::get<R>(lists_).params, effective_mass);
        });
        return z;
    }

    double stiffness_of(std::size_t rule) const {
        double k = 0.0;
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            if (R == rule) k = law_t<R>::stiffness(std::get<R>(lists_).params);
        });
        return k;
    }

    std::size_t wall_offset(std::size_t rule) const {
        return wall_offsets_[rule];
    }

    /// Every pebble's summed compaction measure (of its positive overlaps) over the pairs of
    /// UsesCompaction laws.
    void overlap_sums(std::vector<double>& sum) const {
        sum.assign(a_.pebble_count(), 0.0);
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = law_t<R>;
            if constexpr (UsesCompaction<Law>) {
                const auto& L = std::get<R>(lists_);
                for (std::size_t k = 0; k < L.i.size(); ++k) {
                    const std::uint32_t i = L.i[k], j = L.j[k];
                    const Vec2 d =
                        a_.domain.minimum_image(a_.pebble_position[j] - a_.pebble_position[i]);
                    const double ri = a_.pebble_radius[i], rj = a_.pebble_radius[j];
                    const double ov = ri + rj - norm(d);
                    if (ov > 0.0) {
                        const double x = Law::compaction_measure(L.params, ov, ri, rj);
                        sum[i] += x;
                        sum[j] += x;
                    }
                }
            }
        });
    }
    void fill_compaction(ContactKinematics& kin, std::uint32_t i, std::uint32_t j,
                         const std::vector<double>& sum) const {
        if (overlap_budget_.empty() || sum.empty()) return;
        const auto over = [&](std::uint32_t p) {
            const double b = overlap_budget_[p];
            return b < 0.0 ? 0.0 : std::max(0.0, sum[p] - b);
        };
        kin.compaction_i = over(i);
        kin.compaction_j = over(j);
        kin.overlap_sum_i = sum[i];
        kin.overlap_sum_j = sum[j];
    }

    double effective_mass(std::uint32_t bi, std::uint32_t bj) const {
        const double inv = a_.body_inv_mass[bi] + a_.body_inv_mass[bj];
        if (inv > 0.0) return 1.0 / inv;
        const double mi = a_.body_mass[bi], mj = a_.body_mass[bj];
        return mi * mj / (mi + mj);
    }

    bool pair_kinematics(std::uint32_t i, std::uint32_t j, double reach,
                         ContactKinematics& kin) const {
        const Vec2 d = a_.domain.minimum_image(a_.pebble_position[j] - a_.pebble_position[i]);
        const double ri = a_.pebble_radius[i], rj = a_.pebble_radius[j];
        const double lim = ri + rj + reach;
        if (squared_norm(d) >= lim * lim) return false;
        kin.overlap = ri + rj - norm(d);
        kin.radius_i = ri;
        kin.radius_j = rj;
        kin.thickness = a_.thickness;
        kin.effective_mass = effective_mass(a_.pebble_body[i], a_.pebble_body[j]);
        return true;
    }

    /// The force loop of rule R. Periodic: bodies are wrapped only at builds, so the periodic
    /// image of each pair is fixed between builds and cached per pair.
    /// Single: every body is one pebble at its centroid (no offsets, body index = pebble index).
    template <std::size_t R, bool Periodic, bool Single>
    double evaluate_pairs(bool commit, double dt) {
        using Law = law_t<R>;
        using State = typename Law::State;
        auto& L = std::get<R>(lists_);
        const auto P = L.params;
        const std::uint32_t* ci = L.i.data();
        const std::uint32_t* cj = L.j.data();
        const double* meff = L.effective_mass.data();
        const State* state = L.state.data();
        // Force slots as columns: one thread writes only the force (read by for_each_contact),
        // several also the torques their gather needs.
        Vec2* out_force = pair_force_.data() + L.offset;
        double* out_torque_i = pair_torque_i_.data() + L.offset;
        double* out_torque_j = pair_torque_j_.data() + L.offset;
        // A committing pass updates history in place: each contact is read once, before its
        // own write, so this equals writing next and swapping. Other passes leave it untouched.
        State* const new_state = commit ? L.state.data() : L.next.data();
        const Vec2* pos = a_.pebble_position.data();
        const Vec2* off = a_.pebble_offset.data();
        const double* rad = a_.pebble_radius.data();
        const std::uint32_t* body = a_.pebble_body.data();
        const Vec2* vel = a_.body_velocity.data();
        const double* omega = a_.body_angular_velocity.data();
        const double thickness = a_.thickness;
        const std::uint8_t* image = L.image.data();
        const std::array<Vec2, 9> shift = image_shifts();
        // One thread: accumulate body loads in the loop itself (no gather pass). Several, lone
        // discs: each thread owns the bodies i of its run of pairs (pairs are sorted by i) and
        // accumulates into them directly; the few pairs whose j lies beyond its bodies leave j's
        // share in the slot, applied after the loop. Several, clumps: each contact writes only
        // its own slot, and gather() sums the slots per body.
        const bool direct = direct_accumulation_;
        const bool owned = Single && !direct;
        Vec2* force = a_.body_force.data();
        double* torque = a_.body_torque.data();
        return run_pair_ranges(
            L, direct, owned, commit,
            [&](std::size_t begin, std::size_t end, std::uint32_t owned_end,
                std::vector<std::uint32_t>* foreign, double& energy, std::size_t& contacts) {
                double e = 0.0;
                std::size_t active = 0;
                for (std::size_t k = begin; k < end; ++k) {
                    const std::uint32_t i = ci[k], j = cj[k];
                    Vec2 d = pos[j] - pos[i];
                    if constexpr (Periodic) {
                        if (image[k] != 4) d -= shift[image[k]]; // few pairs straddle the box
                    }
                    const double ri = rad[i], rj = rad[j];
                    const double lim = ri + rj + Law::reach(P, ri, rj);
                    const double dist2 = squared_norm(d);
                    if (dist2 >= lim * lim) {
                        if constexpr (HasStoredEnergy<Law>) {
                            // A contact dropped with energy in its springs (a broken bond) releases
                            // it: book it as dissipated so the energy balance closes.
                            if (commit && !detail::is_fresh(state[k])) {
                                ContactKinematics kin;
                                kin.overlap = ri + rj - std::sqrt(dist2);
                                kin.effective_mass = meff[k];
                                kin.radius_i = ri;
                                kin.radius_j = rj;
                                kin.thickness = thickness;
                                e += Law::stored_energy(P, state[k], kin);
                            }
                        }
                        new_state[k] = State{};
                        out_force[k] = Vec2{};
                        if (!direct) out_torque_i[k] = out_torque_j[k] = 0.0;
                        continue;
                    }
                    const double dist = std::sqrt(dist2);
                    const Vec2 nrm = dist > 0.0 ? (1.0 / dist) * d : Vec2{1.0, 0.0};
                    const Vec2 tan = perp(nrm);
                    const double overlap = ri + rj - dist;
                    const std::uint32_t bi = Single ? i : body[i], bj = Single ? j : body[j];
                    // Lever arms from the body centres to the contact point (mid-overlap).
                    const double li = ri - 0.5 * overlap, lj = rj - 0.5 * overlap;
                    Vec2 vrel = vel[bj] - vel[bi];
                    double spin_t = 0.0; // tangential velocity of the contact point from spins
                    Vec2 arm_i{}, arm_j{};
                    if constexpr (Single) {
                        // Arms along the normal: omega x arm = omega l t, and arm x f = l F_t.
                        spin_t = omega[bi] * li + omega[bj] * lj;
                    } else {
                        arm_i = off[i] + li * nrm;
                        arm_j = off[j] - lj * nrm;
                        vrel += cross(omega[bj], arm_j) - cross(omega[bi], arm_i);
                    }
                    ContactKinematics kin;
                    kin.overlap = overlap;
                    kin.overlap_rate = -dot(vrel, nrm);
                    kin.tangential_velocity = dot(vrel, tan) - spin_t;
                    kin.dt = dt;
                    kin.effective_mass = meff[k];
                    kin.radius_i = ri;
                    kin.radius_j = rj;
                    kin.thickness = thickness;
                    if constexpr (UsesCompaction<Law>) fill_compaction(kin, i, j, overlap_sum_);
                    const ContactResponse<State> res = Law::evaluate(P, state[k], kin);
                    new_state[k] = res.state;
                    const Vec2 f = res.tangential_force * tan - res.normal_force * nrm;
                    double ti, tj;
                    if constexpr (Single) {
                        ti = li * res.tangential_force;
                        tj = lj * res.tangential_force;
                    } else {
                        ti = cross(arm_i, f);
                        tj = -cross(arm_j, f);
                    }
                    out_force[k] = f;
                    if (direct) {
                        force[bi] += f;
                        force[bj] -= f;
                        torque[bi] += ti;
                        torque[bj] += tj;
                    } else if (owned) {
                        force[bi] += f;
                        torque[bi] += ti;
                        if (bj < owned_end) {
                            force[bj] -= f;
                            torque[bj] += tj;
                        } else {
                            out_torque_j[k] = tj;
                            foreign->push_back(std::uint32_t(k));
                        }
                    } else {
                        out_torque_i[k] = ti;
                        out_torque_j[k] = tj;
                    }
                    e += res.dissipated;
                    ++active;
                }
                energy = e;
                contacts = active;
            });
    }

    /// Shift of each periodic image, indexed as ContactList::image ((ix + 1) + 3 (iy + 1));
    /// image 4, the pair's own cell, is 0.
    std::array<Vec2, 9> image_shifts() const {
        const Vec2 box = a_.domain.size();
        std::array<Vec2, 9> shift{};
        for (int c = 0; c < 9; ++c)
            shift[std::size_t(c)] = {(c % 3 - 1) * box.x, (c / 3 - 1) * box.y};
        return shift;
    }

    /// The thread split both pair loops share. Each thread takes a contiguous run of rule R's
    /// pairs (one thread when direct) and calls range(begin, end, owned_end, foreign, energy,
    /// contacts). Owned: runs start at a new i, so that a thread owns the bodies i of its run;
    /// foreign is its list for pairs whose j lies at or beyond owned_end (j's share left in the
    /// slot), applied here after the region in thread order; null otherwise. Then the active
    /// count and, committing, the dissipation are booked. Returns the energy dissipated.
    template <class List, class Range>
    double run_pair_ranges(List& L, bool direct, bool owned, bool commit, Range&& range) {
        const std::size_t n = L.i.size();
        const std::uint32_t* ci = L.i.data();
        if (owned) {
            if (foreign_.size() < std::size_t(threads_)) foreign_.resize(std::size_t(threads_));
            for (auto& f : foreign_) f.clear();
        }
        std::array<double, 256> part_e{};
        std::array<std::size_t, 256> part_n{};
        std::exception_ptr error;
        const int nt = std::min(threads_, 256);
#pragma omp parallel num_threads(nt) if (!direct)
        {
#ifdef _OPENMP
            const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
#else
            const int tid = 0, nth = 1;
#endif
            std::size_t begin = n * std::size_t(tid) / std::size_t(nth);
            std::size_t end = n * std::size_t(tid + 1) / std::size_t(nth);
            if (owned) {
                while (begin > 0 && begin < n && ci[begin] == ci[begin - 1]) ++begin;
                while (end > 0 && end < n && ci[end] == ci[end - 1]) ++end;
            }
            const std::uint32_t owned_end =
                end < n ? ci[end] : std::numeric_limits<std::uint32_t>::max();
            std::vector<std::uint32_t>* foreign = owned ? &foreign_[std::size_t(tid)] : nullptr;
            // An exception may not leave an OpenMP region: keep the first, rethrow after it.
            try {
                range(begin, end, owned_end, foreign, part_e[std::size_t(tid)],
                      part_n[std::size_t(tid)]);
            } catch (...) {
#pragma omp critical(viscodem_force_error)
                if (!error) error = std::current_exception();
            }
        }
        if (error) std::rethrow_exception(error);
        if (owned) {
            const std::uint32_t* cj = L.j.data();
            const Vec2* out_force = pair_force_.data() + L.offset;
            const double* out_torque_j = pair_torque_j_.data() + L.offset;
            for (const auto& list : foreign_)
                for (const std::uint32_t k : list) {
                    a_.body_force[cj[k]] -= out_force[k];
                    a_.body_torque[cj[k]] += out_torque_j[k];
                }
        }
        double e = 0.0;
        std::size_t active = 0;
        for (int t = 0; t < nt; ++t) {
            e += part_e[std::size_t(t)];
            active += part_n[std::size_t(t)];
        }
        L.active = active;
        if (commit) L.dissipated += e;
        return e;
    }

    /// Columns of pass (1) of evaluate_lone_disc_pairs, one block of pairs: one base address,
    /// so that the gather loop keeps its pointers in registers.
    static constexpr std::size_t lane_block = 128;
    enum LaneColumn : std::size_t { c_dx, c_dy, c_dvx, c_dvy, c_wi, c_wj, c_ri, c_rj, c_count };
    using LaneColumns = double[c_count][lane_block];

    /// Pass (1) of evaluate_lone_disc_pairs. Kept scalar: vectorized, it becomes gather
    /// instructions, which on the machine measured (AMD Zen 5) are slower than scalar loads.
    template <bool Periodic>
    VISCODEM_SCALAR_LOOP static void
    gather_pair_columns(std::size_t k0, std::size_t m, const std::uint32_t* ci,
                        const std::uint32_t* cj, const std::uint8_t* image, const Vec2* pos,
                        const Vec2* vel, const double* omega, const double* rad, const Vec2* shift,
                        LaneColumns& col) {
        for (std::size_t q = 0; q < m; ++q) {
            const std::size_t k = k0 + q;
            const std::uint32_t i = ci[k], j = cj[k];
            double ddx = pos[j].x - pos[i].x, ddy = pos[j].y - pos[i].y;
            if constexpr (Periodic) {
                if (image[k] != 4) { // few pairs straddle the box
                    ddx -= shift[image[k]].x;
                    ddy -= shift[image[k]].y;
                }
            }
            col[c_dx][q] = ddx;
            col[c_dy][q] = ddy;
            col[c_dvx][q] = vel[j].x - vel[i].x;
            col[c_dvy][q] = vel[j].y - vel[i].y;
            col[c_wi][q] = omega[i];
            col[c_wj][q] = omega[j];
            col[c_ri][q] = rad[i];
            col[c_rj][q] = rad[j];
        }
    }

    /// evaluate_pairs<R, Periodic, true> for a law with evaluate_lane (concepts.hpp). One
    /// contact evaluated alone is a chain of dependent latencies (loads, root, division, law,
    /// store) that the core overlaps for only a few contacts at a time; in blocks, the law runs
    /// on columns several contacts per instruction, and only the gather of neighbour data and the
    /// sums into bodies (pairs sorted by i share their i, so they cannot vectorize) stay scalar.
    /// Results equal evaluate_pairs' to round-off. Threads as there: each owns the bodies i of
    /// its run of pairs.
    template <std::size_t R, bool Periodic>
    double evaluate_lone_disc_pairs(bool commit, double dt) {
        const bool direct = direct_accumulation_;
        return run_pair_ranges(std::get<R>(lists_), direct, !direct, commit,
                               [&](std::size_t begin, std::size_t end, std::uint32_t owned_end,
                                   std::vector<std::uint32_t>* foreign, double& energy,
                                   std::size_t& contacts) {
                                   lone_disc_range<R, Periodic>(begin, end, commit, dt, owned_end,
                                                                foreign, energy, contacts);
                               });
    }

    /// Pairs [begin, end) of rule R for evaluate_lone_disc_pairs, outside the OpenMP region:
    /// GCC 12 leaves an `omp simd` loop scalar inside an outlined parallel body. `foreign`
    /// null: one thread, every body summed here; else pairs whose j is at or beyond owned_end
    /// leave j's share in the slot and are listed.
    template <std::size_t R, bool Periodic>
    void lone_disc_range(std::size_t begin, std::size_t end, bool commit, double dt,
                         std::uint32_t owned_end, std::vector<std::uint32_t>* foreign,
                         double& energy, std::size_t& contacts) {
        using Law = law_t<R>;
        using State = typename Law::State;
        auto& L = std::get<R>(lists_);
        const auto P = L.params;
        const std::uint32_t* ci = L.i.data();
        const std::uint32_t* cj = L.j.data();
        const double* meff = L.effective_mass.data();
        const State* state = L.state.data();
        Vec2* out_force = pair_force_.data() + L.offset;
        double* out_torque_j = pair_torque_j_.data() + L.offset;
        // A committing pass updates history in place (each lane reads its state, then writes).
        State* const new_state = commit ? L.state.data() : L.next.data();
        const Vec2* pos = a_.pebble_position.data();
        const double* rad = a_.pebble_radius.data();
        const Vec2* vel = a_.body_velocity.data();
        const double* omega = a_.body_angular_velocity.data();
        Vec2* force = a_.body_force.data();
        double* torque = a_.body_torque.data();
        const double thickness = a_.thickness;
        const std::uint8_t* image = L.image.data();
        const std::array<Vec2, 9> shift = image_shifts();
        // Per block: (1) gather the pairs' relative geometry and motion into columns (scalar
        // loads, with the periodic shift), (2) the law on the columns under `omp simd`, every
        // branch a select, (3) sum the forces into the bodies.
        constexpr std::size_t block = lane_block;
        alignas(64) LaneColumns col;
        const double *dx = col[c_dx], *dy = col[c_dy], *dvx = col[c_dvx], *dvy = col[c_dvy];
        const double *wi = col[c_wi], *wj = col[c_wj], *r_i = col[c_ri], *r_j = col[c_rj];
        alignas(64) double fx[block], fy[block], tq_i[block], tq_j[block];
        double e = 0.0;
        std::size_t active = 0;
        for (std::size_t k0 = begin; k0 < end; k0 += block) {
            const std::size_t m = std::min(block, end - k0);
            gather_pair_columns<Periodic>(k0, m, ci, cj, image, pos, vel, omega, rad, shift.data(),
                                          col);
            const double* mk = meff + k0;
            const State* sk = state + k0;
            State* nk = new_state + k0;
#pragma omp simd reduction(+ : e, active)
            for (std::size_t q = 0; q < m; ++q) {
                const double ri = r_i[q], rj = r_j[q];
                const double lim = ri + rj + Law::reach(P, ri, rj);
                const double dist2 = dx[q] * dx[q] + dy[q] * dy[q];
                const bool touching = dist2 < lim * lim;
                const bool apart = dist2 > 0.0;
                const double dist = std::sqrt(dist2);
                // 1/dist as dist/dist2: the division runs beside the root, not after it.
                const double inv = dist * (1.0 / (apart ? dist2 : 1.0));
                const double nx = apart ? dx[q] * inv : 1.0, ny = apart ? dy[q] * inv : 0.0;
                const double overlap = ri + rj - dist;
                const double li = ri - 0.5 * overlap, lj = rj - 0.5 * overlap;
                ContactKinematics kin;
                kin.overlap = overlap;
                kin.overlap_rate = -(dvx[q] * nx + dvy[q] * ny);
                // t = perp(n) = (-n_y, n_x); arms along n: omega x arm = omega l t.
                kin.tangential_velocity = nx * dvy[q] - ny * dvx[q] - (wi[q] * li + wj[q] * lj);
                kin.dt = dt;
                kin.effective_mass = mk[q];
                kin.radius_i = ri;
                kin.radius_j = rj;
                kin.thickness = thickness;
                double de = 0.0;
                if constexpr (HasStoredEnergy<Law>) {
                    // A contact dropped with energy in its springs releases it (as in
                    // evaluate_pairs; read before the lane overwrites the state).
                    if (commit && !touching) de = Law::stored_energy(P, sk[q], kin);
                }
                const LaneResponse res = Law::evaluate_lane(P, sk[q], kin, touching, nk[q]);
                const double fn = res.normal_force, ft = res.tangential_force;
                fx[q] = -ft * ny - fn * nx;
                fy[q] = ft * nx - fn * ny;
                tq_i[q] = li * ft;
                tq_j[q] = lj * ft;
                e += de + res.dissipated;
                active += touching ? 1 : 0;
            }
            for (std::size_t q = 0; q < m; ++q) {
                const std::size_t k = k0 + q;
                const std::uint32_t i = ci[k], j = cj[k];
                const Vec2 f{fx[q], fy[q]};
                out_force[k] = f;
                force[i] += f;
                torque[i] += tq_i[q];
                if (!foreign) {
                    force[j] -= f;
                    torque[j] += tq_j[q];
                    continue;
                }
                if (j < owned_end) {
                    force[j] -= f;
                    torque[j] += tq_j[q];
                } else { // torque slots are read only here, as with one thread
                    out_torque_j[k] = tq_j[q];
                    foreign->push_back(std::uint32_t(k));
                }
            }
        }
        energy = e;
        contacts = active;
    }

    /// Per-pair caches: effective masses from the current body masses (mass scaling changes
    /// them) and periodic images from the current positions.
    void refresh_effective_masses() {
        direct_accumulation_ = threads_ == 1 || pair_force_.size() < 4096;
        for_each_rule([&](auto r) {
            auto& L = std::get<decltype(r)::value>(lists_);
            L.effective_mass.resize(L.i.size());
            L.image.assign(L.i.size(), 4);
            const Vec2 box = a_.domain.size();
            for (std::size_t k = 0; k < L.i.size(); ++k) {
                L.effective_mass[k] =
                    effective_mass(a_.pebble_body[L.i[k]], a_.pebble_body[L.j[k]]);
                const Vec2 d = a_.pebble_position[L.j[k]] - a_.pebble_position[L.i[k]];
                const int ix = a_.domain.periodic_x ? int(std::nearbyint(d.x / box.x)) : 0;
                const int iy = a_.domain.periodic_y ? int(std::nearbyint(d.y / box.y)) : 0;
                L.image[k] = static_cast<std::uint8_t>((ix + 1) + 3 * (iy + 1));
            }
        });
    }

    template <std::size_t R>
    double evaluate_walls(bool commit, double dt) {
        using Law = law_t<R>;
        using State = typename Law::State;
        auto& L = std::get<R>(lists_);
        const auto& P = L.params;
        double e = 0.0;
        std::size_t active = 0;
        ContactForce* out = wall_forces_.data() + wall_offset(R);
        for (std::size_t k = 0; k < L.wall_pebble.size(); ++k) {
            const auto p = L.wall_pebble[k];
            Wall& w = a_.walls[L.wall_index[k]];
            const Vec2 x = a_.pebble_position[p];
            const Vec2 d = closest_point_on_segment(w.a, w.b, x) - x;
            const double r = a_.pebble_radius[p];
            const double lim = r + Law::reach(P, r, 0.0);
            const double dist2 = squared_norm(d);
            if (dist2 >= lim * lim) {
                if constexpr (HasStoredEnergy<Law>) {
                    if (commit && !detail::is_fresh(L.wall_state[k])) {
                        ContactKinematics kin;
                        kin.overlap = r - std::sqrt(dist2);
                        kin.effective_mass = a_.body_mass[a_.pebble_body[p]];
                        kin.radius_i = r;
                        kin.thickness = a_.thickness;
                        e += Law::stored_energy(P, L.wall_state[k], kin);
                    }
                }
                L.wall_next[k] = State{};
                out[k] = ContactForce{};
                continue;
            }
            const double dist = std::sqrt(dist2);
            const Vec2 nrm = dist > 0.0 ? d / dist : Vec2{1.0, 0.0};
            const Vec2 tan = perp(nrm);
            const double overlap = r - dist;
            const auto b = a_.pebble_body[p];
            const Vec2 arm = a_.pebble_offset[p] + (r - 0.5 * overlap) * nrm;
            const Vec2 vrel =
                w.velocity - (a_.body_velocity[b] + cross(a_.body_angular_velocity[b], arm));
            ContactKinematics kin;
            kin.overlap = overlap;
            kin.overlap_rate = -dot(vrel, nrm);
            kin.tangential_velocity = dot(vrel, tan);
            kin.dt = dt;
            kin.effective_mass = a_.body_mass[b];
            kin.radius_i = r;
            kin.radius_j = 0.0;
            kin.thickness = a_.thickness;
            const ContactResponse<State> res = Law::evaluate(P, L.wall_state[k], kin);
            L.wall_next[k] = res.state;
            const Vec2 f = res.tangential_force * tan - res.normal_force * nrm;
            out[k] = ContactForce{f, cross(arm, f), 0.0};
            a_.body_force[b] += f;
            a_.body_torque[b] += cross(arm, f);
            w.force -= f;
            w.contact_stiffness += Law::stiffness(P);
            ++w.contact_count;
            e += res.dissipated;
            ++active;
        }
        L.active += active;
        if (commit) {
            L.wall_state.swap(L.wall_next);
            L.dissipated += e;
        }
        return e;
    }

    void gather() {
        const std::size_t nb = a_.body_count();
        const Vec2* rec_force = pair_force_.data();
        const double* rec_torque_i = pair_torque_i_.data();
        const double* rec_torque_j = pair_torque_j_.data();
        const std::uint32_t* start = gather_start_.data();
        const std::uint32_t* entry = gather_entry_.data();
        Vec2* force = a_.body_force.data();
        double* torque = a_.body_torque.data();
#pragma omp parallel for schedule(static) num_threads(threads_) if (nb > 4096 && threads_ > 1)
        for (std::size_t b = 0; b < nb; ++b) {
            Vec2 f{};
            double t = 0.0;
            for (std::uint32_t e = start[b]; e < start[b + 1]; ++e) {
                const std::uint32_t slot = entry[e] >> 1;
                if (entry[e] & 1u) {
                    f -= rec_force[slot];
                    t += rec_torque_j[slot];
                } else {
                    f += rec_force[slot];
                    t += rec_torque_i[slot];
                }
            }
            force[b] = f;
            torque[b] = t;
        }
    }

    /// Pebbles follow their bodies; true when the largest displacement since the last build
    /// exceeds half the skin. Bodies are wrapped into a periodic box only at builds, so a plain
    /// difference to the reference is the displacement. One pass for lone discs.
    bool refresh_pebbles_and_check_skin() {
        const double lim2 = 0.25 * skin_ * skin_;
        const std::size_t n = a_.pebble_count();
        const Vec2* ref = reference_.data();
        Vec2* pos = a_.pebble_position.data();
        double worst = 0.0;
        if (a_.all_single_pebble_bodies()) {
            const Vec2* body = a_.body_position.data();
            const std::ptrdiff_t m = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) reduction(max                                            \
                                                    : worst)                                       \
    num_threads(threads_) if (threads_ > 1 && n > detail::parallel_bodies)
            for (std::ptrdiff_t p = 0; p < m; ++p) {
                pos[p] = body[p];
                worst = std::max(worst, squared_norm(body[p] - ref[p]));
            }
        } else {
            a_.update_pebbles();
            for (std::size_t p = 0; p < n; ++p)
                worst = std::max(worst, squared_norm(pos[p] - ref[p]));
        }
        if (rebuild_requested_ || worst > lim2) return true;
        for (std::size_t w = 0; w < a_.walls.size(); ++w)
            if (squared_norm(a_.walls[w].displacement - wall_reference_[w]) > lim2) return true;
        return false;
    }

    template <class Law>
    static void
    merge_history(const std::vector<std::uint32_t>& oi, const std::vector<std::uint32_t>& oj,
                  const std::vector<typename Law::State>& os, const std::vector<std::uint32_t>& ni,
                  const std::vector<std::uint32_t>& nj, std::vector<typename Law::State>& ns) {
        ns.assign(ni.size(), typename Law::State{});
        std::size_t o = 0;
        for (std::size_t k = 0; k < ni.size(); ++k) {
            const auto key = detail::pair_key(ni[k], nj[k]);
            while (o < oi.size() && detail::pair_key(oi[o], oj[o]) < key) ++o;
            if (o < oi.size() && detail::pair_key(oi[o], oj[o]) == key) ns[k] = os[o];
        }
    }

    /// Body -> force slots (CSR), in slot order so the gather streams.
    void build_gather_index() {
        const std::size_t nb = a_.body_count();
        gather_start_.assign(nb + 1, 0);
        for_each_rule([&](auto r) {
            const auto& L = std::get<decltype(r)::value>(lists_);
            for (std::size_t k = 0; k < L.i.size(); ++k) {
                ++gather_start_[a_.pebble_body[L.i[k]] + 1];
                ++gather_start_[a_.pebble_body[L.j[k]] + 1];
            }
        });
        for (std::size_t b = 0; b < nb; ++b) gather_start_[b + 1] += gather_start_[b];
        gather_entry_.resize(gather_start_[nb]);
        std::vector<std::uint32_t> fill(gather_start_.begin(), gather_start_.end() - 1);
        for_each_rule([&](auto r) {
            const auto& L = std::get<decltype(r)::value>(lists_);
            for (std::size_t k = 0; k < L.i.size(); ++k) {
                const auto slot = static_cast<std::uint32_t>(L.offset + k);
                gather_entry_[fill[a_.pebble_body[L.i[k]]]++] = slot << 1;
                gather_entry_[fill[a_.pebble_body[L.j[k]]]++] = (slot << 1) | 1u;
            }
        });
    }

    void rebuild() {
        rebuild_requested_ = false;
        if (a_.domain.any_periodic()) {
            for (auto& x : a_.body_position) x = a_.domain.wrap(x);
            a_.update_pebbles();
        }
        // The widest reach any rule may have, for the grid.
        double r_max = 0.0;
        for (double r : a_.pebble_radius) r_max = std::max(r_max, r);
        double reach_max = 0.0;
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            reach_max =
                std::max(reach_max, law_t<R>::reach(std::get<R>(lists_).params, r_max, r_max));
            reach_max =
                std::max(reach_max, law_t<R>::reach(std::get<R>(lists_).params, r_max, 0.0));
        });
        grid_.find_pairs(a_.pebble_position, a_.pebble_radius, a_.pebble_body, a_.domain,
                         reach_max + skin_, pairs_);
        find_wall_pairs(a_.pebble_position, a_.pebble_radius, a_.walls, reach_max + skin_,
                        wall_pairs_);

        // Classify by rule; keep each rule's own cut-off (its reach + skin).
        pair_rule_.resize(pairs_.size());
        for (std::size_t k = 0; k < pairs_.size(); ++k)
            pair_rule_[k] = law_set::table[a_.pebble_phase[pairs_[k].i] * phase::max_phases +
                                           a_.pebble_phase[pairs_[k].j]];
        wall_rule_.resize(wall_pairs_.size());
        for (std::size_t k = 0; k < wall_pairs_.size(); ++k)
            wall_rule_[k] =
                law_set::table[a_.pebble_phase[wall_pairs_[k].pebble] * phase::max_phases +
                               a_.walls[wall_pairs_[k].wall].phase];
        std::size_t pair_total = 0, wall_total = 0;
        for_each_rule([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = law_t<R>;
            auto& L = std::get<R>(lists_);
            std::vector<std::uint32_t> ni, nj;
            for (std::size_t k = 0; k < pairs_.size(); ++k) {
                if (pair_rule_[k] != int(R)) continue;
                const auto i = pairs_[k].i, j = pairs_[k].j;
                const double cut = a_.pebble_radius[i] + a_.pebble_radius[j] +
                                   Law::reach(L.params, a_.pebble_radius[i], a_.pebble_radius[j]) +
                                   skin_;
                const Vec2 d =
                    a_.domain.minimum_image(a_.pebble_position[j] - a_.pebble_position[i]);
                if (squared_norm(d) < cut * cut) {
                    ni.push_back(i);
                    nj.push_back(j);
                }
            }
            merge_history<Law>(L.i, L.j, L.state, ni, nj, L.next);
            L.i.swap(ni);
            L.j.swap(nj);
            L.state.swap(L.next);
            L.next.resize(L.i.size());
            L.offset = pair_total;
            pair_total += L.i.size();

            std::vector<std::uint32_t> wp, ww;
            for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
                if (wall_rule_[k] != int(R)) continue;
                const auto p = wall_pairs_[k].pebble;
                const Wall& w = a_.walls[wall_pairs_[k].wall];
                const double cut =
                    a_.pebble_radius[p] + Law::reach(L.params, a_.pebble_radius[p], 0.0) + skin_;
                if (squared_norm(closest_point_on_segment(w.a, w.b, a_.pebble_position[p]) -
                                 a_.pebble_position[p]) < cut * cut) {
                    wp.push_back(p);
                    ww.push_back(wall_pairs_[k].wall);
                }
            }
            merge_history<Law>(L.wall_pebble, L.wall_index, L.wall_state, wp, ww, L.wall_next);
            L.wall_pebble.swap(wp);
            L.wall_index.swap(ww);
            L.wall_state.swap(L.wall_next);
            L.wall_next.resize(L.wall_pebble.size());
            wall_offsets_[R] = wall_total;
            wall_total += L.wall_pebble.size();
        });
        pair_force_.assign(pair_total, Vec2{});
        pair_torque_i_.assign(pair_total, 0.0);
        pair_torque_j_.assign(pair_total, 0.0);
        wall_forces_.assign(wall_total, ContactForce{});

        build_gather_index();

        refresh_effective_masses();
        reference_ = a_.pebble_position;
        wall_reference_.resize(a_.walls.size());
        for (std::size_t w = 0; w < a_.walls.size(); ++w)
            wall_reference_[w] = a_.walls[w].displacement;
        if (builds_ > 0) {
            std::vector<double> dt_body = body_critical_time_steps();
            // A body's step depends on its partners' masses (damping ratios): recomputed after
            // a rescaling.
            if (settings_.mass_rescaling_safety > 0.0 && rescale_masses_for_time_step(dt_body))
                dt_body = body_critical_time_steps();
            dt_crit_ = std::numeric_limits<double>::infinity();
            for (double d : dt_body) dt_crit_ = std::min(dt_crit_, d);
            if (settings_.auto_time_step)
                pending_time_step_ = automatic_time_step(true); // from the next step on
            else
                refuse_supercritical_after_rebuild();
        }
        ++builds_;
    }

    /// fraction x min(dt_crit, the step limits of the laws in use), capped (AutoTimeStep::step).
    /// Refused where it is not positive or below min_step: input_error before a run,
    /// instability_error at a rebuild within one.
    double automatic_time_step(bool running) const {
        const AutoTimeStep& a = *settings_.auto_time_step;
        const double law_limit = guard_.law_step_limit(*this);
        const double dt = a.step(dt_crit_, law_limit);
        if (dt > 0.0 && dt >= a.min_step) return dt;
        const std::string why =
            dt > 0.0
                ? detail::concat("dt = fraction ", a.fraction, " x dt_crit ", dt_crit_, " s = ", dt,
                                 " s is below auto_time_step.min_step = ", a.min_step, " s")
                : detail::concat("dt_crit = ", dt_crit_, " s and the laws' step limit ", law_limit,
                                 " s give no finite step: set "
                                 "auto_time_step.max_step [s]");
        if (running)
            throw instability_error(detail::concat(
                "automatic time step at the neighbour rebuild at step ", step_, " (t = ", time_,
                " s): ", why, "; new contacts are stiffer or bodies lighter than expected"));
        throw input_error(detail::concat("automatic time step: ", why));
    }

    /// Takes `dt` from the next step on. Leapfrog keeps v(n + 1/2) = v(n) + a(n) dt_old / 2
    /// beside x(n); the step after it needs v(n) + a(n) dt / 2, so the difference of half steps
    /// is kicked in with the last forces, a(n) (still in the bodies): the variable-step central
    /// difference, second order, and the whole-step kinetic energy the run guard books is
    /// unchanged. Before the first step the given velocity is v(1/2) of the new dt, as always.
    void adopt_time_step(double dt) {
        const double old = settings_.time_step;
        if (dt == old) return;
        settings_.time_step = dt;
        if constexpr (requires { Integrator::velocities_at_half_steps; }) {
            if (Integrator::velocities_at_half_steps && step_ > 0)
                detail::kick(a_, 0.5 * (dt - old), threads_);
        }
    }

    /// True when a body was made heavier (Settings::mass_rescaling_safety).
    bool rescale_masses_for_time_step(const std::vector<double>& dt_body) {
        const double target = settings_.time_step / settings_.mass_rescaling_safety;
        bool changed = false;
        for (std::size_t b = 0; b < a_.body_count(); ++b) {
            if (a_.is_kinematic(b) || !(dt_body[b] < target)) continue;
            const double f = (target / dt_body[b]) * (target / dt_body[b]);
            const double ke = 0.5 * a_.body_mass[b] * squared_norm(a_.body_velocity[b]) +
                              0.5 * a_.body_inertia[b] * a_.body_angular_velocity[b] *
                                  a_.body_angular_velocity[b];
            a_.scale_body_mass(b, f);
            a_.body_velocity[b] = (1.0 / f) * a_.body_velocity[b];
            a_.body_angular_velocity[b] /= f;
            ledger_.mass_rescaling += ke * (1.0 - 1.0 / f);
            ++mass_rescalings_;
            changed = true;
        }
        if (changed) refresh_effective_masses();
        return changed;
    }

    /// New candidates can be stiffer than those the time step was chosen for (a grain meeting
    /// a grain after the bitumen between them flowed away, on a mass scaled for the bitumen):
    /// such a run would blow up within a few hundred steps, or, worse, ring without blowing up.
    void refuse_supercritical_after_rebuild() const {
        if (settings_.time_step > dt_crit_)
            throw instability_error(detail::concat(
                "time step above critical after the neighbour rebuild at step ", step_,
                " (t = ", time_, " s): dt = ", settings_.time_step, " s, dt_crit = ", dt_crit_,
                " s (dt/dt_crit = ", settings_.time_step / dt_crit_,
                "); new contacts are stiffer or bodies lighter than at the start: reduce the time "
                "step or scale the masses for the contacts that form"));
    }

    void check_phase_coverage() {
        std::array<bool, phase::max_phases> present{};
        for (auto p : a_.pebble_phase) {
            if (p >= phase::max_phases)
                throw input_error(detail::concat("pebble phase id ", int(p), " is not below ",
                                                 phase::max_phases));
            present[p] = true;
        }
        std::array<bool, phase::max_phases> wall_present{};
        for (const auto& w : a_.walls) {
            if (w.phase >= phase::max_phases)
                throw input_error(detail::concat("wall phase id ", int(w.phase), " is not below ",
                                                 phase::max_phases));
            wall_present[w.phase] = true;
        }
        for (int x = 0; x < phase::max_phases; ++x)
            for (int y = 0; y < phase::max_phases; ++y) {
                const bool used = (present[x] && present[y]) || (present[x] && wall_present[y]);
                if (used && law_set::table[x * phase::max_phases + y] < 0)
                    throw input_error(detail::concat("no contact rule covers the phase pair (",
                                                     phase::name(PhaseId(x)), " ", x, ", ",
                                                     phase::name(PhaseId(y)), " ", y, ")"));
            }
        for (int x = 0; x < phase::max_phases; ++x) {
            double k = 0.0;
            for (int y = 0; y < phase::max_phases; ++y) {
                const int r = law_set::table[x * phase::max_phases + y];
                if (r >= 0 && (present[y] || wall_present[y]))
                    k = std::max(k, stiffness_of(std::size_t(r)));
            }
            phase_stiffness_[x] = k;
        }
    }

    void check_initial_overlaps() const {
        for_each_contact([&](const ContactView& c) {
            const double r = c.is_wall ? a_.pebble_radius[c.i]
                                       : std::min(a_.pebble_radius[c.i], a_.pebble_radius[c.j]);
            if (c.overlap > settings_.max_initial_overlap * r)
                throw input_error(detail::concat(
                    "initial overlap of pebble ", c.i, c.is_wall ? " with wall " : " with pebble ",
                    c.j, " is ", c.overlap, " m = ", c.overlap / r,
                    " of the smaller radius, above max_initial_overlap = ",
                    settings_.max_initial_overlap));
        });
    }

    void refuse_supercritical() const {
        if (settings_.time_step > dt_crit_)
            throw input_error(detail::concat(
                "time_step ", settings_.time_step, " s is above the critical time step ", dt_crit_,
                " s (dt/dt_crit = ", settings_.time_step / dt_crit_,
                "): reduce it, soften the contacts or scale the masses"));
        guard_.refuse_law_limits(*this, false);
    }

    /// Pebble-wall contacts are measured without periodic images, so a wall in a periodic box
    /// would lose the pebbles that cross the seam: refused rather than wrong.
    void refuse_periodic_walls() const {
        if (a_.domain.any_periodic() && !a_.walls.empty())
            throw input_error(
                detail::concat("walls are not supported in a periodic box (", a_.walls.size(),
                               " walls given): wall contacts do not see periodic images"));
    }

    /// Walls added to the assembly after construction join at the next force pass.
    void adopt_new_walls() {
        for (const auto& w : a_.walls) w.validate();
        refuse_periodic_walls();
        check_phase_coverage();
        rebuild();
        guard_.restart_books();
    }

    void begin_run(std::size_t steps) {
        if (a_.walls.size() != wall_reference_.size()) adopt_new_walls();
        refresh_effective_masses();
        dt_crit_ = critical_time_step();
        if (settings_.auto_time_step) {
            pending_time_step_ = 0.0;
            adopt_time_step(automatic_time_step(false));
        }
        refuse_supercritical();
        guard_.restart_books();
        if (settings_.log) {
            *settings_.log << "viscodem: ";
            if (steps == std::numeric_limits<std::size_t>::max()) // run_until without a bound
                *settings_.log << "a run of " << Integrator::name << " until its stop";
            else
                *settings_.log << steps << " steps of " << Integrator::name;
            *settings_.log << ", dt = " << settings_.time_step << " s, dt_crit = " << dt_crit_
                           << " s, dt/dt_crit = " << settings_.time_step / dt_crit_;
            if (settings_.auto_time_step)
                *settings_.log << " (automatic: fraction " << settings_.auto_time_step->fraction
                               << ", renewed at neighbour rebuilds)";
            *settings_.log << ", " << a_.body_count() << " bodies, " << threads_ << " thread(s)\n";
        }
    }

    Assembly a_;
    Settings settings_;
    Integrator integrator_;
    Boundary boundary_;
    Damping damping_;
    RunGuard guard_;
    typename detail::contact_lists<rules>::type lists_;
    /// Per pebble: the summed overlap it may have with partners of UsesCompaction laws (< 0:
    /// no budget); empty: none set. And the sums of the last force pass.
    std::vector<double> overlap_budget_, overlap_sum_;
    std::array<std::size_t, rule_count> wall_offsets_{};
    std::array<double, phase::max_phases> phase_stiffness_{};
    std::vector<Vec2> pair_force_;                      ///< per pair slot, force on pebble i
    std::vector<double> pair_torque_i_, pair_torque_j_; ///< per pair slot, filled when gathering
    std::vector<std::vector<std::uint32_t>> foreign_; ///< per thread: pairs whose j it does not own
    std::vector<ContactForce> wall_forces_;
    std::vector<Vec2> wall_force_committed_; ///< each wall's force at the last commit (its work)
    std::vector<std::uint32_t> gather_start_, gather_entry_;
    std::vector<PebblePair> pairs_;
    std::vector<PebbleWallPair> wall_pairs_;
    std::vector<int> pair_rule_, wall_rule_;
    std::vector<Vec2> reference_, wall_reference_;
    CellGrid grid_;
    EnergyLedger ledger_;
    double skin_ = 0.0;
    double dt_crit_ = 0.0;
    /// The automatic step a rebuild within the current step found; 0: none.
    double pending_time_step_ = 0.0;
    std::size_t mass_rescalings_ = 0;
    double time_ = 0.0;
    std::size_t step_ = 0;
    std::size_t builds_ = 0;
    int threads_ = 1;
    bool rebuild_requested_ = false;
    bool direct_accumulation_ = true;
};

} // namespace viscodem
