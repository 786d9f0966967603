// A program outside the ViscoDEM tree, built against an installed copy (find_package): two equal
// discs collide head-on through a linear spring-dashpot. It exits 0 only if the coefficient of
// restitution and the contact duration match the damped oscillator within 1 % and momentum is
// conserved, so a package that compiles but runs a broken engine fails too.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <viscodem/io/config.hpp> // component io
#include <viscodem/io/json.hpp>   // component io
#include <viscodem/viscodem.hpp>  // the umbrella header

int main() {
    using namespace viscodem;
    // The stiffness through the config reader, so the io component's dependency is exercised.
    Config cfg = Config::parse("normal_stiffness_N_per_m = 1e6\n", "consumer.toml");
    const double k = cfg.get_positive("normal_stiffness_N_per_m", 0.0);
    cfg.finish();
    // The density through the JSON reader (nlohmann-json, found by the io component).
    const Json meta = Json::parse(R"({"density_kg_per_m3": 2650})", "consumer.json");
    const double rho = meta.at("density_kg_per_m3").number();
    const double r = 0.01, v0 = 0.1, beta = 0.2; // SI
    Assembly a;
    a.add_disc({.center = {-r - 1e-4, 0.0}, .radius = r, .density = rho, .velocity = {v0, 0.0}});
    a.add_disc({.center = {r + 1e-4, 0.0}, .radius = r, .density = rho, .velocity = {-v0, 0.0}});

    const double m = rho * std::numbers::pi * r * r * a.thickness;
    const double m_eff = 0.5 * m;
    const double duration = std::numbers::pi / std::sqrt(k / m_eff * (1.0 - beta * beta));
    const double restitution = std::exp(-beta * std::numbers::pi / std::sqrt(1.0 - beta * beta));

    const Linear::Params p{
        .normal_stiffness = k, .normal_damping_ratio = beta, .no_tension = false};
    const double dt = duration / 1000.0;
    Simulation<Linear> sim(a, {p}, {.time_step = dt, .log = nullptr});
    double first = -1.0, last = -1.0;
    sim.run_until(
        [&](const auto& s) {
            if (s.active_contacts() == 0) return first >= 0.0; // apart again: done
            if (first < 0.0) first = s.time();
            last = s.time();
            return false;
        },
        100000);

    const auto& v = sim.assembly().body_velocity;
    const double e = (v[1].x - v[0].x) / (2.0 * v0);
    const double tc = last - first + dt;
    const double momentum = std::fabs(v[0].x + v[1].x) / v0;
    std::printf("restitution %.6f (closed form %.6f), duration %.6e s (closed form %.6e s), "
                "momentum error %.2e\n",
                e, restitution, tc, duration, momentum);
    const bool ok = first >= 0.0 && std::fabs(e / restitution - 1.0) < 0.01 &&
                    std::fabs(tc / duration - 1.0) < 0.01 && momentum < 1e-12;
    if (!ok) std::puts("FAILED: the installed ViscoDEM does not reproduce the collision");
    return ok ? 0 : 1;
}
