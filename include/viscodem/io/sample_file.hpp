#pragma once
// Save and load the state of a run: the assembly (bodies, pebbles, phases, walls with their last
// measured forces), every contact with its history and last force, the engine's clock, energy
// totals, counters and neighbour-list references, the integrator's, boundary control's and
// damping's own state, and any records a program adds of its own loop. Format:
// docs/sample-format.md (line-oriented text, doubles as hexadecimal floating point so they
// round-trip exactly, every field named by its type's serialize hook, an FNV-1a checksum).
//
// Two ways back into a simulation:
//   restore(next, s)  hands a sample over to a new stage: the engine and the contacts as saved,
//                     the new stage's own integrator, boundary control and damping as given;
//   resume(sim, s)    continues the saving run itself: the policies' state too (a platen's
//                     automatic mass, velocity Verlet's primed forces), after checking that the
//                     settings and thread count are the saved ones.
//
//   save_sample(sim, "stage.vds");                      // after any step; written atomically
//   SampleData s = load_sample("stage.vds");
//   Simulation<Laws, Leapfrog, Haversine> next(s.assembly, params, s.settings, {}, haversine);
//   restore(next, s);  // next.step() is now the saved run's next step, bit for bit
//
// Bit-identical continuation needs the same laws (rule order and parameters), time step (or the
// same automatic time step settings: the file carries the step in force), skin and thread count.
// Law parameters are not stored: they are given again.
#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <unistd.h>
#define VISCODEM_POSIX_FILES 1
#endif

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/auto_time_step.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/policy_name.hpp"
#include "viscodem/integrate/integrator_policy.hpp"
#include "viscodem/io/fields.hpp"
#include "viscodem/simulation.hpp"

namespace viscodem {

namespace detail {
inline constexpr std::string_view sample_magic = "viscodem-sample";
/// 4: the automatic time step's settings (the step in force is the settings' dt). 3: every
/// contact state, policy and record by named fields; the whole energy ledger, the counters, the
/// density-scaling settings. 2: overlap budgets. Versions 1 to 3 are still read.
inline constexpr int sample_version = 4;
} // namespace detail

/// One rule's contacts, law-agnostic: each state as the words of its law's fields
/// (contact/concepts.hpp, serialize), so the file stays exact and says what it holds.
struct RuleContacts {
    /// The rule's phase pair (Rule<A, B, Law>); files before version 3 do not say (then
    /// phases_known is false).
    PhaseId first = phase::any, second = phase::any;
    bool phases_known = false;
    /// The fields of the law's State; pair_state and wall_state hold state_layout.size() words
    /// per contact.
    FieldLayout state_layout;
    /// Bytes per contact state here: 8 per field; from files of versions 1 and 2 the raw
    /// State's size (then raw_states is set, and raw_pair_state / raw_wall_state hold them).
    std::size_t state_bytes = 0;
    bool raw_states = false;
    double dissipated = 0.0;
    std::size_t active = 0;
    std::vector<std::uint32_t> i, j, wall_pebble, wall_index;
    std::vector<ContactForce> pair_force, wall_force;
    std::vector<std::uint64_t> pair_state, wall_state;
    std::vector<unsigned char> raw_pair_state, raw_wall_state;
};

/// Everything a continued run needs, in memory.
struct SampleData {
    Assembly assembly;
    /// The saved run's time step (the one in force, with an automatic one), automatic time step
    /// (version 4), gravity, resolved skin, thread count, max_initial_overlap,
    /// mass_rescaling_safety and lane_loop (log is the default).
    Settings settings{};
    double time = 0.0;
    std::size_t step = 0;
    EnergyLedger ledger{};
    /// Simulation::neighbour_builds() and mass_rescalings() (version 3).
    std::size_t neighbour_builds = 0, mass_rescalings = 0;
    bool forces_current = false; ///< body forces hold the last evaluation (ReusesBodyForces)
    bool rebuild_requested = false;
    std::vector<Vec2> reference, wall_reference;
    std::vector<RuleContacts> rules;
    /// Simulation::overlap_budgets (empty: none).
    std::vector<double> overlap_budget;
    /// The integrator's, boundary control's and damping's own state (version 3): what resume()
    /// puts back and restore() leaves alone.
    StateRecord integrator, boundary, damping;
    /// A program's own state beside the simulation's (put_record, get_record): a driver's loop
    /// counters and sums, so that it continues where it stopped.
    std::vector<StateRecord> records;
    /// Format version this came from (sample_version when captured) and the file (empty: made
    /// in memory), for the messages of restore and resume.
    int version = detail::sample_version;
    std::string source;
};

namespace detail {

inline std::string where(const SampleData& d) {
    return d.source.empty() ? std::string("sample") : concat("sample file '", d.source, "'");
}

/// The name a policy goes by in a file: its `name` with '_' for spaces ("velocity_Verlet").
template <class P>
std::string policy_tag() {
    std::string t = "unnamed";
    if constexpr (NamedPolicy<P>) t = std::string(P::name);
    for (char& c : t)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.'))
            c = '_';
    return t;
}

/// A policy with state but no hook cannot be resumed; one without state needs no hook.
template <class P>
inline constexpr bool resumable_policy = Serializable<P> || std::is_empty_v<P>;

template <class P>
StateRecord policy_record(const P& p) {
    if constexpr (Serializable<P>) {
        return make_record(policy_tag<P>(), p);
    } else {
        StateRecord r;
        r.type = policy_tag<P>();
        r.saved = std::is_empty_v<P>;
        return r;
    }
}

template <class P>
void read_policy(const StateRecord& r, P& p, const char* role, const std::string& source) {
    const std::string tag = policy_tag<P>();
    if (r.type != tag)
        throw input_error(concat(source, ": the saved run's ", role, " is '", r.type,
                                 "', this simulation's is '", tag, "'"));
    if (!r.saved)
        throw input_error(concat(source, ": the saved run's ", role, " '", r.type,
                                 "' has no serialize hook, so its state was not saved"));
    if constexpr (Serializable<P>)
        read_record(r, p, concat(source, ": ", role, " '", tag, "'"));
    else if (!r.fields.empty())
        throw input_error(concat(source, ": the saved ", role, " '", r.type, "' holds ",
                                 r.fields.size(), " fields, this simulation's has none"));
}

inline std::string rule_text(PhaseId first, PhaseId second, const FieldLayout& layout) {
    return concat("(", phase::name(first), " ", int(first), ", ", phase::name(second), " ",
                  int(second), ") with states ", layout.text());
}

} // namespace detail

/// The state of `sim` after its last step. Every contact law's State needs a serialize hook
/// (check_serializable_law); a policy without one is recorded as not saved (restore() does not
/// need it, resume() refuses it).
template <class Sim>
SampleData capture(const Sim& sim) {
    SampleData d;
    d.assembly = sim.assembly();
    d.settings = sim.settings();
    d.settings.skin = sim.skin();
    d.settings.threads = sim.threads();
    const auto cp = sim.checkpoint();
    d.time = cp.time;
    d.step = cp.step;
    d.ledger = cp.ledger;
    d.neighbour_builds = sim.neighbour_builds();
    d.mass_rescalings = sim.mass_rescalings();
    d.rebuild_requested = cp.rebuild_requested;
    d.reference = cp.reference;
    d.wall_reference = cp.wall_reference;
    d.overlap_budget = sim.overlap_budgets();
    d.forces_current = cp.step > 0;
    using Integrator = std::remove_cvref_t<decltype(sim.integrator())>;
    if constexpr (ReusesBodyForces<Integrator>)
        d.forces_current = d.forces_current || sim.integrator().forces_current();
    std::size_t pair_at = 0, wall_at = 0;
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (
            [&] {
                using RuleT = std::tuple_element_t<R, typename Sim::rules>;
                static_assert(check_serializable_law<typename RuleT::law>());
                const auto& L = sim.template contacts<R>();
                RuleContacts rc;
                rc.first = RuleT::first;
                rc.second = RuleT::second;
                rc.phases_known = true;
                rc.state_layout = layout_of<typename RuleT::law::State>();
                rc.state_bytes = 8 * rc.state_layout.size();
                rc.dissipated = L.dissipated;
                rc.active = L.active;
                rc.i = L.i;
                rc.j = L.j;
                rc.wall_pebble = L.wall_pebble;
                rc.wall_index = L.wall_index;
                rc.pair_force.assign(cp.pair_forces.begin() + pair_at,
                                     cp.pair_forces.begin() + pair_at + L.i.size());
                rc.wall_force.assign(cp.wall_forces.begin() + wall_at,
                                     cp.wall_forces.begin() + wall_at + L.wall_pebble.size());
                pair_at += L.i.size();
                wall_at += L.wall_pebble.size();
                rc.pair_state.reserve(rc.state_layout.size() * L.state.size());
                for (const auto& s : L.state) pack_fields(s, rc.pair_state);
                rc.wall_state.reserve(rc.state_layout.size() * L.wall_state.size());
                for (const auto& s : L.wall_state) pack_fields(s, rc.wall_state);
                d.rules.push_back(std::move(rc));
            }(),
            ...);
    }
    (std::make_index_sequence<Sim::rule_count>{});
    d.integrator = detail::policy_record(sim.integrator());
    d.boundary = detail::policy_record(sim.boundary());
    d.damping = detail::policy_record(sim.damping());
    return d;
}

