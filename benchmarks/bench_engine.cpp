// Google Benchmark cases: broad phase, force pass, full step, at N = 1e3, 1e4, 1e5 discs in a
// periodic jammed packing (phi = 0.85, the peer problem and its contact law). Rates read as
// particle-steps/s.
//   bench_engine --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "peer_problem.hpp"
#include "viscodem/detect/broad_phase.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
using PeerSim = Simulation<Linear, VelocityVerlet>;

// The peer start states (jammed packings) when benchmarks/peers/prepare.sh has made
// benchmarks/peers/work (or VISCODEM_PEER_WORK names it); otherwise a jittered lattice of the
// same discs.
Assembly start_state(std::size_t n) {
    const char* env = std::getenv("VISCODEM_PEER_WORK");
    const std::string dir = env ? env : std::string(VISCODEM_SOURCE_DIR) + "/benchmarks/peers/work";
    const std::string file = dir + "/init_" + std::to_string(n) + ".txt";
    Assembly a = std::ifstream(file).good() ? peer::read_init(file) : peer::lattice(n);
    a.sort_spatially(2.0 * 0.6e-3 + peer::skin);
    return a;
}

PeerSim make_sim(std::size_t n, int threads, std::size_t guard_interval = 64) {
    return PeerSim(start_state(n), {peer::contact_law()},
                   {.time_step = peer::time_step,
                    .skin = peer::skin,
                    .threads = threads,
                    .max_initial_overlap = 1.0,
                    .log = nullptr,
                    .guard = {.interval = guard_interval}});
}

void broad_phase(benchmark::State& st) {
    const Assembly a = start_state(static_cast<std::size_t>(st.range(0)));
    CellGrid grid;
    std::vector<PebblePair> pairs;
    for (auto _ : st) {
        grid.find_pairs(a.pebble_position, a.pebble_radius, a.pebble_body, a.domain, peer::skin,
                        pairs);
        benchmark::DoNotOptimize(pairs.data());
    }
    st.counters["particles_per_s"] =
        benchmark::Counter(double(st.range(0)), benchmark::Counter::kIsIterationInvariantRate);
    st.counters["pairs_per_particle"] = double(pairs.size()) / double(st.range(0));
}

void force_pass(benchmark::State& st) {
    PeerSim sim = make_sim(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
    for (auto _ : st) sim.compute_forces(false, peer::time_step);
    st.counters["particles_per_s"] =
        benchmark::Counter(double(st.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}

void full_step(benchmark::State& st) {
    PeerSim sim = make_sim(static_cast<std::size_t>(st.range(0)), static_cast<int>(st.range(1)));
    sim.run(200); // past the first rebuilds of the settling kick
    for (auto _ : st) sim.step();
    st.counters["particle_steps_per_s"] =
        benchmark::Counter(double(st.range(0)), benchmark::Counter::kIsIterationInvariantRate);
    st.counters["contacts_per_particle"] =
        2.0 * double(sim.active_contacts()) / double(st.range(0));
}

// The run guard's cost (simulation/run_guard.hpp): full steps with its checks every `interval`
// steps (arg 2; 0: none, 64: the default, 1: every step). The energy books are open here (Linear
// keeps its energy), so each check also evaluates the stored energy.
void full_step_guard(benchmark::State& st) {
    PeerSim sim =
        make_sim(static_cast<std::size_t>(st.range(0)), 1, static_cast<std::size_t>(st.range(1)));
    sim.run(200);
    for (auto _ : st) sim.step();
    st.counters["particle_steps_per_s"] =
        benchmark::Counter(double(st.range(0)), benchmark::Counter::kIsIterationInvariantRate);
    st.counters["energy_checks"] = double(sim.run_guard().energy_checks());
}
} // namespace

BENCHMARK(broad_phase)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(force_pass)->ArgsProduct({{1000, 10000, 100000}, {1, 2}})->Unit(benchmark::kMicrosecond);
BENCHMARK(full_step)->ArgsProduct({{1000, 10000, 100000}, {1, 2}})->Unit(benchmark::kMicrosecond);
BENCHMARK(full_step_guard)
    ->ArgsProduct({{10000, 100000}, {0, 64, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
