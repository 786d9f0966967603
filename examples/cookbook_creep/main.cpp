// Cookbook: constant-stress creep of a Burgers-bonded packing under a platen (StressPlatens).
//   cookbook_creep [--out DIR]   (default out/cookbook_creep)
// Writes DIR/creep.csv (time, strain, the closed form's strain) and DIR/summary.csv.
//
// Every contact (walls too) is one Burgers element, the shear one the normal one times 1/2,
// bonded (tension, no slider): a linear network with one time dependence, so by the
// correspondence principle the platen creeps as one contact does, scaled by the geometry.
// Consolidated at sigma_0 with linear springs k = K_m, the Burgers contacts start in that
// elastic state, as if sigma_0 had been applied at t = 0. The top platen's load then rises to
// sigma_1 over a short ramp, the other walls held, and the platen moves by
//   u(t) = (K_m / K_net) [F_0 (J(t) - 1 / K_m) + (F_1 - F_0) (ramp conv J)(t)],
// J the contact's creep compliance (the ramp convolved with it: burgers::ramp_creep_recovery),
// K_net the network's static stiffness against the platen with springs (K_m, K_m / 2)
// (measure/network_stiffness.hpp). No fitted constant.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/exit_status.hpp"
#include "viscodem/measure/network_stiffness.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

