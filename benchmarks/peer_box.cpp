// Runs the peer benchmark problem exactly as shared/bench/peers/lammps/in.bench does and prints,
// last, "ns_per_particle_step=X contacts_per_particle=Y kinetic_energy_J=Z".
//   peer_box --init work/init_100000.txt --steps 2000 --threads 1
#include <chrono>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "peer_problem.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main(int argc, char** argv) {
    CLI::App app{"ViscoDEM on the 2D DEM peer benchmark problem"};
    std::string init;
    std::size_t steps = 2000;
    int threads = 1;
    app.add_option("--init", init, "start state work/init_N.txt")
        ->required()
        ->check(CLI::ExistingFile);
    app.add_option("--steps", steps, "time steps");
    app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
    CLI11_PARSE(app, argc, argv);
    try {
        Assembly a = peer::read_init(init);
        // Neighbours near in memory, as LAMMPS' atom sort gives it (ids do not enter the output).
        a.sort_spatially(2.0 * 0.6e-3 + peer::skin);
        const std::size_t n = a.body_count();
        Simulation<Linear, VelocityVerlet> sim(std::move(a), {peer::contact_law()},
                                               {.time_step = peer::time_step,
                                                .skin = peer::skin,
                                                .threads = threads,
                                                .max_initial_overlap = 0.2,
                                                .log = &std::cerr});
        const auto count_contacts = [&] {
            std::size_t c = 0;
            sim.for_each_contact([&](const ContactView& v) { c += v.overlap > 0.0; });
            return c;
        };
        const std::size_t start_pairs = count_contacts();
        const std::size_t builds0 = sim.neighbour_builds();
        const auto t0 = std::chrono::steady_clock::now();
        sim.run(steps);
        const double loop =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::size_t end_pairs = count_contacts();
        double ke = 0.0;
        const auto& as = sim.assembly();
        for (std::size_t b = 0; b < n; ++b)
            ke += 0.5 * as.body_mass[b] * squared_norm(as.body_velocity[b]);
        std::printf("loop_s=%.6f contact_pairs_start=%zu contact_pairs_end=%zu neigh_builds=%zu "
                    "threads=%d\n",
                    loop, start_pairs, end_pairs, sim.neighbour_builds() - builds0, sim.threads());
        std::printf("ns_per_particle_step=%.3f contacts_per_particle=%.4f kinetic_energy_J=%.8e\n",
                    loop * 1e9 / (double(n) * double(steps)), 2.0 * double(end_pairs) / double(n),
                    ke);
    } catch (const std::exception& e) {
        std::cerr << "peer_box: " << e.what() << "\n";
        return 1;
    }
}
