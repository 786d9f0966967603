#pragma once
// HistoryRecorder: an observer that appends one CSV row every `interval` steps.
//
// Columns are (header, value(sim)) pairs chosen by the user; headers carry their unit (time_s,
// wall0_stress_Pa). The value functions are type-erased once at construction and called only at
// output steps, never in the force loop. The header and each row are flushed, so a run that stops
// (or throws an instability_error) keeps every row written before. The file's folder is created
// if missing; a file that cannot be opened is an input_error saying why (the system's reason).
//
//   HistoryRecorder<decltype(sim)> h("history.csv", 100, history::standard_columns(sim));
//   h.add(history::wall_normal_displacement(0)); // before the run: the header is written then
//   h.add({"porosity", [](const auto& s) { return my_porosity(s); }});
//   sim.run(10000, h);
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/io/csv.hpp"

namespace viscodem {

template <class Sim>
struct HistoryColumn {
    std::string name; ///< CSV header, with its unit: time_s, kinetic_energy_J
    std::function<double(const Sim&)> value;

    HistoryColumn() = default;
    template <class F>
    HistoryColumn(std::string header, F f) : name(std::move(header)), value(std::move(f)) {}
};

template <class Sim>
class HistoryRecorder {
public:
    using Column = HistoryColumn<Sim>;

    /// Opens `path` (truncating it, creating its folder); rows follow at the steps that are
    /// multiples of `interval`.
    HistoryRecorder(std::string path, std::size_t interval, std::vector<Column> columns)
        : path_(std::move(path)), interval_(interval), columns_(std::move(columns)) {
        if (interval_ == 0)
            throw input_error(detail::concat("history interval [steps] must be >= 1, got 0 (file '",
                                             path_, "')"));
        for (const auto& c : columns_) check(c);
        const std::filesystem::path dir = std::filesystem::path(path_).parent_path();
        if (!dir.empty()) {
            std::error_code ec;
            std::filesystem::create_directories(dir, ec);
            if (ec || !std::filesystem::is_directory(dir))
                throw input_error(detail::concat("cannot create the folder '", dir.string(),
                                                 "' of history file '", path_,
                                                 "': ", ec ? ec.message() : "not a directory"));
        }
        // Opened now so that a bad path fails before the run, not at its first output step.
        std::ofstream probe;
        open(probe);
    }
    /// Continues the file of a checkpointed run with the same columns: `at` is bytes() then
    /// (0: the header was not written yet, and the file starts afresh); read the rest of the
    /// state back with the serialize hook.
    HistoryRecorder(std::string path, std::size_t interval, std::vector<Column> columns,
                    CsvResume at)
        : path_(std::move(path)), interval_(interval), columns_(std::move(columns)) {
        if (interval_ == 0)
            throw input_error(detail::concat("history interval [steps] must be >= 1, got 0 (file '",
                                             path_, "')"));
        for (const auto& c : columns_) check(c);
        if (at.bytes == 0) return;
        std::string text;
        for (const auto& name : header()) text += (text.empty() ? "" : ",") + name;
        detail::reopen_csv(path_, text + '\n', at.bytes, out_);
        out_.precision(12);
        started_ = true;
    }

    /// Adds a column; only before the header is written (when a run begins or at the first row),
    /// so every row has the same fields.
    void add(Column c) {
        if (started_)
            throw input_error(detail::concat("history column '", c.name, "' added to '", path_,
                                             "' after its header was written"));
        check(c);
        columns_.push_back(std::move(c));
    }
    void add(std::vector<Column> cs) {
        for (auto& c : cs) add(std::move(c));
    }

    /// Writes the header even if the run ends before the first output step.
    void begin(const Sim&, std::size_t) {
        if (!started_) start();
    }

    void operator()(const Sim& sim) {
        if (sim.step_count() % interval_ == 0) record(sim);
    }

    /// Writes a row for the current state now (at most one row per step).
    void record(const Sim& sim) {
        if (sim.step_count() == last_step_) return;
        if (!started_) start();
        row_.resize(columns_.size());
        for (std::size_t c = 0; c < columns_.size(); ++c) row_[c] = columns_[c].value(sim);
        for (std::size_t c = 0; c < row_.size(); ++c) out_ << (c ? "," : "") << row_[c];
        out_ << '\n';
        out_.flush();
        last_step_ = sim.step_count();
        ++rows_;
    }