/// Hands `d` over to `sim` (built from d.assembly, e.g. the next stage of a test): the assembly
/// again (the constructor may have wrapped periodic positions), the contact lists, the clock,
/// the ledger, the counters and the references. The integrator, boundary control and damping
/// stay as `sim` was given them (resume() puts back the saved ones). With the same automatic
/// time step as the saved run, `sim` takes the step that was in force (its next run start
/// renews it from dt_crit); with another, or none saved, fraction x dt_crit of the restored
/// state. A file written with another law set (rule count, phase pairs or state fields) is
/// refused by name.
template <class Sim>
void restore(Sim& sim, const SampleData& d) {
    const std::string source = detail::where(d);
    if (d.rules.size() != Sim::rule_count)
        throw input_error(detail::concat(source, " has ", d.rules.size(),
                                         " contact rules, the simulation has ", Sim::rule_count,
                                         ": it was written with another law set"));
    // Every rule is checked before anything changes, so a refused sample leaves `sim` as it was.
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (
            [&] {
                using RuleT = std::tuple_element_t<R, typename Sim::rules>;
                using State = typename RuleT::law::State;
                const RuleContacts& rc = d.rules[R];
                if (rc.raw_states) {
                    // Versions 1 and 2 kept the raw bytes: only their size can be checked.
                    if constexpr (!std::is_trivially_copyable_v<State>)
                        throw input_error(detail::concat(
                            source, " (format version ", d.version, ") keeps rule ", R,
                            "'s contact states as raw bytes, and this law's State is not "
                            "trivially copyable"));
                    if (rc.state_bytes != sizeof(State))
                        throw input_error(detail::concat(
                            source, ": rule ", R, " has contact states of ", rc.state_bytes,
                            " bytes, the simulation's law for rule ", R, " has ", sizeof(State),
                            ": the sample was made with other contact laws"));
                    require(rc.raw_pair_state.size() == rc.i.size() * sizeof(State) &&
                                rc.raw_wall_state.size() == rc.wall_pebble.size() * sizeof(State),
                            "sample contact states have other lengths than their lists");
                } else {
                    static_assert(check_serializable_law<typename RuleT::law>());
                    const FieldLayout want = layout_of<State>();
                    if ((rc.phases_known &&
                         (rc.first != RuleT::first || rc.second != RuleT::second)) ||
                        !(rc.state_layout == want))
                        throw input_error(
                            detail::concat(source, ": rule ", R, " is ",
                                           detail::rule_text(rc.first, rc.second, rc.state_layout),
                                           ", this simulation's rule ", R, " is ",
                                           detail::rule_text(RuleT::first, RuleT::second, want),
                                           ": it was written with another law set"));
                    require(rc.pair_state.size() == rc.i.size() * want.size() &&
                                rc.wall_state.size() == rc.wall_pebble.size() * want.size(),
                            "sample contact states have other lengths than their lists");
                }
                require(rc.j.size() == rc.i.size() && rc.pair_force.size() == rc.i.size() &&
                            rc.wall_index.size() == rc.wall_pebble.size() &&
                            rc.wall_force.size() == rc.wall_pebble.size(),
                        "sample contact columns have different lengths");
            }(),
            ...);
    }
    (std::make_index_sequence<Sim::rule_count>{});

    sim.assembly() = d.assembly;
    sim.assembly().finalise();
    typename Sim::Checkpoint cp;
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (
            [&] {
                auto& L = sim.template contacts_mutable<R>();
                using State = typename std::remove_cvref_t<decltype(L)>::State;
                const RuleContacts& rc = d.rules[R];
                L.i = rc.i;
                L.j = rc.j;
                L.wall_pebble = rc.wall_pebble;
                L.wall_index = rc.wall_index;
                L.state.assign(rc.i.size(), State{});
                L.wall_state.assign(rc.wall_pebble.size(), State{});
                if (rc.raw_states) {
                    if constexpr (std::is_trivially_copyable_v<State>) {
                        if (!L.state.empty())
                            std::memcpy(static_cast<void*>(L.state.data()),
                                        rc.raw_pair_state.data(), rc.raw_pair_state.size());
                        if (!L.wall_state.empty())
                            std::memcpy(static_cast<void*>(L.wall_state.data()),
                                        rc.raw_wall_state.data(), rc.raw_wall_state.size());
                    }
                } else {
                    const std::uint64_t* at = rc.pair_state.data();
                    for (State& s : L.state) unpack_fields(s, at);
                    at = rc.wall_state.data();
                    for (State& s : L.wall_state) unpack_fields(s, at);
                }
                L.dissipated = rc.dissipated;
                L.active = rc.active;
                cp.pair_forces.insert(cp.pair_forces.end(), rc.pair_force.begin(),
                                      rc.pair_force.end());
                cp.wall_forces.insert(cp.wall_forces.end(), rc.wall_force.begin(),
                                      rc.wall_force.end());
            }(),
            ...);
    }
    (std::make_index_sequence<Sim::rule_count>{});
    cp.time = d.time;
    cp.step = d.step;
    cp.ledger = d.ledger;
    cp.reference = d.reference;
    cp.wall_reference = d.wall_reference;
    cp.rebuild_requested = d.rebuild_requested;
    cp.has_counters = d.version >= 3;
    cp.neighbour_builds = d.neighbour_builds;
    cp.mass_rescalings = d.mass_rescalings;
    const auto& automatic = sim.settings().auto_time_step;
    cp.time_step = automatic && d.settings.auto_time_step == automatic ? d.settings.time_step : 0.0;
    sim.set_overlap_budgets(d.overlap_budget);
    sim.restore(cp);
    using Integrator = std::remove_cvref_t<decltype(sim.integrator())>;
    if constexpr (ReusesBodyForces<Integrator>)
        sim.integrator().set_forces_current(d.forces_current);
}

