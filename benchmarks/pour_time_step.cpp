// Fixed against automatic time step on a pour (docs/performance.md, "Automatic time step"):
// N polydisperse quartz discs (Linear with friction, damping ratio 0.3) rain into a walled box
// under gravity, on one thread, to the same physical time, three ways:
//   fixed-start  dt = F x dt_crit of the loose start, fixed (what a user picks before the run;
//                dt/dt_crit drifts up as the discs gather neighbours),
//   automatic    Settings::auto_time_step at F,
//   fixed-safe   dt = F x dt_crit of the settled pile, fixed (the largest fixed step that keeps
//                dt/dt_crit at F or below throughout: the automatic run's smallest step).
// Prints steps, wall time, ns per particle-step, the range of dt/dt_crit, the pile's state at the
// end, and the ratios of steps and times against the automatic run, all measured in this run.
//   pour_time_step [--discs 2000] [--fraction 0.3] [--time 0.6]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "viscodem/contact/linear.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;
const Laws::params_type laws{Linear::Params{.normal_stiffness = 1e6,
                                            .tangential_stiffness = 5e5,
                                            .friction = 0.5,
                                            .normal_damping_ratio = 0.3},
                             Linear::Params{.normal_stiffness = 1e6, .normal_damping_ratio = 0.3}};

/// `discs` discs of radius 0.7-1.3 mm on a loose grid 36 wide, in a box 0.1 m wide.
Assembly pour_sample(int discs) {
    const int columns = 36, rows = (discs + columns - 1) / columns;
    const double pitch = 2.75e-3, width = columns * pitch;
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {width, (rows + 2) * pitch});
    std::mt19937 rng(7);
    const auto uniform = [&] { return double(rng()) / 4294967296.0; };
    for (int k = 0; k < discs; ++k)
        a.add_disc({.center = {(k % columns + 0.5) * pitch + 0.2e-3 * (uniform() - 0.5),
                               (k / columns + 0.5) * pitch + 1e-3},
                    .radius = 0.7e-3 + 0.6e-3 * uniform(),
                    .density = 2650.0});
    return a;
}

struct Result {
    std::size_t steps = 0, dt_changes = 0;
    double seconds = 0.0, lowest = 1e300, highest = 0.0, smallest_dt = 1e300, kinetic = 0.0;
    std::vector<std::pair<double, double>> dt_from; ///< (time, dt) at each change of dt
};

Result pour(int discs, std::optional<AutoTimeStep> automatic, double dt, double t_end) {
    Simulation<Laws> sim(pour_sample(discs), laws,
                         {.time_step = dt,
                          .auto_time_step = automatic,
                          .gravity = {0.0, -9.81},
                          .threads = 1,
                          .log = nullptr});
    Result r;
    // dt/dt_crit sampled every 1000 steps (critical_time_step() is a pass over the contacts).
    const auto watch = [&](const auto& s) {
        if (r.dt_from.empty() || r.dt_from.back().second != s.time_step())
            r.dt_from.emplace_back(s.time(), s.time_step());
        r.smallest_dt = std::min(r.smallest_dt, s.time_step());
        if (s.step_count() % 1000) return;
        const double ratio = s.time_step() / s.critical_time_step();
        r.lowest = std::min(r.lowest, ratio);
        r.highest = std::max(r.highest, ratio);
    };
    const auto start = std::chrono::steady_clock::now();
    r.steps = sim.run_until([&](const auto& s) { return s.time() >= t_end - 0.5 * s.time_step(); },
                            100'000'000, watch);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.kinetic = sim.assembly().kinetic_energy();
    r.dt_changes = r.dt_from.size() - 1;
    return r;
}

void print(const char* name, const Result& r, int discs, const Result& reference) {
    std::printf("%-13s %9zu steps %8.2f s %7.1f ns/particle-step  dt/dt_crit %.3f-%.3f  "
                "kinetic %.3e J  steps/auto %.3f  time/auto %.3f\n",
                name, r.steps, r.seconds, 1e9 * r.seconds / (double(r.steps) * discs), r.lowest,
                r.highest, r.kinetic, double(r.steps) / double(reference.steps),
                r.seconds / reference.seconds);
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Fixed against automatic time step on a pour"};
    int discs = 2000;
    double fraction = 0.3, t_end = 0.6;
    app.add_option("--discs", discs, "number of discs")->check(CLI::Range(36, 1000000));
    app.add_option("--fraction", fraction, "dt / dt_crit")->check(CLI::Range(1e-3, 1.0));
    app.add_option("--time", t_end, "physical time [s]")->check(CLI::PositiveNumber);
    CLI11_PARSE(app, argc, argv);

    const Settings probe{.time_step = 1e-300, .log = nullptr};
    const double loose = Simulation<Laws>(pour_sample(discs), laws, probe).critical_time_step();
    std::printf("pour: %d discs, %.2f s, one thread, fraction %.2f; dt_crit of the loose start "
                "%.4e s\n",
                discs, t_end, fraction, loose);
    const Result automatic = pour(discs, AutoTimeStep{.fraction = fraction}, 0.0, t_end);
    const Result start = pour(discs, std::nullopt, fraction * loose, t_end);
    const Result safe = pour(discs, std::nullopt, automatic.smallest_dt, t_end);
    print("automatic", automatic, discs, automatic);
    print("fixed-start", start, discs, automatic);
    print("fixed-safe", safe, discs, automatic);
    std::printf("fixed-start dt %.4e s, fixed-safe dt %.4e s (the automatic run's smallest)\n",
                fraction * loose, automatic.smallest_dt);
    // Why the automatic run saves little against fixed-safe here: dt is that of the single
    // critical body, which reaches its packed state early.
    double reached = t_end;
    for (const auto& [t, dt] : automatic.dt_from)
        if (dt <= 1.05 * automatic.smallest_dt) {
            reached = t;
            break;
        }
    std::printf("automatic: %zu changes of dt; within 5 %% of its smallest from t = %.4f s of "
                "%.2f s\n",
                automatic.dt_changes, reached, t_end);
}
