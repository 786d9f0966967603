// The oil-sand cyclic compression study (the flagship), in two stages:
//   prepare: sample (micrograph or sieve curve) -> isotropic consolidation, per temperature;
//   test:    each consolidated sample under a haversine platen stress, per frequency -> |E*|, phi.
//   oil_sand_cyclic --config examples/oil_sand_cyclic/oil_sand_cyclic.toml --out
//   out/oil_sand_cyclic
// Outputs: summary.csv, cycles.csv, history_<T>C_<f>Hz.csv, sample_<T>C.vds, vtk/, report.md
// (figures: plot.py). All shipped inputs are SYNTHETIC (data/README.md).
// A config may list several samples ([[samples]]): each is prepared and tested at every
// temperature and frequency, and its name tags its files and rows.
// Each consolidation and each case writes a checkpoint under checkpoints/ ([checkpoint] or
// --checkpoint-every-*); a run killed at any moment and started again with --resume goes on
// from them, and its outputs equal an uninterrupted run's byte for byte (same thread count;
// report.md and checks.csv hold wall times). They are removed when the study completes.
// Built with MPI, `mpirun -n N oil_sand_cyclic ...` spreads the prepares and cases over the
// ranks (ranks.hpp) and rank 0 writes what one process writes.
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "launch.hpp"
#include "report.hpp"
#include "tasks.hpp"
#include "viscodem/io/config.hpp"
#ifdef VISCODEM_WITH_MPI
#include "ranks.hpp"
#endif

using namespace viscodem;
namespace fs = std::filesystem;

namespace {

/// Rank 0's (or the only process's) last step: the outputs, or which tasks failed and why.
int finish(const flagship::Study& study, const flagship::StudyRun& run,
           const flagship::Schedule& schedule, const std::vector<flagship::TaskOutcome>& outcomes,
           const std::string& dir, const std::string& stage,
           std::vector<flagship::PreparedRecord> earlier, bool mpi,
           std::chrono::steady_clock::time_point clock0) {
    flagship::Gathered g = flagship::gather(run, schedule, outcomes, mpi);
    if (!g.problems.empty()) {
        for (const std::string& p : g.problems) std::cerr << "oil_sand_cyclic: " << p << "\n";
        std::cerr << "oil_sand_cyclic: " << g.problems.size() << " of " << run.tasks().size()
                  << " tasks did not succeed: no summary written (the files written so far are "
                     "kept)\n";
        return g.exit_code;
    }
    const std::string checkpoint_dir = run.checkpoint_dir();
    if (stage == "prepare") {
        fs::remove_all(checkpoint_dir);
        return 0;
    }
    if (stage == "test") g.results.prepared = std::move(earlier);
    g.results.calibrations = run.calibrations();
    g.results.sample_sizes = run.sample_sizes();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
    flagship::write_summary(dir, study, g.results.cases);
    flagship::write_report(dir + "report.md", study, g.results, seconds);
    fs::remove_all(checkpoint_dir); // the study is complete: nothing to resume
    std::cout << "wrote " << dir << "summary.csv and report.md in " << seconds << " s\n";
    for (const flagship::CaseRecord& r : g.results.cases)
        for (const std::string& w : r.warnings)
            std::cerr << "oil_sand_cyclic: warning: " << w << " (report.md)\n";
    return 0;
}

} // namespace