struct ResumeOptions {
    /// Accept another thread count than the saved one: the run goes on, equal to the
    /// uninterrupted one to round-off only (summation order), not bit for bit.
    bool any_thread_count = false;
};

/// Continues the run `d` was captured from: restore() and the integrator's, boundary control's
/// and damping's own state. `sim` is built as the saving run was (same law set and parameters,
/// same policy types and parameters); the settings a continuation depends on (time step, or the
/// automatic time step's settings, whose step in force is taken from the file; gravity, skin,
/// mass_rescaling_safety, lane_loop, thread count) must equal the saved ones, and each is
/// refused by name where it does not.
template <class Sim>
void resume(Sim& sim, const SampleData& d, ResumeOptions o = {}) {
    using I = std::remove_cvref_t<decltype(sim.integrator())>;
    using B = std::remove_cvref_t<decltype(sim.boundary())>;
    using D = std::remove_cvref_t<decltype(sim.damping())>;
    static_assert(detail::resumable_policy<I>,
                  "resume() restores the integrator's state: give it template <class Archive> "
                  "void serialize(Archive&) (io/fields.hpp), or hand over with restore()");
    static_assert(detail::resumable_policy<B>,
                  "resume() restores the boundary control's state: give it template <class "
                  "Archive> void serialize(Archive&) (io/fields.hpp), or hand over with "
                  "restore()");
    static_assert(detail::resumable_policy<D>,
                  "resume() restores the damping's state: give it template <class Archive> void "
                  "serialize(Archive&) (io/fields.hpp), or hand over with restore()");
    const std::string source = detail::where(d);
    if (d.version < 3)
        throw input_error(detail::concat(
            source, " is format version ", d.version,
            ", which holds no integrator, boundary or damping state: resume() needs version 3 "
            "(restore() hands it over to a new stage)"));
    const Settings& s = sim.settings();
    const auto differs = [&](const char* what, auto saved, auto now) {
        if (saved != now)
            throw input_error(detail::concat(source, " was written with ", what, " = ", saved,
                                             ", this simulation has ", now,
                                             ": resume the run with its own settings "
                                             "(SampleData::settings)"));
    };
    const auto automatic = [](const std::optional<AutoTimeStep>& a) {
        return a ? detail::concat("fraction ", a->fraction, ", max_step ", a->max_step,
                                  " s, min_step ", a->min_step, " s")
                 : std::string("off");
    };
    differs("auto_time_step", automatic(d.settings.auto_time_step), automatic(s.auto_time_step));
    if (!s.auto_time_step) differs("time_step [s]", d.settings.time_step, s.time_step);
    differs("gravity x [m/s^2]", d.settings.gravity.x, s.gravity.x);
    differs("gravity y [m/s^2]", d.settings.gravity.y, s.gravity.y);
    differs("skin [m] (resolved)", d.settings.skin, sim.skin());
    differs("mass_rescaling_safety", d.settings.mass_rescaling_safety, s.mass_rescaling_safety);
    differs("lane_loop", d.settings.lane_loop, s.lane_loop);
    if (!o.any_thread_count && d.settings.threads != sim.threads())
        throw input_error(detail::concat(
            source, " was written by a run on ", d.settings.threads,
            " thread(s), this simulation runs ", sim.threads(),
            ": results are bit-identical only on the same count (Settings::threads or "
            "OMP_NUM_THREADS); ResumeOptions::any_thread_count accepts round-off differences"));
    // Read into copies first: a refused record leaves `sim` as it was.
    I integrator = sim.integrator();
    B boundary = sim.boundary();
    D damping = sim.damping();
    detail::read_policy(d.integrator, integrator, "integrator", source);
    detail::read_policy(d.boundary, boundary, "boundary control", source);
    detail::read_policy(d.damping, damping, "damping", source);
    restore(sim, d);
    sim.integrator() = std::move(integrator);
    sim.boundary() = std::move(boundary);
    sim.damping() = std::move(damping);
}

