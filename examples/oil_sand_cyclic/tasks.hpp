#pragma once
// The study as a list of tasks: prepare (a sample at a temperature) and test (a prepared sample
// at a frequency), each a serial simulation that reads and writes its own files in the output
// folder. A test needs its sample's prepare, through the saved sample file. Any process that
// shares the folder can run any task: one process hands them to its threads (run_here), MPI
// ranks take them from rank 0 (ranks.hpp). Each task returns the lines it adds to the outputs,
// rendered where it ran, so that rank 0 writes what a one-process run writes.
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "report.hpp"
#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/cyclic.hpp"
#include "viscodem/oilsand/run_config.hpp"

namespace flagship {

struct Task {
    enum class Kind { prepare, test } kind = Kind::prepare;
    std::size_t sample = 0, temperature = 0, frequency = 0; ///< indices into the Study
};

/// What a task gave back: the record's fields (PreparedRecord or CaseRecord, packed), or why it
/// failed with the exit status a one-process run would have (1 error, 2 unstable, 3 lost).
struct TaskOutcome {
    bool ok = false;
    int exit_code = 0;
    std::string error;
    std::vector<std::string> fields;
    int rank = 0; ///< where it ran
};

/// Strings to one byte string and back (a task's outcome over MPI): each as its length in 8
/// bytes (little-endian) and its bytes.
inline std::string pack(const std::vector<std::string>& parts) {
    std::string out;
    for (const std::string& p : parts) {
        std::uint64_t n = p.size();
        for (int b = 0; b < 8; ++b) out.push_back(char((n >> (8 * b)) & 0xff));
        out += p;
    }
    return out;
}
inline std::vector<std::string> unpack(const std::string& bytes) {
    std::vector<std::string> parts;
    std::size_t at = 0;
    while (at < bytes.size()) {
        require(bytes.size() - at >= 8, "unpack: a length cut short");
        std::uint64_t n = 0;
        for (int b = 0; b < 8; ++b)
            n |= std::uint64_t(static_cast<unsigned char>(bytes[at + b])) << (8 * b);
        at += 8;
        require(n <= bytes.size() - at, "unpack: a part longer than the message");
        parts.push_back(bytes.substr(at, n));
        at += n;
    }
    return parts;
}

inline std::vector<std::string> fields(const PreparedRecord& r) {
    return {r.fractions, r.calibration};
}
inline PreparedRecord prepared_record(const std::vector<std::string>& f) {
    require(f.size() == 2, "a prepare task's outcome has 2 fields");
    return {f[0], f[1]};
}
inline std::vector<std::string> fields(const CaseRecord& r) {
    std::vector<std::string> f{r.summary,       r.checks,         r.by_law,         r.cycles,
                               r.report_checks, r.report_results, r.report_contacts};
    f.insert(f.end(), r.warnings.begin(), r.warnings.end());
    return f;
}
inline CaseRecord case_record(const std::vector<std::string>& f) {
    require(f.size() >= 7, "a test task's outcome has at least 7 fields");
    CaseRecord r{f[0], f[1], f[2], f[3], f[4], f[5], f[6], {}};
    r.warnings.assign(f.begin() + 7, f.end());
    return r;
}

/// Which tasks wait for which, and which may start: tasks are handed out lowest index first (the
/// prepares before the tests, the config's order), as each runner asks, so that uneven task
/// times balance. A failed task's dependents are skipped. Not thread-safe: its owner locks.
class Schedule {
public:
    enum class State { waiting, ready, running, done, failed, skipped };

