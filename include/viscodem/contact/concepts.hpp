#pragma once
// The ContactLaw concept: what the engine asks of a law, written down before any law.
//
// A law is a type with
//   Params                    its parameters (one value per dispatch rule),
//   State                     small, trivially copyable per-contact history (default = fresh),
//   evaluate(params, state, kinematics) -> ContactResponse<State>
//                             pure: the force now, the *next* state and the energy dissipated
//                             this step; the engine commits next states after the force pass,
//   stiffness(params)         the stiffest instantaneous path [N/m] (time step, servo gain),
//   reach(params, r_i, r_j)   how far beyond touching the law acts [m] (0 for contact laws),
//   validate(params)          throws input_error naming a bad parameter and its value.
// Optionally: stored_energy(params, state, kinematics) [J] for energy balances,
//   time_step_limit(params) [s] where the law's own update has a step limit (HasTimeStepLimit),
//   evaluate_lane(params, state, kinematics, keep, next) -> LaneResponse
//                             evaluate() for lone-disc force loops that run several contacts per
//                             instruction (`omp simd`): no calls, loops or throws; writes the next
//                             state into `next` field by field (fresh when !keep) and returns the
//                             forces and dissipation (0 when !keep). The engine books
//                             stored_energy() of every pair beyond reach on a commit, so a lane
//                             law's stored_energy must be 0 for a fresh state. A law derived
//                             from one with evaluate_lane inherits it: override both or neither.
// To be saved and restored (io/sample_file.hpp), a State lists its fields once, for the writer
// and the reader alike:
//   template <class Archive>
//   void serialize(Archive& ar) { ar("tangential_spring_force", tangential_spring_force); }
// Fields are doubles, bools, integers, enums, Vec2, std::array of those, or nested types with a
// serialize hook of their own (Sum's two states). The names go into the file, so a file written
// with other laws is refused by name instead of being read as the wrong bytes.
#include <concepts>
#include <string_view>
#include <type_traits>

/// Laws' evaluate() runs once per contact per step inside the force loop: inline it there.
#if defined(__GNUC__)
#define VISCODEM_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define VISCODEM_ALWAYS_INLINE inline
#endif