/// Adds (or replaces) the record `type` holding `v`'s fields.
template <Serializable T>
void put_record(SampleData& d, const std::string& type, const T& v) {
    StateRecord r = make_record(type, v);
    for (StateRecord& old : d.records)
        if (old.type == type) {
            old = std::move(r);
            return;
        }
    d.records.push_back(std::move(r));
}

/// The record `type`, or nullptr.
inline const StateRecord* find_record(const SampleData& d, std::string_view type) {
    for (const StateRecord& r : d.records)
        if (r.type == type) return &r;
    return nullptr;
}

/// Fills `v` from the record `type`; false (and `v` untouched) when there is none. A record
/// whose fields do not match `v`'s is an input_error naming the field.
template <Serializable T>
bool get_record(const SampleData& d, std::string_view type, T& v) {
    const StateRecord* r = find_record(d, type);
    if (!r) return false;
    read_record(*r, v, detail::concat(detail::where(d), ": record '", type, "'"));
    return true;
}

namespace detail {

inline std::uint64_t fnv1a(std::string_view s) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : s) {
        h ^= c;
        h *= 1099511628211ull;
    }
    return h;
}

// What a line of the description is made of; the writer prints each, the reader parses it
// back into the same place.
template <class T>
struct Count {
    T& v;
    std::uint64_t limit;
};
template <class T>
Count<T> count(T& v, std::uint64_t limit = ~std::uint64_t(0)) {
    return {v, limit};
}
struct Flag {
    bool& v;
};
/// A name or type tag: letters, digits, '_' and '.'.
struct Word {
    std::string& v;
};
/// A word the reader expects as it is.
struct Keyword {
    std::string_view v;
};
struct Layout {
    FieldLayout& v;
};
/// Contact state `index` of `words`, layout.size() words of it.
struct StateWords {
    const FieldLayout& layout;
    std::vector<std::uint64_t>& words;
    std::size_t index;
};
/// The values of a record field (count x layout.size() words).
struct RecordValues {
    RecordField& f;
};
/// Versions 1 and 2: a contact state as the hex of its raw bytes.
struct RawBytes {
    std::vector<unsigned char>& bytes;
    std::size_t n, index;
};

/// Reals of records may be infinite (a program's "not measured yet"); none may be NaN, and
/// those of the engine and the contacts must be finite: a run stops at its first non-finite
/// value, so no saved state holds one.
enum class Reals { finite, not_nan };

class SampleWriter {
public:
    static constexpr bool reading = false;
    int version() const { return sample_version; }

    void magic() {
        word(sample_magic);
        integer(std::uint64_t(sample_version));
        end_line();
    }
    template <class... F>
    void line(std::string_view key, F&&... f) {
        what_ = key;
        word(key);
        (put(f), ...);
        end_line();
    }
    template <class... F>
    void row(std::string_view what, F&&... f) {
        what_ = what;
        (put(f), ...);
        end_line();
    }
    template <class V>
    auto& item(V& v, std::size_t k) {
        if (k >= v.size())
            throw input_error(concat("sample data: the ", what_, " columns are shorter (", v.size(),
                                     ") than their count"));
        return v[k];
    }
    std::string& text() { return out_; }

private:
    void put(const double& v) { real(v, Reals::finite); }
    void put(const Vec2& v) {
        real(v.x, Reals::finite);
        real(v.y, Reals::finite);
    }
    void put(const ContactForce& f) {
        put(f.force_on_i);
        put(f.torque_i);
        put(f.torque_j);
    }
    template <class T>
    void put(const Count<T>& c) {
        if constexpr (std::is_signed_v<T>)
            if (c.v < 0) throw input_error(concat("sample data: negative ", what_, " field"));
        integer(std::uint64_t(c.v));
    }
    void put(const Flag& f) { integer(f.v ? 1 : 0); }
    void put(const Word& w) {
        if (!FieldLayout::valid_name(w.v))
            throw input_error(concat("sample data: '", w.v, "' in a ", what_,
                                     " line is not a name (letters, digits, '_', '.')"));
        word(w.v);
    }
    void put(const Keyword& k) { word(k.v); }
    void put(const Layout& l) { word(l.v.text()); }
    void put(const StateWords& s) {
        const std::size_t n = s.layout.size();
        if ((s.index + 1) * n > s.words.size())
            throw input_error(concat("sample data: the ", what_, " states are shorter (",
                                     s.words.size(), " words) than their count"));
        for (std::size_t e = 0; e < n; ++e)
            value(s.layout.entries[e].kind, s.words[s.index * n + e], Reals::finite);
    }
    void put(const RecordValues& r) {
        const std::size_t n = r.f.layout.size();
        if (r.f.words.size() != r.f.count * n)
            throw input_error(concat("sample data: record field '", r.f.name, "' has ",
                                     r.f.words.size(), " words for ", r.f.count, " values"));
        for (std::size_t k = 0; k < r.f.words.size(); ++k)
            value(r.f.layout.entries[k % n].kind, r.f.words[k], Reals::not_nan);
    }
    void put(const RawBytes&) {
        throw input_error("sample data: raw contact states (format versions 1 and 2) are not "
                          "written; restore the sample into a simulation and save that");
    }

    void value(FieldKind kind, std::uint64_t w, Reals reals) {
        switch (kind) {
        case FieldKind::real:
            real(std::bit_cast<double>(w), reals);
            break;
        case FieldKind::flag:
        case FieldKind::count:
            integer(w);
            break;
        case FieldKind::integer:
            sep();
            out_ += std::to_string(std::bit_cast<std::int64_t>(w));
            break;
        }
    }
    void word(std::string_view w) {
        sep();
        out_ += w;
    }
    void real(double v, Reals reals) {
        if (std::isnan(v) || (reals == Reals::finite && !std::isfinite(v)))
            throw input_error(concat("sample data: a ", what_, " value is ", v,
                                     ": a run that produced it is no state to continue from"));
        sep();
        char buf[64];
        const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::hex);
        // C and Python spelling (0x1.8p+3), so strtod and float.fromhex read the file too.
        const char* digits = buf;
        if (*digits == '-') {
            out_ += '-';
            ++digits;
        }
        if (*digits >= '0' && *digits <= '9') out_ += "0x";
        out_.append(digits, std::size_t(r.ptr - digits));
    }
    void integer(std::uint64_t v) {
        sep();
        out_ += std::to_string(v);
    }
    void end_line() {
        out_ += '\n';
        fresh_ = true;
    }
    void sep() {
        if (!fresh_) out_ += ' ';
        fresh_ = false;
    }
    std::string out_;
    std::string_view what_;
    bool fresh_ = true;
};