    explicit Schedule(std::vector<std::vector<std::size_t>> needs)
        : needs_(std::move(needs)), state_(needs_.size(), State::waiting), missing_(needs_.size()),
          dependents_(needs_.size()) {
        for (std::size_t t = 0; t < needs_.size(); ++t) {
            missing_[t] = needs_[t].size();
            for (std::size_t n : needs_[t]) dependents_[n].push_back(t);
            if (missing_[t] == 0) {
                state_[t] = State::ready;
                ready_.insert(t);
            }
        }
        open_ = needs_.size();
    }
    /// The next task to run, if one may start now.
    std::optional<std::size_t> take() {
        if (ready_.empty()) return std::nullopt;
        const std::size_t t = *ready_.begin();
        ready_.erase(ready_.begin());
        state_[t] = State::running;
        return t;
    }
    void finish(std::size_t t, bool ok) {
        require(state_[t] == State::running, "Schedule: a task finished that was not running");
        state_[t] = ok ? State::done : State::failed;
        --open_;
        if (ok) {
            for (std::size_t d : dependents_[t])
                if (--missing_[d] == 0 && state_[d] == State::waiting) {
                    state_[d] = State::ready;
                    ready_.insert(d);
                }
        } else {
            skip_dependents(t);
        }
    }
    bool has_ready() const { return !ready_.empty(); }
    /// Every task has finished or been skipped.
    bool resolved() const { return open_ == 0; }
    State state(std::size_t t) const { return state_[t]; }
    std::size_t size() const { return state_.size(); }
    /// The task t waited for that did not succeed (for the message of a skipped task).
    std::optional<std::size_t> failed_need(std::size_t t) const {
        for (std::size_t n : needs_[t])
            if (state_[n] == State::failed || state_[n] == State::skipped) return n;
        return std::nullopt;
    }

private:
    void skip_dependents(std::size_t t) {
        for (std::size_t d : dependents_[t]) {
            if (state_[d] != State::waiting && state_[d] != State::ready) continue;
            ready_.erase(d);
            state_[d] = State::skipped;
            --open_;
            skip_dependents(d);
        }
    }
    std::vector<std::vector<std::size_t>> needs_;
    std::vector<State> state_;
    std::vector<std::size_t> missing_;
    std::vector<std::vector<std::size_t>> dependents_;
    std::set<std::size_t> ready_;
    std::size_t open_ = 0;
};

/// Where a runner thread gets its next task and leaves its outcome.
class TaskFeed {
public:
    virtual ~TaskFeed() = default;
    /// The next task, blocking until one may start; none once there is nothing left to run.
    virtual std::optional<std::size_t> next() = 0;
    virtual void done(std::size_t task, TaskOutcome outcome) = 0;
};

/// A Schedule shared by the threads of this process (and, on MPI rank 0, by the manager).
class ScheduleFeed final : public TaskFeed {
public:
    explicit ScheduleFeed(Schedule& s) : schedule_(s), outcomes_(s.size()) {}
    std::optional<std::size_t> next() override {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return schedule_.resolved() || schedule_.has_ready(); });
        return schedule_.take();
    }
    void done(std::size_t task, TaskOutcome outcome) override {
        {
            std::lock_guard lock(mutex);
            record(task, std::move(outcome));
        }
        changed.notify_all();
    }
    /// Under `mutex`: outcome of a task, from here or from another rank.
    void record(std::size_t task, TaskOutcome outcome) {
        schedule_.finish(task, outcome.ok);
        outcomes_[task] = std::move(outcome);
    }
    const std::vector<TaskOutcome>& outcomes() const { return outcomes_; }
    Schedule& schedule() { return schedule_; }

    std::mutex mutex;
    std::condition_variable changed;

private:
    Schedule& schedule_;
    std::vector<TaskOutcome> outcomes_;
};

/// Runner threads: `slots` of them, each taking tasks from feed until it has none, on OpenMP
/// threads as the one-process study always ran its cases (nested in the runners' region, a
/// case's own parallel loops run on its thread alone).
template <class Run>
void run_slots(TaskFeed& feed, int slots, Run&& run) {
    parallel_for(std::size_t(slots), slots, [&](std::size_t) {
        while (const std::optional<std::size_t> t = feed.next()) feed.done(*t, run(*t));
    });
}

/// The study's runs: its tasks and how each one is done, the same in every process.
class StudyRun {
public:
    StudyRun(const Study& study, std::string config_path, std::string dir, std::string stage,
             bool resume, CheckpointOptions checkpoints)
        : study_(study), config_path_(std::move(config_path)), dir_(std::move(dir)),
          stage_(std::move(stage)), resume_(resume), checkpoints_(checkpoints),
          inputs_(oilsand::config_fingerprint(config_path_)) {
        const std::size_t ns = study.samples.size(), nt = study.temperatures.size(),
                          nf = study.frequencies.size();
        // Prepares first (s, T), then the cases (s, T, f): the outputs' order.
        if (stage_ != "test")
            for (std::size_t s = 0; s < ns; ++s)
                for (std::size_t t = 0; t < nt; ++t) {
                    tasks_.push_back({Task::Kind::prepare, s, t, 0});
                    needs_.emplace_back();
                }
        if (stage_ != "prepare")
            for (std::size_t s = 0; s < ns; ++s)
                for (std::size_t t = 0; t < nt; ++t)
                    for (std::size_t f = 0; f < nf; ++f) {
                        tasks_.push_back({Task::Kind::test, s, t, f});
                        needs_.push_back(stage_ == "all" ? std::vector<std::size_t>{s * nt + t}
                                                         : std::vector<std::size_t>{});
                    }
    }

