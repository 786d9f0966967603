// Cookbook: a rigid clump (sample/clump.hpp) thrown spinning into a box: free flight, impact,
// rest on the floor.
//   cookbook_clump [--out DIR]   (default out/cookbook_clump)
// Writes DIR/clump.csv (pose, free-flight closed form, energies) and DIR/summary.csv.
//
// In flight the clump is a rigid body under gravity alone: x = x0 + u t, angle = omega t, and
// y = y0 + v t - g t^2 / 2 + g t dt / 2, the last term because the leapfrog integrator takes
// the given velocity as v(dt / 2). Its pebbles keep their distances whatever the forces, and
// kinetic + potential + stored elastic + dissipated energy stays the initial energy, to first
// order in dt (the dashpot's work is booked with the velocity of the step, the bodies move
// with the half-step one: about dt / contact duration = 0.6 % of an impact's dissipation).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "viscodem/contact/linear.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/exit_status.hpp"
#include "viscodem/sample/clump.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main(int argc, char** argv) try {
    const std::filesystem::path out =
        argc > 2 && std::string(argv[1]) == "--out" ? argv[2] : "out/cookbook_clump";
    std::filesystem::create_directories(out);

    // Three overlapping quartz pebbles [m]; exact union area, centroid and inertia.
    const std::vector<PebbleSpec> pebbles{
        {{0.100, 0.120}, 4e-3}, {{0.105, 0.121}, 3e-3}, {{0.101, 0.126}, 3.5e-3}};
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.2, 0.2});
    const std::size_t b = a.add_rigid_body(pebbles, clump_mass_properties(pebbles, 2650.0, 1.0));
    const Vec2 x0 = a.body_position[b], u0{0.05, 0.3}; // [m], [m/s]
    const double omega0 = 12.0, g = 9.81, dt = 1e-5;   // [rad/s], [m/s^2], [s]
    a.body_velocity[b] = u0;
    a.body_angular_velocity[b] = omega0;
    const Linear::Params floor{.normal_stiffness = 1e6,
                               .tangential_stiffness = 5e5,
                               .friction = 0.5,
                               .normal_damping_ratio = 0.3};
    Simulation<Linear> sim(a, {floor}, {.time_step = dt, .gravity = {0.0, -g}});

    const auto distances = [](const Assembly& s) {
        std::vector<double> d;
        for (std::size_t i = 0; i < s.pebble_count(); ++i)
            for (std::size_t j = i + 1; j < s.pebble_count(); ++j)
                d.push_back(norm(s.pebble_position[j] - s.pebble_position[i]));
        return d;
    };
    const std::vector<double> d0 = distances(sim.assembly());
    const double energy0 = sim.assembly().kinetic_energy() + sim.gravitational_potential();
    CsvWriter csv((out / "clump.csv").string(),
                  {"time_s", "x_m", "y_m", "angle_rad", "free_flight_y_m", "kinetic_energy_J",
                   "energy_balance_J", "in_flight"});
    bool flying = true;
    double position_error = 0.0, angle_error = 0.0, shape_error = 0.0, balance = 0.0;
    double floor_sum = 0.0;              // over the last 0.1 s
    sim.run(100000, [&](const auto& s) { // 1 s
        const Assembly& as = s.assembly();
        const double t = s.time();
        for (const Wall& w : as.walls) flying = flying && w.contact_count == 0;
        const double y_free = x0.y + u0.y * t - 0.5 * g * t * t + 0.5 * g * t * dt;
        if (flying) {
            position_error = std::max({position_error, std::fabs(as.body_position[b].y - y_free),
                                       std::fabs(as.body_position[b].x - (x0.x + u0.x * t))});
            angle_error = std::max(angle_error, std::fabs(as.body_angle[b] - omega0 * t));
        }
        const std::vector<double> d = distances(as);
        for (std::size_t k = 0; k < d.size(); ++k)
            shape_error = std::max(shape_error, std::fabs(d[k] - d0[k]) / d0[k]);
        balance = as.kinetic_energy() + s.gravitational_potential() + s.stored_energy() +
                  s.energy_ledger().contact_dissipation - energy0;
        if (s.step_count() > 90000) floor_sum += -as.walls[0].force.y / 10000.0;
        if (s.step_count() % 200 == 0)
            csv.row({t, as.body_position[b].x, as.body_position[b].y, as.body_angle[b], y_free,
                     as.kinetic_energy(), balance, double(flying)});
    });

    const double weight = g * sim.assembly().body_mass[b];
    require_finite_result("flight position error [m]", position_error);
    require_finite_result("energy balance [J]", balance);
    require_finite_result("mean floor force [N]", floor_sum);
    std::printf("free flight: largest deviation from the closed form %.3g m, angle %.3g rad\n",
                position_error, angle_error);
    std::printf("shape: pebble distances constant to %.3g (relative)\n", shape_error);
    std::printf("energy: KE + PE + stored + dissipated - E0 = %.3g J of E0 = %.4g J; dissipated "
                "%.4g J\n",
                balance, energy0, sim.energy_ledger().contact_dissipation);
    std::printf("at rest: kinetic energy %.3g J, floor carries %.6g N of the weight %.6g N\n",
                sim.assembly().kinetic_energy(), floor_sum, weight);
    CsvWriter summary((out / "summary.csv").string(),
                      {"flight_position_error_m", "flight_angle_error_rad", "shape_error",
                       "energy_balance_J", "initial_energy_J", "kinetic_energy_J", "weight_N",
                       "mean_floor_force_N"});
    summary.row({position_error, angle_error, shape_error, balance, energy0,
                 sim.assembly().kinetic_energy(), weight, floor_sum});
    return 0;
} catch (...) {
    return failure_exit("cookbook_clump");
}