class SampleReader {
public:
    static constexpr bool reading = true;
    SampleReader(std::string path, std::string_view body) : path_(std::move(path)), text_(body) {}

    int version() const { return version_; }

    void magic() {
        keyed(sample_magic);
        need(1);
        const auto v = integer();
        if (v < 1 || v > std::uint64_t(sample_version))
            fail(concat("format version ", v, " is not one this build reads (1 to ", sample_version,
                        ")"));
        version_ = int(v);
        end_fields();
    }
    template <class... F>
    void line(std::string_view key, F&&... f) {
        keyed(key);
        (get(f), ...);
        end_fields();
    }
    template <class... F>
    void row(std::string_view what, F&&... f) {
        next_line(what);
        first_ = 0;
        word_ = 0;
        (get(f), ...);
        end_fields();
    }
    /// Element k of a column read in order: the columns grow with the lines read, never with
    /// the counts a line claims (a corrupt count would otherwise allocate before the file ends).
    template <class V>
    auto& item(V& v, std::size_t k) {
        if (k == v.size()) v.emplace_back();
        return v[k];
    }
    void expect_end() {
        if (pos_ < text_.size()) {
            next_line("end of file");
            fail(concat("unexpected line '", line_, "' before the checksum"));
        }
    }
    [[noreturn]] void fail(const std::string& why) const {
        throw input_error(
            concat("sample file '", path_, "', line ", number_, " (", what_, "): ", why));
    }

private:
    void get(double& v) {
        need(1);
        v = real(Reals::finite);
    }
    void get(Vec2& v) {
        need(2);
        v.x = real(Reals::finite);
        v.y = real(Reals::finite);
    }
    void get(ContactForce& f) {
        get(f.force_on_i);
        get(f.torque_i);
        get(f.torque_j);
    }
    template <class T>
    void get(const Count<T>& c) {
        need(1);
        const std::uint64_t limit =
            std::min<std::uint64_t>(c.limit, std::uint64_t(std::numeric_limits<T>::max()));
        c.v = T(integer(limit));
    }
    void get(const Flag& f) {
        need(1);
        f.v = integer(1) != 0;
    }
    void get(const Word& w) {
        need(1);
        const std::string_view t = take();
        if (!FieldLayout::valid_name(t)) fail(concat("'", t, "' is not a name"));
        w.v = std::string(t);
    }
    void get(const Keyword& k) {
        need(1);
        const std::string_view t = take();
        if (t != k.v) fail(concat("expected '", k.v, "', found '", t, "'"));
    }
    void get(const Layout& l) {
        need(1);
        const std::string_view t = take();
        std::string why;
        if (!FieldLayout::parse(t, l.v, why)) fail(why);
        if (l.v.size() > 4096) fail(concat("a layout of ", l.v.size(), " fields (at most 4096)"));
    }
    void get(const StateWords& s) {
        const std::size_t n = s.layout.size();
        need(n);
        for (std::size_t e = 0; e < n; ++e)
            s.words.push_back(value(s.layout.entries[e].kind, Reals::finite));
    }
    void get(const RecordValues& r) {
        const std::size_t n = r.f.layout.size();
        // Bounded by the words on this line (an empty layout by a fixed cap): what a record
        // field's reader later resizes to.
        if (n == 0 ? r.f.count > (std::size_t(1) << 20) : r.f.count > words_.size())
            fail(concat(r.f.count, " values of ", r.f.layout.text(), " cannot be on this line"));
        need(r.f.count * n);
        for (std::size_t k = 0; k < r.f.count * n; ++k)
            r.f.words.push_back(value(r.f.layout.entries[k % n].kind, Reals::not_nan));
    }
    void get(const RawBytes& b) {
        need(1);
        b.bytes.resize((b.index + 1) * b.n);
        bytes(b.bytes.data() + b.index * b.n, b.n);
    }

    std::uint64_t value(FieldKind kind, Reals reals) {
        switch (kind) {
        case FieldKind::real:
            return std::bit_cast<std::uint64_t>(real(reals));
        case FieldKind::flag:
            return integer(1);
        case FieldKind::count:
            return integer();
        case FieldKind::integer:
            break;
        }
        const std::string_view w = take();
        std::int64_t v = 0;
        const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
        if (r.ec != std::errc{} || r.ptr != w.data() + w.size())
            fail(concat("'", w, "' is not an integer"));
        return std::bit_cast<std::uint64_t>(v);
    }