    const std::vector<Task>& tasks() const { return tasks_; }
    const std::vector<std::vector<std::size_t>>& needs() const { return needs_; }
    std::string checkpoint_dir() const { return dir_ + "checkpoints/"; }

    /// Every temperature calibrated: one outside the DSR data stops the run before any sample
    /// is built.
    void calibrate(int threads) {
        calibrations_.assign(study_.temperatures.size(), {});
        parallel_for(calibrations_.size(), threads, [&](std::size_t k) {
            oilsand::OilSandParameters m = study_.sample.model;
            m.temperature_C = study_.temperatures[k];
            try {
                calibrations_[k] = oilsand::calibrate_bitumen(m);
            } catch (const input_error& e) {
                throw input_error(viscodem::detail::concat(
                    config_path_, ": calibrating the bitumen for temperatures_C entry ",
                    m.temperature_C, ": ", e.what()));
            }
        });
    }
    const std::vector<oilsand::BitumenCalibration>& calibrations() const { return calibrations_; }

    /// "prepare 10 degC", "test crop_b 10 degC 3 Hz".
    std::string label(const Task& t) const {
        std::ostringstream s;
        s << (t.kind == Task::Kind::prepare ? "prepare " : "test ");
        if (study_.sweep) s << study_.samples[t.sample].name << " ";
        s << study_.temperatures[t.temperature] << " degC";
        if (t.kind == Task::Kind::test) s << " " << study_.frequencies[t.frequency] << " Hz";
        return s.str();
    }

    /// Runs task k; never throws: a failure is the outcome. `prefix` leads the progress lines
    /// ("rank 2: " under MPI).
    TaskOutcome run(std::size_t k, int rank, const std::string& prefix) {
        TaskOutcome o;
        o.rank = rank;
        try {
            const Task& t = tasks_[k];
            o.fields = t.kind == Task::Kind::prepare ? fields(prepare(t, prefix))
                                                     : fields(test(t, rank, prefix));
            o.ok = true;
        } catch (const instability_error& e) {
            o.exit_code = 2;
            o.error = viscodem::detail::concat("unstable run stopped: ", e.what(),
                                               "\n(the files written so far are kept)");
        } catch (const std::exception& e) {
            o.exit_code = 1;
            o.error = e.what();
        }
        return o;
    }

    /// The records of the prepare stage of an earlier run (--stage test), checked against this
    /// config: a sample prepared from another [sample] is refused here, before any case.
    std::vector<PreparedRecord> earlier_prepared() const {
        std::vector<PreparedRecord> out;
        for (std::size_t s = 0; s < study_.samples.size(); ++s)
            for (std::size_t t = 0; t < study_.temperatures.size(); ++t) {
                Prepared p;
                p.sample = study_.samples[s].name;
                p.temperature = study_.temperatures[t];
                p.calibration = calibrations_[t];
                p.bridge_volume = read_bridge_volume(prepared_file(s, t), fingerprint(s));
                out.push_back(render_prepared(study_, p));
            }
        return out;
    }
    /// Bodies and particles of each sample (as prepared at the first temperature).
    std::vector<std::pair<std::size_t, std::size_t>> sample_sizes() const {
        std::vector<std::pair<std::size_t, std::size_t>> out;
        for (std::size_t s = 0; s < study_.samples.size(); ++s) {
            const SampleData d = load_sample(sample_file(s, 0));
            out.emplace_back(d.assembly.body_count(), d.assembly.pebble_count());
        }
        return out;
    }

private:
    const std::string& name(std::size_t s) const { return study_.samples[s].name; }
    const std::string& fingerprint(std::size_t s) const { return study_.samples[s].fingerprint; }
    std::string tag_of(std::size_t s, std::size_t t) const {
        return tag(name(s), study_.temperatures[t]);
    }
    std::string sample_file(std::size_t s, std::size_t t) const {
        return dir_ + "sample_" + tag_of(s, t) + ".vds";
    }
    std::string prepared_file(std::size_t s, std::size_t t) const {
        return dir_ + "prepared_" + tag_of(s, t) + ".toml";
    }
    /// One checkpoint per consolidation and per case, each stamped with the config and its
    /// stage: a resumed run takes only its own.
    CheckpointOptions checkpoint_for(const std::string& stage_tag) const {
        CheckpointOptions c = checkpoints_;
        c.path = checkpoint_dir() + stage_tag + ".vds";
        c.fingerprint = viscodem::fingerprint(stage_tag, inputs_);
        return c;
    }
    void say(const std::string& prefix, const std::string& line) {
        std::lock_guard lock(print_);
        std::cout << prefix << line << std::endl;
    }

