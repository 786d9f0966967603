#pragma once
// The peer benchmark problem of shared/bench/peers (README there): discs in a periodic square box,
// LAMMPS gran/hooke/history 1e5 NULL 4000 NULL 0.5 1, velocity Verlet, dt = 1e-5 s, skin 1e-4 m.
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "viscodem/contact/linear.hpp"
#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"

namespace viscodem::peer {

inline Linear::Params contact_law() {
    const double kn = 1.0e5;
    return {.normal_stiffness = kn,
            .tangential_stiffness = 2.0 / 7.0 * kn,
            .friction = 0.5,
            .normal_damping_rate = 4000.0,
            .tangential_damping_rate = 2000.0,
            .no_tension = false,
            .friction_on_total_normal_force = true};
}
inline constexpr double time_step = 1.0e-5;
inline constexpr double skin = 1.0e-4;
inline constexpr double density = 2650.0;

/// Reads work/init_N.txt: "# N xlo xhi ylo yhi", the numbers, "# id radius x y vx vy", rows.
inline Assembly read_init(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw input_error("cannot read init file '" + path + "'");
    std::string line;
    const auto next_data_line = [&]() {
        while (std::getline(in, line))
            if (!line.empty() && line[0] != '#') return true;
        return false;
    };
    if (!next_data_line()) throw input_error(path + ": no header line");
    std::size_t n = 0;
    double xlo, xhi, ylo, yhi;
    std::istringstream(line) >> n >> xlo >> xhi >> ylo >> yhi;
    Assembly a;
    a.domain = Domain::periodic({xlo, ylo}, {xhi, yhi});
    for (std::size_t k = 0; k < n; ++k) {
        if (!next_data_line()) throw input_error(path + ": fewer disc lines than N");
        long id;
        double r, x, y, vx, vy;
        std::istringstream s(line);
        if (!(s >> id >> r >> x >> y >> vx >> vy))
            throw input_error(path + ": bad line '" + line + "'");
        a.add_disc({.center = {x, y}, .radius = r, .density = density, .velocity = {vx, vy}});
    }
    return a;
}

/// A jittered square lattice of discs, radii uniform in [0.4, 0.6] mm, packing fraction phi, in a
/// periodic box; velocities uniform in [-0.01, 0.01] m/s. For benchmarks without the peer files.
inline Assembly lattice(std::size_t n, double phi = 0.85, unsigned seed = 1) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> r(n);
    double area = 0.0;
    for (auto& x : r) {
        x = 0.4e-3 + 0.2e-3 * u(rng);
        area += 3.141592653589793 * x * x;
    }
    const double side = std::sqrt(area / phi);
    const std::size_t per_row = static_cast<std::size_t>(std::ceil(std::sqrt(double(n))));
    const double h = side / per_row;
    Assembly a;
    a.domain = Domain::periodic({0.0, 0.0}, {side, side});
    for (std::size_t k = 0; k < n; ++k)
        a.add_disc({.center = {(k % per_row + 0.5) * h, (k / per_row + 0.5) * h},
                    .radius = r[k] * std::min(1.0, 0.5 * h / r[k] * 1.01),
                    .density = density,
                    .velocity = {0.02 * (u(rng) - 0.5), 0.02 * (u(rng) - 0.5)}});
    return a;
}

} // namespace viscodem::peer