    /// The next line, split into words; names what was expected when the file ends.
    void next_line(std::string_view expected) {
        if (pos_ >= text_.size()) fail(concat("file ends early (truncated?): expected ", expected));
        const auto e = text_.find('\n', pos_);
        const auto stop = e == std::string_view::npos ? text_.size() : e;
        line_ = text_.substr(pos_, stop - pos_);
        pos_ = stop + 1;
        ++number_;
        words_.clear();
        std::size_t k = 0;
        while (k < line_.size()) {
            while (k < line_.size() && line_[k] == ' ') ++k;
            const std::size_t b = k;
            while (k < line_.size() && line_[k] != ' ') ++k;
            if (k > b) words_.push_back(line_.substr(b, k - b));
        }
        word_ = 0;
        what_ = expected;
    }
    /// A line "key v1 v2 ...".
    void keyed(std::string_view key) {
        next_line(key);
        if (words_.empty() || words_[0] != key)
            fail(concat("expected a '", key, "' line, found '", line_, "'"));
        first_ = 1;
        word_ = 1;
    }
    /// The next field takes n words: the line must have them.
    void need(std::size_t n) {
        if (n > words_.size() - word_)
            fail(concat("'", what_, "' line has ", words_.size() - first_,
                        " fields, expected at least ", word_ - first_ + n));
    }
    void end_fields() {
        if (word_ != words_.size())
            fail(concat("'", what_, "' line has ", words_.size() - first_, " fields, expected ",
                        word_ - first_));
    }
    double real(Reals reals) {
        const std::string_view w = take();
        double v = 0.0;
        std::string_view digits = w;
        const bool negative = !digits.empty() && digits[0] == '-';
        if (negative) digits.remove_prefix(1);
        const bool prefixed = digits.substr(0, 2) == "0x";
        if (prefixed) digits.remove_prefix(2);
        const bool special = digits == "inf" || digits == "nan";
        const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v,
                                       std::chars_format::hex);
        if (prefixed == special || digits.empty() || digits[0] == '-' || r.ec != std::errc{} ||
            r.ptr != digits.data() + digits.size())
            fail(concat("'", w, "' is not a hexadecimal floating-point number"));
        // A run stops at its first non-finite value (instability_error), so no saved state
        // holds one; loaded, it would only turn the next run into NaN.
        if (special && (reals == Reals::finite || digits == "nan"))
            fail(concat("'", w, "' is not a finite number"));
        return negative ? -v : v;
    }
    std::uint64_t integer(std::uint64_t limit = ~std::uint64_t(0)) {
        const std::string_view w = take();
        std::uint64_t v = 0;
        const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
        if (r.ec != std::errc{} || r.ptr != w.data() + w.size())
            fail(concat("'", w, "' is not a non-negative integer"));
        if (v > limit) fail(concat(v, " is above the largest allowed value ", limit));
        return v;
    }
    void bytes(unsigned char* out, std::size_t n) {
        const std::string_view w = take();
        if (n == 0 ? w != "-" : w.size() != 2 * n)
            fail(concat("contact state '", w, "' is not ", n, " hexadecimal bytes"));
        const auto nibble = [&](char c) -> unsigned {
            if (c >= '0' && c <= '9') return unsigned(c - '0');
            if (c >= 'a' && c <= 'f') return unsigned(c - 'a' + 10);
            fail(concat("contact state '", w, "' has a non-hexadecimal digit"));
            return 0;
        };
        for (std::size_t k = 0; k < n; ++k)
            out[k] = static_cast<unsigned char>(nibble(w[2 * k]) << 4 | nibble(w[2 * k + 1]));
    }
    std::string_view take() {
        if (word_ >= words_.size()) fail("missing field");
        return words_[word_++];
    }

    std::string path_;
    std::string_view text_;
    std::string_view line_, what_;
    std::vector<std::string_view> words_;
    std::size_t pos_ = 0, number_ = 0, word_ = 0, first_ = 0;
    int version_ = 0;
};

template <class Ar>
void describe_record_fields(Ar& ar, StateRecord& rec, std::size_t nf) {
    for (std::size_t k = 0; k < nf; ++k) {
        RecordField& f = ar.item(rec.fields, k);
        ar.line("field", Word{f.name}, Layout{f.layout}, count(f.count), RecordValues{f});
        if constexpr (Ar::reading) {
            for (std::size_t o = 0; o < k; ++o)
                if (rec.fields[o].name == f.name)
                    ar.fail(concat("record '", rec.type, "' has field '", f.name, "' twice"));
        }
    }
}

template <class Ar>
void describe_policy(Ar& ar, std::string_view role, StateRecord& rec) {
    std::size_t nf = rec.fields.size();
    ar.line("policy", Keyword{role}, Word{rec.type}, Flag{rec.saved}, count(nf, 1u << 16));
    describe_record_fields(ar, rec, nf);
}

