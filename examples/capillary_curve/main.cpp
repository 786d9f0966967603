// Force-gap curve of one water bridge, through the real engine: two discs touch, the bridge
// forms, and the second disc (kinematic, driven by its velocity) is pulled away past rupture.
//
//   capillary_curve --config capillary_curve.toml --out DIR
//   -> DIR/capillary.csv (gap_m, force_N; attraction positive), DIR/summary.toml
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "viscodem/contact/capillary.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
struct Curve {
    std::vector<double> gap, force;
    double rupture_lo = 0.0, rupture_hi = 0.0; // last gap with a bridge, first without [m]
};

template <class Formula>
Curve run(double r1, double r2, const capillary::Params& p, std::vector<double> targets) {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = r1, .density = 2650.0});
    a.add_disc({.center = {r1 + r2, 0.0}, .radius = r2, .density = 2650.0}); // touching
    a.make_kinematic(0);
    a.make_kinematic(1);
    const double dt = 1e-6; // [s]; kinematic discs: any step is stable
    Simulation<Capillary<Formula>> sim(a, {p}, {.time_step = dt, .log = nullptr});
    const double sc = Capillary<Formula>::reach(p, r1, r2);
    // Sample the requested gaps, with steps of at most sc/2000 in between so the rupture is
    // located to that resolution, and go on past rupture whatever was requested.
    const double last = std::max(targets.empty() ? 0.0 : targets.back(), 1.05 * sc);
    Curve c;
    auto& x = sim.assembly().body_position;
    double gap = 0.0;
    bool bridge = false;
    std::size_t next = 0;
    const auto step_to = [&](double g) {
        sim.assembly().body_velocity[1] = {(g - gap) / dt, 0.0};
        sim.step();
        gap = x[1].x - x[0].x - r1 - r2;
        const double f = sim.assembly().body_force[0].x; // pulls disc 0 towards disc 1: > 0
        require_finite_result(detail::concat("the bridge force at gap ", gap, " m [N]"), f);
        if (f > 0.0) {
            bridge = true;
            c.rupture_lo = gap;
        } else if (bridge && c.rupture_hi == 0.0) {
            c.rupture_hi = gap;
        }
        return f;
    };
    step_to(0.0); // the touch: the bridge forms
    while (next < targets.size() && targets[next] <= 0.0) {
        c.gap.push_back(gap);
        c.force.push_back(sim.assembly().body_force[0].x);
        ++next;
    }
    const double h = sc / 2000.0;
    while (gap < last) {
        const double goal = next < targets.size() ? std::min(targets[next], gap + h) : gap + h;
        const double f = step_to(goal);
        if (next < targets.size() && goal == targets[next]) {
            c.gap.push_back(gap);
            c.force.push_back(f);
            ++next;
        }
    }
    // The rupture gap is a result: a bridge that never formed, or never broke, has none.
    if (!bridge || !(c.rupture_hi > 0.0))
        throw result_error(detail::concat(
            "the engine saw ", bridge ? "the bridge hold up to " : "no bridge up to ", gap,
            " m (the law's rupture distance ", sc, " m): no rupture gap to report"));
    return c;
}
} // namespace

int main(int argc, char** argv) try {
    CLI::App app{"Force-gap curve of a pendular water bridge between two discs"};
    std::string config_path, out_dir;
    app.add_option("--config", config_path, "TOML settings")->required();
    app.add_option("--out", out_dir, "output folder")->required();
    CLI11_PARSE(app, argc, argv);

    Config cfg = Config::load(config_path);
    const double r1 = cfg.get<double>("radius1_m"), r2 = cfg.get<double>("radius2_m");
    require_positive("radius1_m", r1);
    require_positive("radius2_m", r2);
    capillary::Params p;
    p.bridge_volume = cfg.get<double>("volume_m3");
    require_positive("volume_m3", p.bridge_volume);
    p.surface_tension = cfg.get<double>("surface_tension_N_per_m");
    require_positive("surface_tension_N_per_m", p.surface_tension);
    p.contact_angle_deg = cfg.get<double>("contact_angle_deg");
    require_in_range("contact_angle_deg", p.contact_angle_deg, 0.0, 90.0);
    const std::string formula = cfg.get_or<std::string>("formula", "willett");
    p.rupture = capillary::parse_rupture(cfg.get_or<std::string>("rupture", "lian"));
    const bool by_points = cfg.has("points"), by_list = cfg.has("gaps_m");
    const int n = int(cfg.get_integer_in("points", 0, 2, 1000000));
    std::vector<double> gaps = cfg.get_or("gaps_m", std::vector<double>{});
    cfg.finish();
    if (by_points == by_list)
        throw input_error(config_path + ": give exactly one of 'points' and 'gaps_m'");
    if (by_list && gaps.empty()) throw input_error(config_path + ": gaps_m is empty");
    const double sc = Capillary<>::reach(p, r1, r2); // rupture does not depend on the formula
    if (by_points) {
        if (n < 2) throw input_error(detail::concat(config_path, ": points must be >= 2, got ", n));
        for (int k = 0; k < n; ++k) gaps.push_back(1.25 * sc * k / (n - 1));
    }
    for (std::size_t k = 0; k < gaps.size(); ++k) {
        require_non_negative(detail::concat("gaps_m[", k, "] [m]"), gaps[k]);
        if (k > 0 && gaps[k] <= gaps[k - 1])
            throw input_error(detail::concat(config_path, ": gaps_m must increase, got ",
                                             gaps[k - 1], " then ", gaps[k]));
    }

    const Curve c =
        capillary::with_formula(formula, [&](auto f) { return run<decltype(f)>(r1, r2, p, gaps); });

    std::filesystem::create_directories(out_dir);
    CsvWriter csv(out_dir + "/capillary.csv", {"gap_m", "force_N"});
    for (std::size_t k = 0; k < c.gap.size(); ++k) csv.row({c.gap[k], c.force[k]});
    std::ofstream summary(out_dir + "/summary.toml");
    summary.precision(10);
    summary << "formula = \"" << formula << "\"\nrupture = \"" << capillary::rupture_name(p.rupture)
            << "\"\nnotes = \"capillary.csv: force attractive positive; the sphere formula applied "
               "to discs unchanged (2D policy 'sphere', docs/contact-laws.md)\""
            << "\n# measured in the engine: midpoint of the last gap with a bridge and the first "
               "without\nrupture_gap_m = "
            << 0.5 * (c.rupture_lo + c.rupture_hi)
            << "\nrupture_gap_resolution_m = " << 0.5 * (c.rupture_hi - c.rupture_lo)
            << "\nrupture_gap_law_m = " << sc << "\ncontact_force_N = " << c.force.front() << "\n";
    std::cout << formula << ": F(0) = " << c.force.front() << " N, rupture at "
              << 0.5 * (c.rupture_lo + c.rupture_hi) << " m (law: " << sc << " m)\n";
    return 0;
} catch (const std::exception& e) {
    std::cerr << "capillary_curve: " << e.what() << "\n";
    return 2;
}