int main(int argc, char** argv) try {
    const std::filesystem::path out =
        argc > 2 && std::string(argv[1]) == "--out" ? argv[2] : "out/cookbook_creep";
    std::filesystem::create_directories(out);

    // 300 discs, diameters 1.6-2.4 mm, packed and consolidated at sigma_0 with linear contacts.
    std::vector<double> sizes;
    for (int g = 0; g < 300; ++g) sizes.push_back(1.6e-3 + 0.8e-3 * ((g * 37) % 300) / 300.0);
    const double dt = 2e-6, sigma0 = 5e3, sigma1 = 1e4, ramp = 1e-2; // [s], [Pa], [Pa], [s]
    Simulation<Linear, Leapfrog, StressPlatens, LocalDamping> prep(
        pack_grains(sizes, nullptr, {.porosity = 0.2, .seed = 3}).assembly,
        {{.normal_stiffness = 1e7, .normal_damping_ratio = 0.3}}, {.time_step = dt, .log = nullptr},
        {},
        isotropic_platens(sigma0, {.damping = 0.7, .contact_stiffness = 1e7, .max_velocity = 0.2}),
        LocalDamping{0.7});
    prep.run_until(ConsolidationStop({.target_stress = sigma0}), 200000);

    Assembly a = prep.assembly();
    for (auto& w : a.walls) w.velocity = {}; // a platen's velocity is its state: start at rest
    const BurgersElement normal{.maxwell_stiffness = 1e7, // [N/m]
                                .maxwell_viscosity = 5e5, // [N s/m]: C_m / K_m = 50 ms
                                .kelvin_stiffness = 1e7,  // [N/m]
                                .kelvin_viscosity = 2e5}; // [N s/m]: C_k / K_k = 20 ms
    const BurgersElement shear{5e6, 2.5e5, 5e6, 1e5};
    // Fresh contacts take their overlaps as one step of the Maxwell spring (K_m = k): the
    // linear state's forces.
    const Burgers::Params bonded{.normal = normal,
                                 .shear = shear,
                                 .friction = std::numeric_limits<double>::infinity(),
                                 .tension = true,
                                 .bond_gap = 2e-5, // [m]
                                 .scheme = BurgersScheme::exact};
    const double seat = prep.assembly().walls[2].normal_stress(a.thickness); // sigma_0 +- 0.5 %
    const auto load = [=](double t) { return seat + (sigma1 - seat) * std::min(1.0, t / ramp); };
    Simulation<Burgers, Leapfrog, StressPlatens, LocalDamping> sim(
        a, {bonded}, {.time_step = dt}, {},
        StressPlatens(load, {.damping = 0.7, .contact_stiffness = 1e7, .walls = {2}}),
        LocalDamping{0.7});

    const Wall& top = sim.assembly().walls[2];
    const double height = top.a.y - sim.assembly().walls[0].a.y, y0 = top.a.y;
    const double f0 = seat * top.length() * a.thickness, f1 = sigma1 * top.length() * a.thickness;
    // K_net over the contacts that carry load: touching at the start, with a force at the end.
    const auto network = [&](auto carries) {
        return wall_network_stiffness(sim, 2, [&](const ContactView& c) {
            return carries(c) ? ContactSprings{1e7, 5e6} : ContactSprings{};
        });
    };
    const double k_net = network([](const ContactView& c) { return c.overlap > 0.0; });
    // The closed form divides by it: a network that carries nothing has no closed form.
    if (!(k_net > 0.0) || !std::isfinite(k_net))
        throw result_error(detail::concat("network stiffness against the platen ", k_net,
                                          " N/m: the packing does not carry the platen"));
    const auto closed_form = [&](double t) { // strain
        const double j = burgers::creep_compliance(normal, t) - 1.0 / normal.maxwell_stiffness;
        return (f0 * j + burgers::ramp_creep_recovery(normal, f1 - f0, ramp, 1e30, t)) *
               normal.maxwell_stiffness / k_net / height;
    };

    CsvWriter csv((out / "creep.csv").string(), {"time_s", "strain", "closed_form_strain"});
    double jump = 0.0, late = 0.0;      // strain at 2 ramp times (0.02 s) and at 0.12 s
    sim.run(75000, [&](const auto& s) { // 0.15 s: 3 Maxwell times, 7.5 Kelvin times
        const double e = (y0 - top.a.y) / height, t = s.time();
        if (s.step_count() == 10000) jump = e;
        if (s.step_count() == 60000) late = e;
        if (s.step_count() % 250 == 0) csv.row({t, e, closed_form(t)});
        if (s.step_count() % 12500 == 0)
            std::printf("t = %5.3f s: strain %.5e, closed form %.5e (ratio %.4f)\n", t, e,
                        closed_form(t), e / closed_form(t));
    });

    const double k_end = network([](const ContactView& c) { return c.force_on_i != Vec2{}; });
    const double rate = ((y0 - top.a.y) / height - late) / 0.03;
    const double rate_closed = (closed_form(0.15) - closed_form(0.12)) / 0.03;
    const double maxwell =
        f1 / normal.maxwell_viscosity * normal.maxwell_stiffness / k_net / height;
    std::printf("jump (strain at 0.02 s) %.5e, closed form %.5e (ratio %.4f)\n", jump,
                closed_form(0.02), jump / closed_form(0.02));
    std::printf("late creep rate %.5e /s, closed form %.5e /s (ratio %.4f); its Maxwell part "
                "F_1 K_m / (C_m K_net H) %.5e /s\n",
                rate, rate_closed, rate / rate_closed, maxwell);
    std::printf("K_net %.5g N/m at the start, %.5g N/m at the end (ratio %.4f): contacts form as "
                "gaps close\n",
                k_net, k_end, k_net / k_end);
    CsvWriter summary((out / "summary.csv").string(),
                      {"network_stiffness_start_N_per_m", "network_stiffness_end_N_per_m",
                       "jump_strain", "jump_closed_form_strain", "late_creep_rate_per_s",
                       "late_creep_rate_closed_form_per_s", "maxwell_creep_rate_per_s"});
    require_finite_result("jump strain", jump);
    require_finite_result("late creep rate [1/s]", rate);
    require_finite_result("network stiffness at the end [N/m]", k_end);
    summary.row({k_net, k_end, jump, closed_form(0.02), rate, rate_closed, maxwell});
    return 0;
} catch (...) {
    return failure_exit("cookbook_creep");
}