namespace viscodem {

/// Geometry and relative motion of one contact, in its own frame: n points from pebble i to
/// pebble j (or to the wall), t = perp(n).
struct ContactKinematics {
    double overlap = 0.0;             ///< r_i + r_j - distance [m]; negative: a gap
    double overlap_rate = 0.0;        ///< d(overlap)/dt = -(v_j - v_i).n at the contact [m/s]
    double tangential_velocity = 0.0; ///< (v_j - v_i).t at the contact point [m/s]
    double dt = 0.0;                  ///< time since the committed state [s] (0: setup evaluation)
    double effective_mass = 0.0;      ///< m_i m_j / (m_i + m_j); against a wall m_i [kg]
    double radius_i = 0.0;            ///< [m]
    double radius_j = 0.0;            ///< [m]; 0 for a wall
    double thickness = 1.0;           ///< out-of-plane thickness t [m]
    /// For laws that use it (UsesCompaction): how far each pebble's summed compaction measure
    /// with its partners in such laws exceeds its budget (the law's unit: ExcludedVolume's is a
    /// shared area [m^2]), >= 0 (0 without a budget), and that sum. Filled for pebble pairs only
    /// (walls: 0).
    double compaction_i = 0.0, compaction_j = 0.0;
    double overlap_sum_i = 0.0, overlap_sum_j = 0.0;
};

/// What a law returns. normal_force > 0 pushes the pebbles apart; tangential_force is the force
/// on pebble i along +t (pebble j gets the opposite), i.e. it resists the relative slip.
template <class State>
struct ContactResponse {
    double normal_force = 0.0;     ///< [N]
    double tangential_force = 0.0; ///< [N]
    State state{};                 ///< the state to commit after this step
    double dissipated = 0.0;       ///< energy dissipated this step [J], >= 0
};

/// evaluate_lane()'s answer: ContactResponse without the state, which the law stores itself. GCC
/// 12 does not vectorize a loop that copies a State as a whole, only one that stores its fields.
struct LaneResponse {
    double normal_force = 0.0;     ///< [N]
    double tangential_force = 0.0; ///< [N]
    double dissipated = 0.0;       ///< [J]
};

namespace detail {
template <class L>
concept has_params_and_state = requires {
    typename L::Params;
    typename L::State;
}
&&std::is_trivially_copyable_v<typename L::State>&& std::default_initializable<typename L::State>;

template <class L>
concept has_evaluate = requires(const typename L::Params& p, const typename L::State& s,
                                const ContactKinematics& k) {
    { L::evaluate(p, s, k) } -> std::same_as<ContactResponse<typename L::State>>;
};

template <class L>
concept has_stiffness_and_reach = requires(const typename L::Params& p, double r) {
    { L::stiffness(p) } -> std::convertible_to<double>;
    { L::reach(p, r, r) } -> std::convertible_to<double>;
    L::validate(p);
};
} // namespace detail

template <class L>
concept ContactLaw = detail::has_params_and_state<L> && detail::has_evaluate<L> &&
    detail::has_stiffness_and_reach<L>;

template <class L>
concept HasStoredEnergy = ContactLaw<L> &&
    requires(const typename L::Params& p, const typename L::State& s, const ContactKinematics& k) {
    { L::stored_energy(p, s, k) } -> std::convertible_to<double>;
};

template <class L>
concept HasLaneEvaluate = ContactLaw<L> &&
    requires(const typename L::Params& p, const typename L::State& s, const ContactKinematics& k,
             typename L::State& next) {
    { L::evaluate_lane(p, s, k, true, next) } -> std::same_as<LaneResponse>;
};

/// Optional: damping_ratio(params, effective_mass) -> the ratio of the law's parallel dashpot to
/// critical on its stiffest path; the critical time step shortens by sqrt(1 + z^2) - z.
template <class L>
concept HasDampingRatio = ContactLaw<L> && requires(const typename L::Params& p, double m) {
    { L::damping_ratio(p, m) } -> std::convertible_to<double>;
};

/// Optional: time_step_limit(params) -> the largest time step [s] the law's own update of its
/// state takes (infinity: none), a limit that holds whatever the masses of the bodies, so also
/// between two kinematic bodies. The engine refuses a longer step when it is built, at the start
/// of every run and, through the run guard (simulation/run_guard.hpp), when parameters change in a
/// run.
template <class L>
concept HasTimeStepLimit = ContactLaw<L> && requires(const typename L::Params& p) {
    { L::time_step_limit(p) } -> std::convertible_to<double>;
};

/// Whether a law's stored_energy() holds all the energy its forces can give back, so that the
/// engine's energy books close over its contacts (the run guard's energy check needs that). A law
/// that states `static constexpr bool keeps_energy_books` is taken at its word (composites: Sum,
/// ExcludedVolume, from their parts); otherwise every law with stored_energy() does, and one
/// without (Capillary: a bridge's attraction has no potential here) does not.
template <class L>
constexpr bool keeps_energy_books = [] {
    if constexpr (requires { L::keeps_energy_books; })
        return bool(L::keeps_energy_books);
    else
        return HasStoredEnergy<L>;
}();

/// Optional: a law whose force depends on each pebble's summed overlap (a volume budget, a
/// many-body term) declares `static constexpr bool uses_compaction = true` and
/// `compaction_measure(params, overlap, r_i, r_j)`, what one touching contact adds to each of
/// its pebbles' sums; the engine sums it over the pairs of all such laws before the force pass
/// and hands each contact ContactKinematics::compaction_i/j and overlap_sum_i/j.
template <class L>
concept UsesCompaction = ContactLaw<L> && requires(const typename L::Params& p, double x) {
    requires L::uses_compaction;
    { L::compaction_measure(p, x, x, x) } -> std::convertible_to<double>;
};

namespace detail {
/// Stands in for the checkpoint archives (io/fields.hpp) when a serialize hook is checked: it
/// takes any field, as they do.
struct FieldProbe {
    static constexpr bool reading = false;
    template <class T>
    void operator()(std::string_view, T&) {}
};
} // namespace detail

/// A type that lists its fields for checkpoints: template <class Archive> void serialize(Archive&).
template <class T>
concept Serializable = requires(T& t, detail::FieldProbe& ar) {
    t.serialize(ar);
};

/// Saving or restoring a simulation needs this of every law it holds; running does not.
template <class L>
constexpr bool check_serializable_law() {
    static_assert(Serializable<typename L::State>,
                  "saving or restoring contacts (io/sample_file.hpp) needs the contact law's State "
                  "to list its fields: template <class Archive> void serialize(Archive& ar) { "
                  "ar(\"name\", field); ... } (contact/concepts.hpp)");
    return true;
}

/// Reads better than a wall of template errors when a law misses part of the concept.
template <class L>
constexpr bool check_contact_law() {
    static_assert(detail::has_params_and_state<L>,
                  "a contact law needs nested types Params and State, and State must be "
                  "trivially copyable and default-constructible (a fresh contact)");
    static_assert(detail::has_evaluate<L>,
                  "a contact law needs static ContactResponse<State> evaluate(const Params&, "
                  "const State&, const ContactKinematics&)");
    static_assert(detail::has_stiffness_and_reach<L>,
                  "a contact law needs static stiffness(const Params&), reach(const Params&, "
                  "double, double) and validate(const Params&)");
    return true;
}

} // namespace viscodem