    PreparedRecord prepare(const Task& task, const std::string& prefix) {
        const std::size_t s = task.sample, k = task.temperature;
        const double T = study_.temperatures[k];
        oilsand::RunConfig rc = study_.samples[s].run;
        rc.model.temperature_C = T;
        const oilsand::BitumenCalibration& cal = calibrations_[k];
        const std::string file = sample_file(s, k);
        const std::string what = study_.sweep ? name(s) + " " : std::string();
        Prepared p;
        p.sample = name(s);
        p.temperature = T;
        p.calibration = cal;
        rc.consolidation.history_csv = dir_ + "consolidation_" + tag_of(s, k) + ".csv";
        const CheckpointOptions checkpoint = checkpoint_for("consolidation_" + tag_of(s, k));
        if (resume_ && std::filesystem::exists(checkpoint.path))
            say(prefix, viscodem::detail::concat("prepare ", what, T, " degC: resuming from ",
                                                 checkpoint.path));
        oilsand::OilSandSample sample = oilsand::build_sample(rc);
        p.built = true;
        p.map_fractions = sample.input_fractions;
        p.drawn_fractions = sample.drawn_fractions;
        p.water_film_pixels = sample.water_film_pixels;
        p.particle_fractions = sample.sample_fractions;
        p.disc_fractions = sample.sample_fractions;
        const double film = sample.water_film_volume /
                            (sample.assembly.thickness * (sample.upper.x - sample.lower.x) *
                             (sample.upper.y - sample.lower.y));
        p.disc_fractions.bitumen += film;
        p.disc_fractions.water -= film;
        const oilsand::ConsolidationResult r =
            oilsand::consolidate(std::move(sample), rc.model, cal, rc.consolidation, checkpoint);
        save_sample(r.state, file);
        write_prepared(prepared_file(s, k), r, fingerprint(s));
        say(prefix, viscodem::detail::concat("prepare ", what, T, " degC: ",
                                             r.converged ? "consolidated" : "NOT converged", " in ",
                                             r.steps, " steps, ", r.wall_seconds, " s"));
        // A sample that is not at the consolidation stress would creep into the test.
        if (!r.converged)
            throw std::runtime_error(viscodem::detail::concat(
                "consolidation at ", what, T, " degC did not converge in ", r.steps,
                " steps (wall stresses ", r.wall_stress.bottom, ", ", r.wall_stress.right, ", ",
                r.wall_stress.top, ", ", r.wall_stress.left, " Pa against ",
                rc.consolidation.target_stress, " Pa, box strains creeping ",
                std::isfinite(r.creep_strain)
                    ? viscodem::detail::concat(r.creep_strain,
                                               " over the last bitumen relaxation time")
                    : std::string("unmeasured: the run was shorter than one bitumen "
                                  "relaxation time"),
                " against creep_tolerance ", rc.consolidation.creep_tolerance,
                "): raise [sample.consolidation] max_steps or loosen its tolerance or "
                "creep_tolerance (",
                file, " and ", rc.consolidation.history_csv, " are kept)"));
        p.consolidation = r;
        p.bridge_volume = read_bridge_volume(prepared_file(s, k), fingerprint(s));
        return render_prepared(study_, p);
    }

