// The oil-sand sample: micrograph or sieve curve -> assembly -> isotropic consolidation.
//   oil_sand_sample --config examples/oil_sand_sample/quick.toml --out out/oil_sand_sample
// Writes report.json, consolidation_history.csv, sample.vds (io/sample_file.hpp), phases.png.
// The consolidation writes checkpoint.vds ([checkpoint] or --checkpoint-every-*); a run killed at
// any moment and started again with --resume goes on from it, and writes what an uninterrupted
// run writes, byte for byte (same thread count; report.json holds wall times).
// All shipped inputs are SYNTHETIC (data/README.md).
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/report.hpp"
#include "viscodem/oilsand/run_config.hpp"

using namespace viscodem;

int main(int argc, char** argv) try {
    CLI::App app{"Build an oil-sand sample and consolidate it to an isotropic stress"};
    std::string config_path, out_dir;
    app.add_option("--config", config_path, "TOML config")->required();
    app.add_option("--out", out_dir, "output folder")->required();
    bool resume = false;
    app.add_flag("--resume", resume, "go on from the checkpoint of a run that was stopped");
    std::size_t every_steps = 0;
    double every_seconds = -1.0;
    app.add_option("--checkpoint-every-steps", every_steps,
                   "a checkpoint every N steps (0: not by steps; default: [checkpoint] "
                   "every_steps)");
    app.add_option("--checkpoint-every-seconds", every_seconds,
                   "a checkpoint every S seconds of wall time (0: not by time; default: "
                   "[checkpoint] every_seconds)")
        ->check(CLI::NonNegativeNumber);
    CLI11_PARSE(app, argc, argv);
    const auto t0 = std::chrono::steady_clock::now();

    Config cfg = Config::load(config_path);
    oilsand::RunConfig rc =
        oilsand::read_run_config(cfg, std::filesystem::path(config_path).parent_path());
    std::filesystem::create_directories(out_dir);
    const std::string dir = out_dir + "/";
    rc.consolidation.history_csv = dir + "consolidation_history.csv";
    CheckpointOptions& checkpoint = rc.checkpoint;
    if (app.count("--checkpoint-every-steps")) checkpoint.every_steps = every_steps;
    if (every_seconds >= 0.0) checkpoint.every_seconds = every_seconds;
    checkpoint.path = dir + "checkpoint.vds";
    checkpoint.resume = resume;
    checkpoint.fingerprint = oilsand::config_fingerprint(config_path);
    // A fresh run must not leave an older run's checkpoint for a later --resume to take.
    if (!resume) {
        std::filesystem::remove(checkpoint.path);
        std::filesystem::remove(checkpoint.path + ".tmp");
    } else if (std::filesystem::exists(checkpoint.path)) {
        std::cout << "resuming from " << checkpoint.path << "\n";
    }

    const oilsand::OilSandSample sample = oilsand::build_sample(rc);
    std::cout << "sample: " << sample.clumps << " clumps, " << sample.discs << " bitumen discs, "
              << sample.water_pebbles << " water pebbles, " << sample.assembly.pebble_count()
              << " pebbles (SYNTHETIC input)\n";
    const oilsand::BitumenCalibration cal = oilsand::calibrate_bitumen(rc.model);
    const oilsand::ConsolidationResult r =
        oilsand::consolidate(sample, rc.model, cal, rc.consolidation, checkpoint);

    save_sample(r.state, dir + "sample.vds");
    Assembly picture = r.state.assembly; // drawn by material: wet pebbles are quartz
    for (auto& ph : picture.pebble_phase) ph = oilsand::material(ph);
    const double pixel = rc.pixel_size > 0.0 ? rc.pixel_size : 0.25 * rc.model.bitumen_disc_radius;
    write_phase_png(picture, dir + "phases.png", pixel, sample.water, sample.lower, sample.upper);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    oilsand::write_report_json(dir + "report.json", sample, rc.model, cal, rc.consolidation, r,
                               total);
    // The run is complete: nothing to resume (nor a temporary file of a write a kill cut off).
    std::filesystem::remove(checkpoint.path);
    std::filesystem::remove(checkpoint.path + ".tmp");
    std::cout << (r.converged ? "consolidated" : "NOT converged") << " in " << r.steps << " steps ("
              << r.consolidation_time << " s, " << r.consolidation_time / r.relaxation_time
              << " bitumen relaxation times), dt = " << r.time_step << " s (dt/dt_crit "
              << r.dt_over_dt_crit << ", uniform mass scaling " << r.mass_scaling_max
              << "x), walls " << r.wall_stress.bottom << " " << r.wall_stress.right << " "
              << r.wall_stress.top << " " << r.wall_stress.left << " Pa, contacts "
              << r.contact_stress_tensor.mean() << " Pa, " << total << " s\n";
    return r.converged ? 0 : 3;
} catch (const viscodem::instability_error& e) {
    std::cerr << "oil_sand_sample: unstable: " << e.what()
              << "\n(the files written so far are kept)\n";
    return 2;
} catch (const std::exception& e) {
    std::cerr << "oil_sand_sample: " << e.what() << "\n";
    return 1;
}