/// The file, once: the writer prints these lines in this order, the reader parses them back
/// into the same fields and checks what a file could get wrong. Records added in a version are
/// read only from files of that version on.
template <class Ar>
void describe_sample(Ar& ar, SampleData& d) {
    Assembly& a = d.assembly;
    Settings& s = d.settings;
    EnergyLedger& e = d.ledger;
    ar.magic();
    const int v = ar.version();
    if constexpr (Ar::reading) d.version = v;
    ar.line("thickness", a.thickness);
    ar.line("domain", Flag{a.domain.periodic_x}, Flag{a.domain.periodic_y}, a.domain.lower,
            a.domain.upper);
    if (v >= 3)
        ar.line("settings", s.time_step, s.gravity, s.skin, count(s.threads, 1u << 16),
                s.max_initial_overlap, s.mass_rescaling_safety, Flag{s.lane_loop});
    if (v >= 4) {
        bool automatic = s.auto_time_step.has_value();
        AutoTimeStep at = s.auto_time_step.value_or(AutoTimeStep{});
        ar.line("auto_time_step", Flag{automatic}, at.fraction, at.max_step, at.min_step);
        if constexpr (Ar::reading) {
            if (automatic) {
                try {
                    at.validate();
                } catch (const input_error& bad) {
                    ar.fail(bad.what());
                }
                s.auto_time_step = at;
            } else {
                s.auto_time_step.reset();
            }
        }
    }
    if (v < 3)
        ar.line("settings", s.time_step, s.gravity, s.skin, count(s.threads, 1u << 16),
                s.max_initial_overlap);
    ar.line("clock", d.time, count(d.step));
    if (v >= 3) {
        ar.line("ledger", e.contact_dissipation, e.damping_dissipation, e.wall_work,
                e.mass_rescaling);
        ar.line("counters", count(d.neighbour_builds), count(d.mass_rescalings));
    } else {
        ar.line("ledger", e.contact_dissipation, e.damping_dissipation, e.wall_work);
    }
    ar.line("flags", Flag{d.forces_current}, Flag{d.rebuild_requested});

    constexpr std::uint64_t index_limit = 0xffffffffull;
    std::size_t nb = a.body_count();
    ar.line("bodies", count(nb, index_limit));
    std::size_t expected_first = 0;
    for (std::size_t b = 0; b < nb; ++b) {
        ar.row("body", ar.item(a.body_position, b), ar.item(a.body_angle, b),
               ar.item(a.body_velocity, b), ar.item(a.body_angular_velocity, b),
               ar.item(a.body_force, b), ar.item(a.body_torque, b), ar.item(a.body_mass, b),
               ar.item(a.body_inertia, b), ar.item(a.body_inv_mass, b),
               ar.item(a.body_inv_inertia, b), count(ar.item(a.body_first_pebble, b), index_limit),
               count(ar.item(a.body_pebble_count, b), index_limit));
        if constexpr (Ar::reading) {
            const std::size_t first = a.body_first_pebble[b], n = a.body_pebble_count[b];
            if (!(a.body_mass[b] > 0.0) || !(a.body_inertia[b] > 0.0) ||
                !(a.body_inv_mass[b] >= 0.0) || !(a.body_inv_inertia[b] >= 0.0))
                ar.fail(concat("body ", b, " has a mass or inertia that is not positive"));
            if (first != expected_first || n == 0)
                ar.fail(concat("body ", b, " pebbles [", first, ", ", first + n,
                               ") do not follow the previous body's (next is ", expected_first,
                               ")"));
            expected_first += n;
        }
    }
    std::size_t np = a.pebble_count();
    ar.line("pebbles", count(np, index_limit));
    if constexpr (Ar::reading) {
        if (np != expected_first)
            ar.fail(concat(np, " pebbles, but the bodies own ", expected_first));
    }
    for (std::size_t p = 0; p < np; ++p) {
        ar.row("pebble", ar.item(a.pebble_position, p), ar.item(a.pebble_offset, p),
               ar.item(a.pebble_local, p), ar.item(a.pebble_radius, p),
               count(ar.item(a.pebble_body, p), index_limit),
               count(ar.item(a.pebble_phase, p), phase::max_phases - 1), ar.item(d.reference, p));
        if constexpr (Ar::reading) {
            const std::size_t b = a.pebble_body[p];
            if (!(a.pebble_radius[p] > 0.0))
                ar.fail(concat("pebble ", p, " radius ", a.pebble_radius[p], " is not > 0"));
            if (b >= nb || p < a.body_first_pebble[b] ||
                p >= a.body_first_pebble[b] + a.body_pebble_count[b])
                ar.fail(concat("pebble ", p, " names body ", b, ", which does not own it"));
        }
    }
    std::size_t nw = a.walls.size();
    ar.line("walls", count(nw, index_limit));
    for (std::size_t k = 0; k < nw; ++k) {
        Wall& x = ar.item(a.walls, k);
        ar.row("wall", x.a, x.b, x.velocity, count(x.phase, phase::max_phases - 1), x.force,
               x.contact_stiffness, count(x.contact_count, index_limit >> 1), x.displacement,
               x.work, ar.item(d.wall_reference, k));
        if constexpr (Ar::reading) {
            if (!(x.length() > 0.0)) ar.fail(concat("wall ", k, " has zero length"));
        }
    }

    std::size_t nr = d.rules.size();
    ar.line("rules", count(nr, 256));
    for (std::size_t r = 0; r < nr; ++r) {
        RuleContacts& rc = ar.item(d.rules, r);
        std::size_t index = r, n_pairs = rc.i.size(), n_walls = rc.wall_pebble.size();
        if (v >= 3) {
            ar.line("rule", count(index), count(rc.first), count(rc.second),
                    Layout{rc.state_layout}, count(n_pairs, index_limit),
                    count(n_walls, index_limit), count(rc.active), rc.dissipated);
            if constexpr (Ar::reading) {
                rc.phases_known = true;
                rc.state_bytes = 8 * rc.state_layout.size();
            }
        } else {
            ar.line("rule", count(index), count(rc.state_bytes, 4096), count(n_pairs, index_limit),
                    count(n_walls, index_limit), count(rc.active), rc.dissipated);
            if constexpr (Ar::reading) rc.raw_states = true;
        }
        if constexpr (Ar::reading) {
            if (index != r) ar.fail(concat("expected rule ", r));
            if (rc.active > n_pairs + n_walls)
                ar.fail(concat(rc.active, " active contacts of ", n_pairs + n_walls));
        }
        for (std::size_t k = 0; k < n_pairs; ++k) {
            auto& i = ar.item(rc.i, k);
            auto& j = ar.item(rc.j, k);
            if (v >= 3)
                ar.row("pair contact", count(i, index_limit), count(j, index_limit),
                       ar.item(rc.pair_force, k), StateWords{rc.state_layout, rc.pair_state, k});
            else
                ar.row("pair contact", count(i, index_limit), count(j, index_limit),
                       ar.item(rc.pair_force, k), RawBytes{rc.raw_pair_state, rc.state_bytes, k});
            if constexpr (Ar::reading) {
                if (!(i < j && j < np) || a.pebble_body[i] == a.pebble_body[j] ||
                    (k > 0 && (rc.i[k - 1] > i || (rc.i[k - 1] == i && rc.j[k - 1] >= j))))
                    ar.fail(concat("pair (", i, ", ", j,
                                   ") is not sorted, not i < j, out of range or within one "
                                   "body"));
            }
        }
        for (std::size_t k = 0; k < n_walls; ++k) {
            auto& p = ar.item(rc.wall_pebble, k);
            auto& x = ar.item(rc.wall_index, k);
            if (v >= 3)
                ar.row("wall contact", count(p, index_limit), count(x, index_limit),
                       ar.item(rc.wall_force, k), StateWords{rc.state_layout, rc.wall_state, k});
            else
                ar.row("wall contact", count(p, index_limit), count(x, index_limit),
                       ar.item(rc.wall_force, k), RawBytes{rc.raw_wall_state, rc.state_bytes, k});
            if constexpr (Ar::reading) {
                if (!(p < np && x < nw) ||
                    (k > 0 && (rc.wall_pebble[k - 1] > p ||
                               (rc.wall_pebble[k - 1] == p && rc.wall_index[k - 1] >= x))))
                    ar.fail(concat("pebble-wall pair (", p, ", ", x,
                                   ") is not sorted or out of range"));
            }
        }
    }
    if (v >= 2) {
        std::size_t n_budget = d.overlap_budget.size();
        ar.line("overlap_budgets", count(n_budget, index_limit));
        if constexpr (Ar::reading) {
            if (n_budget != 0 && n_budget != np)
                ar.fail(concat(n_budget, " overlap budgets for ", np, " pebbles"));
        }
        for (std::size_t p = 0; p < n_budget; ++p)
            ar.row("overlap budget", ar.item(d.overlap_budget, p));
    }
    if (v >= 3) {
        describe_policy(ar, "integrator", d.integrator);
        describe_policy(ar, "boundary", d.boundary);
        describe_policy(ar, "damping", d.damping);
        std::size_t n_records = d.records.size();
        ar.line("records", count(n_records, 4096));
        for (std::size_t k = 0; k < n_records; ++k) {
            StateRecord& rec = ar.item(d.records, k);
            std::size_t nf = rec.fields.size();
            ar.line("record", Word{rec.type}, count(nf, 1u << 16));
            if constexpr (Ar::reading) {
                for (std::size_t o = 0; o < k; ++o)
                    if (d.records[o].type == rec.type)
                        ar.fail(concat("record '", rec.type, "' appears twice"));
            }
            describe_record_fields(ar, rec, nf);
        }
    }
}