    std::size_t rows() const { return rows_; }
    std::size_t interval() const { return interval_; }
    /// The file's length now, every row flushed (0 before the header): what a checkpoint records
    /// to resume it.
    std::uint64_t bytes() { return started_ ? std::uint64_t(out_.tellp()) : 0; }
    /// Where the rows stand, for a checkpoint (the columns are given again).
    template <class Archive>
    void serialize(Archive& ar) {
        ar("rows", rows_);
        ar("last_step", last_step_);
    }
    const std::string& path() const { return path_; }
    std::vector<std::string> header() const {
        std::vector<std::string> names;
        for (const auto& c : columns_) names.push_back(c.name);
        return names;
    }

private:
    void check(const Column& c) const {
        if (c.name.empty())
            throw input_error(detail::concat("history column name is empty (file '", path_, "')"));
        if (c.name.find_first_of(",\n\r\"") != std::string::npos)
            throw input_error(detail::concat("history column name '", c.name,
                                             "' contains a comma, quote or line break"));
        if (!c.value)
            throw input_error(detail::concat("history column '", c.name, "' has no function"));
        for (const auto& o : columns_)
            if (&o != &c && o.name == c.name)
                throw input_error(detail::concat("history column '", c.name, "' appears twice"));
    }
    void open(std::ofstream& os) const {
        // errno is what the failed open(2) left; cleared first so that a stale value from
        // earlier is not reported as the reason.
        errno = 0;
        os.open(path_);
        if (!os) {
            const int why = errno;
            throw input_error(detail::concat("cannot write history file '", path_,
                                             "': ", why ? std::strerror(why) : "reason unknown"));
        }
    }
    void start() {
        open(out_);
        out_.precision(12);
        const auto names = header();
        for (std::size_t c = 0; c < names.size(); ++c) out_ << (c ? "," : "") << names[c];
        out_ << '\n';
        out_.flush();
        started_ = true;
    }

    std::string path_;
    std::size_t interval_;
    std::vector<Column> columns_;
    std::ofstream out_;
    std::vector<double> row_;
    std::size_t last_step_ = std::numeric_limits<std::size_t>::max();
    std::size_t rows_ = 0;
    bool started_ = false;
};

/// Ready-made columns. Each converts to the HistoryColumn of any Simulation, so no template
/// argument is needed: `h.add(history::wall_stress(1))`.
namespace history {

template <class F>
struct Named {
    std::string name;
    F value;
    template <class Sim>
    operator HistoryColumn<Sim>() const {
        return {name, value};
    }
};
template <class F>
Named(std::string, F) -> Named<F>;

inline auto time() {
    return Named{"time_s", [](const auto& s) { return s.time(); }};
}
inline auto step() {
    return Named{"step", [](const auto& s) { return double(s.step_count()); }};
}
/// The time step in force [s] (it changes with Settings::auto_time_step).
inline auto time_step() {
    return Named{"time_step_s", [](const auto& s) { return s.time_step(); }};
}
/// dt / dt_crit now (critical_time_step(), one pass over the candidate contacts): the fraction
/// with an automatic time step, a drift with a fixed one.
inline auto time_step_ratio() {
    return Named{"dt_over_dt_crit",
                 [](const auto& s) { return s.time_step() / s.critical_time_step(); }};
}
/// Translational plus rotational, dynamic bodies only.
inline auto kinetic_energy() {
    return Named{"kinetic_energy_J", [](const auto& s) { return s.assembly().kinetic_energy(); }};
}
/// Contacts within reach at the last force evaluation, all rules, walls included.
inline auto contacts() {
    return Named{"contacts", [](const auto& s) { return double(s.active_contacts()); }};
}
/// Normal stress on wall k, compression positive (Wall::normal_stress).
inline auto wall_stress(std::size_t k) {
    return Named{detail::concat("wall", k, "_stress_Pa"), [k](const auto& s) {
                     const auto& a = s.assembly();
                     return a.walls.at(k).normal_stress(a.thickness);
                 }};
}
/// Displacement of wall k since the assembly was built, along its normal (into the sample).
inline auto wall_normal_displacement(std::size_t k) {
    return Named{detail::concat("wall", k, "_normal_displacement_m"), [k](const auto& s) {
                     const auto& w = s.assembly().walls.at(k);
                     return dot(w.displacement, w.normal());
                 }};
}
inline auto contact_dissipation() {
    return Named{"contact_dissipation_J",
                 [](const auto& s) { return s.energy_ledger().contact_dissipation; }};
}
inline auto damping_dissipation() {
    return Named{"damping_dissipation_J",
                 [](const auto& s) { return s.energy_ledger().damping_dissipation; }};
}
inline auto wall_work() {
    return Named{"wall_work_J", [](const auto& s) { return s.energy_ledger().wall_work; }};
}

/// time_s, kinetic_energy_J, contacts, wall<k>_stress_Pa for every wall of `sim`,
/// contact_dissipation_J, damping_dissipation_J, wall_work_J.
template <class Sim>
std::vector<HistoryColumn<Sim>> standard_columns(const Sim& sim) {
    std::vector<HistoryColumn<Sim>> c{time(), kinetic_energy(), contacts()};
    for (std::size_t k = 0; k < sim.assembly().walls.size(); ++k) c.push_back(wall_stress(k));
    c.push_back(contact_dissipation());
    c.push_back(damping_dissipation());
    c.push_back(wall_work());
    return c;
}

} // namespace history

} // namespace viscodem