int main(int argc, char** argv) {
#ifdef VISCODEM_WITH_MPI
    flagship::mpi::Session mpi(argc, argv);
    const bool ranks = mpi.size > 1;
    const int rank = mpi.rank;
#else
    if (const auto refusal = flagship::refuse_without_mpi("oil_sand_cyclic")) {
        std::cerr << *refusal << "\n";
        return 1;
    }
    const bool ranks = false;
    const int rank = 0;
#endif
    CLI::App app{"Oil-sand cyclic compression: |E*| and phase angle at several temperatures and "
                 "frequencies"};
    std::string config_path, out_dir = "out/oil_sand_cyclic", stage = "all";
    app.add_option("--config", config_path, "TOML config")->required();
    app.add_option("--out", out_dir, "output folder");
    app.add_option("--stage", stage, "prepare, test or all")
        ->check(CLI::IsMember({"prepare", "test", "all"}));
    bool resume = false;
    app.add_flag("--resume", resume,
                 "go on from the checkpoints of a run of this config that was stopped");
    std::size_t every_steps = 0;
    double every_seconds = -1.0;
    app.add_option("--checkpoint-every-steps", every_steps,
                   "a checkpoint every N steps of each stage (0: not by steps; default: "
                   "[checkpoint] every_steps)");
    app.add_option("--checkpoint-every-seconds", every_seconds,
                   "a checkpoint every S seconds of wall time (0: not by time; default: "
                   "[checkpoint] every_seconds)")
        ->check(CLI::NonNegativeNumber);
    double rank_timeout = 60.0;
    app.add_option("--rank-timeout-seconds", rank_timeout,
                   "under MPI: give up a rank that sends nothing for this long while it holds "
                   "tasks (it sends every second while it runs)")
        ->check(CLI::PositiveNumber);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // Every rank parses the same line: one message is enough.
        return rank == 0 ? app.exit(e) : (e.get_exit_code() ? e.get_exit_code() : 0);
    }
    const auto clock0 = std::chrono::steady_clock::now();

    // Every process reads the config and calibrates the bitumen: each runs any task.
    flagship::Study study;
    std::optional<flagship::StudyRun> run;
    std::vector<flagship::PreparedRecord> earlier;
    int slots = 1;
    const std::string dir = out_dir + "/";
    const auto setup = [&] {
        Config cfg = Config::load(config_path);
        study = flagship::read_study(cfg, fs::path(config_path).parent_path());
        fs::create_directories(out_dir);
        CheckpointOptions checkpoints = study.checkpoint;
        if (app.count("--checkpoint-every-steps")) checkpoints.every_steps = every_steps;
        if (every_seconds >= 0.0) checkpoints.every_seconds = every_seconds;
        checkpoints.resume = resume;
        run.emplace(study, config_path, dir, stage, resume, checkpoints);
        // Tasks run `threads` at a time (per rank under MPI), each a serial simulation (a few
        // hundred bodies do not gain from a threaded force loop). Ranks sharing a node share
        // its cores.
        int per_node = 1;
#ifdef VISCODEM_WITH_MPI
        per_node = mpi.ranks_on_node;
#endif
        slots = study.threads > 0
                    ? study.threads
                    : (ranks ? std::max(1, int(std::thread::hardware_concurrency()) / per_node)
                             : flagship::available_threads());
        run->calibrate(slots);
        if (rank != 0) return;
        // A fresh run must not leave an older run's checkpoints for a later --resume to take.
        if (!resume) fs::remove_all(run->checkpoint_dir());
        fs::create_directories(run->checkpoint_dir());
        // plot.py overlays out/measured.csv: the config's file, or none (not an earlier run's).
        if (!study.measured_csv.empty()) {
            const fs::path copy = dir + "measured.csv";
            if (!(fs::exists(copy) && fs::equivalent(study.measured_csv, copy)))
                fs::copy_file(study.measured_csv, copy, fs::copy_options::overwrite_existing);
        } else
            fs::remove(dir + "measured.csv");
        if (stage == "test") earlier = run->earlier_prepared();
    };

    if (!ranks) {
        try {
            setup();
            flagship::Schedule schedule(run->needs());
            flagship::ScheduleFeed feed(schedule);
            flagship::run_slots(feed, slots, [&](std::size_t k) { return run->run(k, 0, ""); });
            return finish(study, *run, schedule, feed.outcomes(), dir, stage, std::move(earlier),
                          false, clock0);
        } catch (const std::exception& e) {
            std::cerr << "oil_sand_cyclic: " << e.what() << "\n";
            return 1;
        }
    }
#ifdef VISCODEM_WITH_MPI
    if (const int code = flagship::mpi::together(mpi, setup)) return code;
    const std::string prefix = detail::concat("rank ", rank, ": ");
    const auto run_task = [&](std::size_t k) { return run->run(k, rank, prefix); };
    if (rank != 0) {
        const auto [handout, tasks] = flagship::mpi::work(slots, run_task);
        std::cout << prefix << tasks << " tasks; " << 1e3 * handout
                  << " ms each from asking rank 0 to getting one it had ready" << std::endl;
        return 0;
    }
    try {
        std::cout
            << "oil_sand_cyclic: " << run->tasks().size() << " tasks on " << mpi.size << " ranks, "
            << slots << " at a time on rank 0 (ready after "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count()
            << " s)" << std::endl;
        flagship::Schedule schedule(run->needs());
        flagship::ScheduleFeed feed(schedule);
        const std::vector<int> lost =
            flagship::mpi::manage(*run, feed, mpi.size, slots, rank_timeout, run_task);
        const int code = finish(study, *run, schedule, feed.outcomes(), dir, stage,
                                std::move(earlier), true, clock0);
        if (!lost.empty()) MPI_Abort(MPI_COMM_WORLD, code ? code : 3); // they cannot finalise
        return code;
    } catch (const std::exception& e) {
        std::cerr << "oil_sand_cyclic: " << e.what() << "\n";
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
#endif
    return 0;
}