/// Writes `text` to `path` through a temporary file in the same folder and a rename, so that a
/// run killed at any moment leaves the old file or the new one, never a torn one; the data and
/// the rename are synced to disk before it returns.
inline void write_file_atomically(const std::string& path, std::string_view text,
                                  std::string_view what) {
    const std::string tmp = path + ".tmp";
#ifdef VISCODEM_POSIX_FILES
    const auto failed = [&](const char* step) {
        const int why = errno;
        ::unlink(tmp.c_str());
        throw input_error(
            concat("cannot write ", what, " '", path, "' (", step, "): ", std::strerror(why)));
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int why = errno;
        throw input_error(concat("cannot write ", what, " '", path, "': ", std::strerror(why)));
    }
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int why = errno;
            ::close(fd);
            errno = why;
            failed("write");
        }
        done += std::size_t(n);
    }
    if (::fsync(fd) != 0) {
        const int why = errno;
        ::close(fd);
        errno = why;
        failed("fsync");
    }
    if (::close(fd) != 0) failed("close");
    if (std::rename(tmp.c_str(), path.c_str()) != 0) failed("rename");
    // The rename lives in the folder: synced too, so a power cut keeps it (a kill needs no sync).
    std::string folder = std::filesystem::path(path).parent_path().string();
    if (folder.empty()) folder = ".";
    const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        ::fsync(dir);
        ::close(dir);
    }
#else
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw input_error(concat("cannot write ", what, " '", path, "'"));
        out.write(text.data(), std::streamsize(text.size()));
        out.close();
        if (!out) {
            std::filesystem::remove(tmp);
            throw input_error(concat("writing ", what, " '", path, "' failed"));
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp);
        throw input_error(concat("cannot write ", what, " '", path, "': ", ec.message()));
    }
#endif
}

} // namespace detail

/// The file's text (format: docs/sample-format.md), checksum line included.
inline std::string sample_text(const SampleData& d) {
    for (std::size_t r = 0; r < d.rules.size(); ++r)
        if (d.rules[r].raw_states)
            throw input_error(detail::concat(
                detail::where(d), " (format version ", d.version, ") keeps rule ", r,
                "'s contact states as raw bytes: restore it into a simulation and save that to "
                "write version ",
                detail::sample_version));
    detail::SampleWriter w;
    // The writer only reads: the description takes the data by reference for the reader's sake.
    detail::describe_sample(w, const_cast<SampleData&>(d));
    std::string& text = w.text();
    char sum[17];
    const auto r = std::to_chars(sum, sum + 16, detail::fnv1a(text), 16);
    text += "checksum ";
    text.append(16 - std::size_t(r.ptr - sum), '0');
    text.append(sum, r.ptr);
    text += '\n';
    return std::move(text);
}

/// Writes `d` to `path` atomically (a temporary file, then a rename).
inline void save_sample(const SampleData& d, const std::string& path) {
    detail::write_file_atomically(path, sample_text(d), "sample file");
}

template <class Sim>
void save_sample(const Sim& sim, const std::string& path) {
    save_sample(capture(sim), path);
}

/// Reads a sample file. Refused with an input_error naming the file and what was wrong: a file
/// of a newer format version, a truncated one (no final checksum line), a corrupt one (its
/// checksum fails), and one whose lines do not parse (naming the line and the record).
inline SampleData load_sample(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw input_error(detail::concat("cannot read sample file '", path, "'"));
    std::ostringstream buf;
    buf << in.rdbuf();
    const std::string text = buf.str();
    const std::string_view all(text);

    // A newer version may frame itself otherwise: named before the checksum is looked at.
    if (all.substr(0, detail::sample_magic.size() + 1) == std::string(detail::sample_magic) + " ") {
        const std::string_view rest = all.substr(detail::sample_magic.size() + 1);
        std::uint64_t version = 0;
        const auto r = std::from_chars(rest.data(), rest.data() + rest.size(), version);
        if (r.ec == std::errc{} && version > std::uint64_t(detail::sample_version))
            throw input_error(detail::concat("sample file '", path, "' is format version ", version,
                                             ", newer than this build reads (1 to ",
                                             detail::sample_version,
                                             "): it was written by a newer ViscoDEM"));
    }

    // The checksum line comes last; without it the file was cut short.
    const auto tail = all.size() >= 1 ? all.rfind('\n', all.size() - 2) : std::string_view::npos;
    const std::size_t start = tail == std::string_view::npos ? 0 : tail + 1;
    const std::string_view last = all.substr(start);
    if (all.empty() || all.back() != '\n' || last.substr(0, 9) != "checksum " ||
        last.size() != 9 + 16 + 1)
        throw input_error(detail::concat("sample file '", path,
                                         "' has no final checksum line: truncated or not a "
                                         "sample file"));
    std::uint64_t stored = 0;
    const auto parsed = std::from_chars(last.data() + 9, last.data() + 25, stored, 16);
    if (parsed.ec != std::errc{} || parsed.ptr != last.data() + 25)
        throw input_error(detail::concat("sample file '", path, "' has a malformed checksum"));
    const std::string_view body = all.substr(0, start);
    if (detail::fnv1a(body) != stored)
        throw input_error(
            detail::concat("sample file '", path, "' fails its checksum: the file is corrupt"));

    detail::SampleReader rd(path, body);
    SampleData d;
    detail::describe_sample(rd, d);
    rd.expect_end();
    d.assembly.adopt_thickness();
    d.source = path;
    return d;
}

} // namespace viscodem
