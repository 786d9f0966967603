// Cookbook: gravity pour. Polydisperse quartz discs rain into a walled box and come to rest;
// the packing fraction is measured in a window inside the pile (measure/porosity.hpp).
//   cookbook_pour [--out DIR] [--time-step-fraction F]
// DIR: default out/cookbook_pour. F in (0, 1]: dt kept at F x dt_crit (Settings::auto_time_step)
// instead of the fixed 1e-5 s. Writes DIR/history.csv (time, dt, dt/dt_crit, kinetic energy,
// packing fraction, floor force) and DIR/summary.csv.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include "viscodem/contact/linear.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/exit_status.hpp"
#include "viscodem/io/history.hpp"
#include "viscodem/measure/porosity.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
// Friction between grains; frictionless walls, so that at rest the floor alone carries the
// weight (no Janssen arching onto the side walls) and the check is a closed form.
using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;

/// The --time-step-fraction value, refused by name unless a number in (0, 1].
double time_step_fraction(const std::string& text) {
    double f = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), f);
    if (r.ec != std::errc{} || r.ptr != text.data() + text.size() || !(f > 0.0 && f <= 1.0))
        throw input_error(detail::concat("--time-step-fraction (dt / dt_crit) must be a number in "
                                         "(0, 1], got '",
                                         text, "'"));
    return f;
}

int main(int argc, char** argv) try {
    std::filesystem::path out = "out/cookbook_pour";
    std::optional<AutoTimeStep> automatic;
    for (int k = 1; k < argc; k += 2) {
        const std::string key = argv[k];
        if (k + 1 >= argc || (key != "--out" && key != "--time-step-fraction"))
            throw input_error(detail::concat("usage: cookbook_pour [--out DIR] "
                                             "[--time-step-fraction F]; got '",
                                             key, "'", k + 1 >= argc ? " without a value" : ""));
        if (key == "--out")
            out = argv[k + 1];
        else
            automatic = AutoTimeStep{.fraction = time_step_fraction(argv[k + 1])};
    }
    std::filesystem::create_directories(out);

    const double width = 0.05, height = 0.12; // [m]
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {width, height});
    // Radii 0.7-1.3 mm: a size spread wide enough that the discs cannot crystallise. By hand
    // from the engine, which is portable, unlike the std:: distributions.
    std::mt19937 rng(7);
    const auto uniform = [&] { return double(rng()) / 4294967296.0; };
    for (int j = 0; j < 28; ++j)
        for (int i = 0; i < 18; ++i)
            a.add_disc({.center = {(i + 0.5) * 2.75e-3 + 0.2e-3 * (uniform() - 0.5),
                                   (j + 0.5) * 2.75e-3 + 1e-3},
                        .radius = 0.7e-3 + 0.6e-3 * uniform(),
                        .density = 2650.0});

    const Linear::Params grains{.normal_stiffness = 1e6,     // [N/m]
                                .tangential_stiffness = 5e5, // [N/m]
                                .friction = 0.5,
                                .normal_damping_ratio = 0.3};
    const Linear::Params walls{.normal_stiffness = 1e6, .normal_damping_ratio = 0.3};
    Simulation<Laws> sim(a, {grains, walls},
                         {.time_step = 1e-5, .auto_time_step = automatic, .gravity = {0.0, -9.81}});

    // Inside the pile: 3 mean diameters from the walls (their layering), below its top.
    const RectangleRegion window{{6e-3, 6e-3}, {width - 6e-3, 30e-3}};
    const auto fraction = [&](const auto& s) { return packing_fraction(s.assembly(), window); };
    const auto floor = [](const auto& s) { return 0.0 - s.assembly().walls[0].force.y; }; // [N]
    HistoryRecorder<decltype(sim)> history((out / "history.csv").string(), 500,
                                           {history::time(), history::time_step(),
                                            history::time_step_ratio(), history::kinetic_energy()});
    history.add({"packing_fraction", fraction});
    history.add({"floor_force_N", floor});
    // Mean floor force over the last 0.1 s, by time (dt may change): the vibration averages out.
    const double duration = 0.8, last = 0.1; // [s]
    double floor_sum = 0.0, printed = 0.0;
    const auto watch = [&](const auto& s) {
        if (s.time() > duration - last + 0.5 * s.time_step())
            floor_sum += floor(s) * s.time_step() / last;
        if (s.time() >= printed + 0.1 - 0.5 * s.time_step()) {
            printed += 0.1;
            std::printf(
                "t = %.2f s: kinetic energy %.3e J, packing fraction %.4f, dt/dt_crit %.3f\n",
                s.time(), s.assembly().kinetic_energy(), fraction(s),
                s.time_step() / s.critical_time_step());
        }
    };
    const double potential0 = sim.gravitational_potential();
    history.record(sim); // the initial state as the first row
    sim.run_until([&](const auto& s) { return s.time() >= duration - 0.5 * s.time_step(); },
                  10'000'000, history, watch);
    history.record(sim); // the last state (with an automatic dt, not a multiple of 500 steps)

    const Assembly& rest = sim.assembly();
    double weight = 0.0, top = 0.0;
    for (double m : rest.body_mass) weight += 9.81 * m;
    for (std::size_t p = 0; p < rest.pebble_count(); ++p)
        top = std::max(top, rest.pebble_position[p].y + rest.pebble_radius[p]);
    const double drop = potential0 - sim.gravitational_potential();
    const double kinetic = sim.assembly().kinetic_energy(), phi = fraction(sim);
    if (!(drop > 0.0) || !(phi > 0.0))
        throw result_error(detail::concat("the discs did not pour: potential-energy drop ", drop,
                                          " J, packing fraction in the window ", phi));
    std::printf("at rest: kinetic energy %.3e J = %.2e of the potential-energy drop %.4g J\n",
                kinetic, kinetic / drop, drop);
    std::printf("floor carries %.6g N (mean of the last 0.1 s) of the weight %.6g N (ratio %.6f)\n",
                floor_sum, weight, floor_sum / weight);
    std::printf("packing fraction %.4f (porosity %.4f) in [%g, %g] x [%g, %g] m; pile top %.4g m\n",
                phi, 1 - phi, window.lower.x, window.upper.x, window.lower.y, window.upper.y, top);
    std::printf("%zu steps to t = %.4g s, dt %s\n", sim.step_count(), sim.time(),
                automatic ? detail::concat("kept at ", automatic->fraction, " x dt_crit").c_str()
                          : "fixed at 1e-5 s");
    CsvWriter summary((out / "summary.csv").string(),
                      {"packing_fraction", "kinetic_energy_J", "potential_energy_drop_J",
                       "weight_N", "mean_floor_force_N", "window_top_m", "pile_top_m", "steps",
                       "time_step_fraction"});
    summary.row({phi, kinetic, drop, weight, floor_sum, window.upper.y, top,
                 double(sim.step_count()), automatic ? automatic->fraction : 0.0});
    return 0;
} catch (...) {
    return failure_exit("cookbook_pour");
}