    CaseRecord test(const Task& task, int rank, const std::string& prefix) {
        const std::size_t s = task.sample, k = task.temperature;
        const double T = study_.temperatures[k];
        const double f = study_.frequencies[task.frequency];
        // The sample as its prepare saved it, here or on another rank.
        const double bridge_volume = read_bridge_volume(prepared_file(s, k), fingerprint(s));
        const double area_change = read_bitumen_area_change(prepared_file(s, k));
        const SampleData state = load_sample(sample_file(s, k));
        auto m = study_.sample.model;
        m.temperature_C = T;
        const oilsand::LawParameters laws =
            oilsand::law_parameters(m, calibrations_[k], bridge_volume);
        const std::string case_tag = tag(name(s), T, f);
        oilsand::CyclicOptions o = study_.cyclic;
        o.frequency = f;
        o.amplitude = study_.amplitudes[k];
        o.history_csv = dir_ + "history_" + case_tag + ".csv";
        const CheckpointOptions checkpoint = checkpoint_for("case_" + case_tag);
        const std::string what = study_.sweep ? name(s) + " " : std::string();
        if (resume_ && std::filesystem::exists(checkpoint.path))
            say(prefix, viscodem::detail::concat("test ", what, T, " degC ", f,
                                                 " Hz: resuming from ", checkpoint.path));
        if (study_.vtk) {
            o.vtk_dir = dir_ + "vtk";
            o.vtk_prefix = case_tag;
        }
        const oilsand::CyclicCase c = oilsand::run_cyclic_case(state, laws, o, checkpoint);
        const CaseRow row{name(s), T, c, area_change};
        char line[1024];
        std::snprintf(line, sizeof line,
                      "test %s%g degC %g Hz: |E*| = %.4g Pa (lsq %.4g), phi = %.2f deg (lsq %.2f), "
                      "mass x%.3g (body max %.3g), dt/dt_crit %.2f, T/Tn %.1f, inertia %.2g, "
                      "energy error %.2g, %zu mass rescalings (mass x%.3g at the end), "
                      "bitumen area %+.2f %% (consolidation %+.2f %%), %zu steps, %.1f s",
                      what.c_str(), T, f, c.summary.peak_modulus_detrended.mean,
                      c.summary.lsq.modulus, c.summary.peak_phase_deg.mean, c.summary.lsq.phase_deg,
                      c.mass_scaling, c.mass_scaling_max, c.dt_over_dt_crit,
                      c.load_period_over_natural, c.inertia_ratio, c.energy_balance_error,
                      c.mass_rescalings, c.mass_scaling_final,
                      100.0 * oilsand::relative_change(c.bitumen_area_start, c.bitumen_area_end),
                      100.0 * area_change, c.steps, c.wall_seconds);
        say(prefix, line);
        return render_case(row, rank);
    }

    const Study& study_;
    std::string config_path_, dir_, stage_;
    bool resume_ = false;
    CheckpointOptions checkpoints_;
    std::uint64_t inputs_ = 0;
    std::vector<Task> tasks_;
    std::vector<std::vector<std::size_t>> needs_;
    std::vector<oilsand::BitumenCalibration> calibrations_;
    std::mutex print_;
};

/// The outcomes gathered into the outputs' records, or, where tasks failed or did not run, the
/// lines that say which and the exit status (that of the first failed task).
struct Gathered {
    StudyResults results;
    std::vector<std::string> problems;
    int exit_code = 0;
};

inline Gathered gather(const StudyRun& run, const Schedule& schedule,
                       const std::vector<TaskOutcome>& outcomes, bool mpi) {
    Gathered g;
    for (std::size_t k = 0; k < run.tasks().size(); ++k) {
        const Task& t = run.tasks()[k];
        const TaskOutcome& o = outcomes[k];
        const std::string where =
            mpi ? viscodem::detail::concat("rank ", o.rank, ", ", run.label(t)) : run.label(t);
        switch (schedule.state(k)) {
        case Schedule::State::done:
            if (t.kind == Task::Kind::prepare)
                g.results.prepared.push_back(prepared_record(o.fields));
            else
                g.results.cases.push_back(case_record(o.fields));
            break;
        case Schedule::State::failed:
            g.problems.push_back(where + ": " + o.error);
            if (g.exit_code == 0) g.exit_code = o.exit_code;
            break;
        case Schedule::State::skipped: {
            const auto need = schedule.failed_need(k);
            g.problems.push_back(run.label(t) + ": not run: " +
                                 (need ? run.label(run.tasks()[*need]) : std::string("?")) +
                                 " did not succeed");
            break;
        }
        default:
            g.problems.push_back(run.label(t) + ": not run");
            if (g.exit_code == 0) g.exit_code = 3;
        }
    }
    if (!g.problems.empty() && g.exit_code == 0) g.exit_code = 1;
    return g;
}

} // namespace flagship
