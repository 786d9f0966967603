// Save, load and resume: a run saved mid-way, loaded and continued must be bit-identical to the
// run that never stopped, with every law set the library ships and with the policies' own
// state (a platen's automatic mass, velocity Verlet's primed forces, a servo's target); files
// round-trip byte for byte; truncated, corrupt, newer or foreign files are refused by name; the
// version 2 files of earlier builds still load and continue.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "approx.hpp"
#include "legacy_sample.hpp"
#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/history.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
using doctest::Contains;

namespace {

constexpr double rho = 2650.0;
constexpr double dt = 5e-6;

struct Lcg {
    std::uint64_t s;
    double next() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return double(s >> 11) * 0x1.0p-53;
    }
};

// Discs and two-pebble clumps on a loose grid in a box: both body kinds, two phases of contacts.
// `disc_density` [kg/m^3]: of the discs (the clumps' is rho).
Assembly mixed_sample(double disc_density = rho) {
    Assembly a;
    Lcg rng{3};
    const double h = 2.05e-3;
    for (int iy = 0; iy < 12; ++iy)
        for (int ix = 0; ix < 14; ++ix) {
            const Vec2 c{(ix + 0.5) * h, (iy + 0.5) * h};
            if ((ix + 3 * iy) % 5 == 0) {
                const double r = 0.45e-3, m1 = rho * std::numbers::pi * r * r;
                const double t = rng.next() * std::numbers::pi;
                const Vec2 u{r * std::cos(t), r * std::sin(t)};
                const PebbleSpec p[2] = {{c - u, r}, {c + u, r}};
                a.add_rigid_body(p, {2.0 * m1, c, 2.0 * (0.5 * m1 * r * r + m1 * r * r)});
            } else {
                a.add_disc({.center = c,
                            .radius = 1e-3 * (0.8 + 0.2 * rng.next()),
                            .density = disc_density});
            }
        }
    a.add_box_walls({-0.2e-3, -0.2e-3}, {14 * h + 0.2e-3, 12 * h + 0.2e-3});
    return a;
}

using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;
const Laws::params_type law_params{
    Linear::Params{.normal_stiffness = 1e7,
                   .tangential_stiffness = 5e6,
                   .friction = 0.5,
                   .normal_damping_ratio = 0.1},
    Linear::Params{.normal_stiffness = 1e7, .normal_damping_ratio = 0.1}};

Servo make_servo() {
    return Servo(
        {.target_stress = 1e5,
         .gain_factor = 0.5,
         .max_velocity = 0.2,
         .wall_contact_dashpot = 2.0 * 0.1 * std::sqrt(rho * std::numbers::pi * 0.81e-6 * 1e7)});
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bits(Vec2 a, Vec2 b) {
    return same_bits(a.x, b.x) && same_bits(a.y, b.y);
}
// States by their fields' words: padding bytes (Burgers' bool) are not compared.
template <class State>
std::vector<std::uint64_t> words(const std::vector<State>& states) {
    std::vector<std::uint64_t> w;
    for (const State& s : states) pack_fields(s, w);
    return w;
}

// Every state a run carries, compared bit for bit: bodies, walls, all four ledger totals, the
// counters, and each rule's contacts, states and forces.
template <class Sim>
void check_identical(const Sim& x, const Sim& y) {
    const Assembly &a = x.assembly(), &b = y.assembly();
    CHECK(x.step_count() == y.step_count());
    CHECK(same_bits(x.time(), y.time()));
    CHECK(same_bits(x.time_step(), y.time_step()));
    CHECK(same_bits(a.body_position, b.body_position));
    CHECK(same_bits(a.body_velocity, b.body_velocity));
    CHECK(same_bits(a.body_angle, b.body_angle));
    CHECK(same_bits(a.body_angular_velocity, b.body_angular_velocity));
    CHECK(same_bits(a.body_force, b.body_force));
    CHECK(same_bits(a.body_torque, b.body_torque));
    CHECK(same_bits(a.body_mass, b.body_mass));
    CHECK(same_bits(a.pebble_position, b.pebble_position));
    REQUIRE(a.walls.size() == b.walls.size());
    for (std::size_t w = 0; w < a.walls.size(); ++w) {
        CAPTURE(w);
        CHECK(same_bits(a.walls[w].a, b.walls[w].a));
        CHECK(same_bits(a.walls[w].b, b.walls[w].b));
        CHECK(same_bits(a.walls[w].velocity, b.walls[w].velocity));
        CHECK(same_bits(a.walls[w].force, b.walls[w].force));
        CHECK(same_bits(a.walls[w].work, b.walls[w].work));
    }
    const EnergyLedger &lx = x.energy_ledger(), &ly = y.energy_ledger();
    CHECK(same_bits(lx.contact_dissipation, ly.contact_dissipation));
    CHECK(same_bits(lx.damping_dissipation, ly.damping_dissipation));
    CHECK(same_bits(lx.wall_work, ly.wall_work));
    CHECK(same_bits(lx.mass_rescaling, ly.mass_rescaling));
    CHECK(x.neighbour_builds() == y.neighbour_builds());
    CHECK(x.mass_rescalings() == y.mass_rescalings());
    [&]<std::size_t... R>(std::index_sequence<R...>) {
        (
            [&] {
                CAPTURE(R);
                const auto &cx = x.template contacts<R>(), &cy = y.template contacts<R>();
                CHECK(cx.i == cy.i);
                CHECK(cx.j == cy.j);
                CHECK(cx.wall_pebble == cy.wall_pebble);
                CHECK(words(cx.state) == words(cy.state));
                CHECK(words(cx.wall_state) == words(cy.wall_state));
                CHECK(same_bits(cx.dissipated, cy.dissipated));
            }(),
            ...);
    }
    (std::make_index_sequence<Sim::rule_count>{});
    const auto cx = x.checkpoint(), cy = y.checkpoint();
    CHECK(same_bits(cx.reference, cy.reference));
    CHECK(same_bits(cx.pair_forces, cy.pair_forces));
}

std::string temp_path(const char* name) {
    return (std::filesystem::temp_directory_path() / name).string();
}
std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}
void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}
// Replaces the final checksum line by the right one for the edited body: lets a test reach the
// parser's own checks behind the checksum.
std::string with_checksum(std::string body) {
    char sum[17];
    const auto r = std::to_chars(sum, sum + 16, detail::fnv1a(body), 16);
    body += "checksum " + std::string(16 - std::size_t(r.ptr - sum), '0') +
            std::string(sum, r.ptr) + "\n";
    return body;
}
std::string body_of(const std::string& text) {
    return text.substr(0, text.rfind("checksum "));
}

// Runs `make()` for `first` steps, saves, runs `then` more; a second `make()` resumed from the
// file runs `then` steps: both must agree bit for bit, and the continuation must cross
// neighbour rebuilds. `setup(sim)` runs on each fresh simulation before its first step.
template <class Make, class Setup>
void check_resume(Make make, Setup setup, std::size_t first, std::size_t then, const char* file) {
    auto uninterrupted = make();
    setup(uninterrupted);
    uninterrupted.run(first);
    const std::string path = temp_path(file);
    save_sample(uninterrupted, path);
    const std::size_t builds_at_save = uninterrupted.neighbour_builds();
    uninterrupted.run(then);
    CHECK(uninterrupted.neighbour_builds() > builds_at_save);

    // Built as the saving run was, from its inputs, then put where it stood.
    auto resumed = make();
    setup(resumed);
    resume(resumed, load_sample(path));
    resumed.run(then);
    check_identical(uninterrupted, resumed);

    // Save, load, save: the same bytes.
    const std::string again = temp_path("viscodem_again.vds");
    save_sample(load_sample(path), again);
    CHECK(read_text(path) == read_text(again));
    std::filesystem::remove(path);
    std::filesystem::remove(again);
}
const auto no_setup = [](auto&) {};

template <class Integrator>
void check_continuation(const char* file) {
    using Sim = Simulation<Laws, Integrator, Servo, LocalDamping>;
    const Settings settings{.time_step = dt, .log = nullptr};
    Sim uninterrupted(mixed_sample(), law_params, settings, {}, make_servo(), LocalDamping{0.7});
    uninterrupted.run(1500);
    const std::string path = temp_path(file);
    save_sample(uninterrupted, path);
    const std::size_t builds_at_save = uninterrupted.neighbour_builds();
    uninterrupted.run(1500);
    // The continuation must cross neighbour rebuilds for the test to mean anything.
    REQUIRE(uninterrupted.neighbour_builds() > builds_at_save + 2);

    SampleData s = load_sample(path);
    s.settings.log = nullptr;
    Sim resumed(s.assembly, law_params, s.settings, {}, make_servo(), LocalDamping{0.7});
    restore(resumed, s);
    resumed.run(1500);
    check_identical(uninterrupted, resumed);

    const std::string again = temp_path("viscodem_again.vds");
    save_sample(load_sample(path), again);
    CHECK(read_text(path) == read_text(again));
    std::filesystem::remove(path);
    std::filesystem::remove(again);
}

} // namespace

TEST_CASE("a sample handed over (restore) continues bit-identically") {
    SUBCASE("leapfrog") {
        check_continuation<Leapfrog>("viscodem_leapfrog.vds");
    }
    SUBCASE("velocity Verlet (forces carried between steps)") {
        check_continuation<VelocityVerlet>("viscodem_verlet.vds");
    }
}

TEST_CASE("an automatic time step continues bit-identically, with the step in force") {
    // A loose packing settling under gravity, the discs ten times denser than the clumps: a
    // clump is the critical body, and dt follows it as contacts form (at steps 5316 and 5949,
    // inside the continuation from 5000). Between rebuilds the clump turns, and with it the lever
    // arms of its critical step: a simulation built from the file (or restored and its dt_crit
    // recomputed) would find another dt (at the save dt/dt_crit is 0.29983, not 0.3). The file
    // holds the step in force, which restore() and resume() take.
    using Sim = Simulation<Laws, Leapfrog, PrescribedWalls, LocalDamping>;
    const Settings settings{.auto_time_step = AutoTimeStep{.fraction = 0.3},
                            .gravity = {0.0, -9.81},
                            .threads = 1,
                            .log = nullptr};
    const auto make = [&] {
        return Sim(mixed_sample(10.0 * rho), law_params, settings, {}, {}, LocalDamping{0.7});
    };
    SUBCASE("resume, then run()") {
        check_resume(make, no_setup, 1500, 1500, "viscodem_resume_auto.vds");
    }
    SUBCASE("step() after resume() and after restore()") {
        for (const bool resumed_policies : {true, false}) {
            CAPTURE(resumed_policies);
            // step() by step(): no run start renews dt, so the continuation runs on the saved one
            // until a rebuild changes it.
            Sim uninterrupted = make();
            uninterrupted.run(5000);
            const std::string path = temp_path("viscodem_auto_steps.vds");
            save_sample(uninterrupted, path);
            const double saved_dt = uninterrupted.time_step();
            std::size_t changes = 0;
            for (int k = 0; k < 3000; ++k) {
                const double before = uninterrupted.time_step();
                uninterrupted.step();
                changes += uninterrupted.time_step() != before;
            }
            CAPTURE(changes);
            REQUIRE(changes >= 1); // the continuation crosses a change of dt
            SampleData s = load_sample(path);
            CHECK(s.settings.auto_time_step == settings.auto_time_step);
            CHECK(same_bits(s.settings.time_step, saved_dt));
            s.settings.log = nullptr;
            Sim continued(s.assembly, law_params, s.settings, {}, {}, LocalDamping{0.7});
            if (resumed_policies)
                resume(continued, s);
            else
                restore(continued, s);
            CHECK(same_bits(continued.time_step(), saved_dt));
            for (int k = 0; k < 3000; ++k) continued.step();
            check_identical(uninterrupted, continued);
            std::filesystem::remove(path);
        }
    }
    SUBCASE("a handover to another fraction takes its own step") {
        Sim first = make();
        first.run(500);
        const SampleData s = capture(first);
        Settings finer = s.settings;
        finer.auto_time_step->fraction = 0.15;
        Sim next(s.assembly, law_params, finer, {}, {}, LocalDamping{0.7});
        restore(next, s);
        CHECK(next.time_step() == rel_approx(0.15 * next.critical_time_step()).epsilon(1e-12));
    }
}

TEST_CASE("resume continues bit-identically with each policy's own state") {
    SUBCASE("leapfrog, servo whose target was changed on the way, local damping") {
        using Sim = Simulation<Laws, Leapfrog, Servo, LocalDamping>;
        // The target set after the start is the servo's state: resumed without it, the walls
        // would head back to the constructor's 1e5 Pa.
        check_resume(
            [] {
                return Sim(mixed_sample(), law_params, {.time_step = dt, .log = nullptr}, {},
                           make_servo(), LocalDamping{0.7});
            },
            [](Sim& s) {
                s.run(300);
                s.boundary().set_target_stress(2e5);
            },
            1200, 1500, "viscodem_resume_servo.vds");
    }
    SUBCASE("velocity Verlet (primed), prescribed walls") {
        using Sim = Simulation<Laws, VelocityVerlet>;
        check_resume(
            [] {
                Assembly a = mixed_sample();
                a.walls[2].velocity = {0.0, -0.05}; // the lid comes down
                return Sim(a, law_params,
                           {.time_step = dt, .gravity = {0.0, -9.81}, .log = nullptr});
            },
            no_setup, 1500, 1500, "viscodem_resume_verlet.vds");
    }
}

namespace {
// Every law the library ships, through the oil-sand law set: Sum<Linear, SqueezeFilm>,
// Sum<Sum<Linear, Capillary>, SqueezeFilm>, ExcludedVolume<Burgers>, Sum<ExcludedVolume<Burgers>,
// Capillary>, Linear; ByPhase dispatch.
namespace oil = viscodem::oilsand;
constexpr double grain = 50e-6;

oil::LawParameters oil_laws() {
    const double k = 2e6;
    const Linear::Params quartz{.normal_stiffness = k,
                                .tangential_stiffness = 0.5 * k,
                                .friction = 0.5,
                                .normal_damping_ratio = 0.2};
    const capillary::Params bridge{
        .bridge_volume = 1e-18, .surface_tension = 0.07, .contact_angle_deg = 10.0};
    const SqueezeFilm::Params film{.material = {2e5, 50.0, 1e5, 5.0},
                                   .min_gap = 1e-7,
                                   .cutoff_ratio = 0.1,
                                   .series_stiffness = k};
    Burgers::Params b;
    b.normal = {4e5, 2e2, 2e5, 4e1};
    b.shear = {2e5, 1e2, 1e5, 2e1};
    b.friction = 0.3;
    b.tension = true;
    b.bond_gap = 0.1 * grain;
    const oil::BitumenBurgers::Params bitumen{b, 2e5};
    const Linear::Params wall{.normal_stiffness = k, .normal_damping_ratio = 0.2};
    return {oil::FilmLinear::Params{quartz, film},
            oil::WetFilmLinear::Params{oil::WetLinear::Params{quartz, bridge}, film},
            oil::WetFilmLinear::Params{oil::WetLinear::Params{quartz, bridge}, film},
            bitumen,
            bitumen,
            oil::WetBurgers::Params{bitumen, bridge},
            wall};
}

// Discs of the three materials, phases drawn at random, touching on a grid in a box.
Assembly oil_sample() {
    Assembly a;
    Lcg rng{11};
    const double pitch = 2.0 * grain * 0.995;
    for (int iy = 0; iy < 7; ++iy)
        for (int ix = 0; ix < 9; ++ix) {
            const double u = rng.next();
            const PhaseId p = u < 0.4 ? phase::quartz : (u < 0.7 ? phase::bitumen : phase::water);
            a.add_disc({.center = {grain + ix * pitch, grain + iy * pitch},
                        .radius = grain,
                        .density = p == phase::bitumen ? 1010.0 : 2650.0,
                        .phase = p});
        }
    a.add_box_walls({0.0, 0.0}, {2.0 * grain + 8 * pitch, 2.0 * grain + 6 * pitch});
    return a;
}

using OilSim = Simulation<oil::OilSandLaws, Leapfrog, StressPlatens, LocalDamping>;

OilSim make_oil_sim() {
    const Settings probe{.time_step = 1e-300, .max_initial_overlap = 0.2, .log = nullptr};
    const double dt_crit =
        Simulation<oil::OilSandLaws>(oil_sample(), oil_laws(), probe).critical_time_step();
    PlatenSettings platens{.damping = 0.3, .contact_stiffness = 2e6, .min_contacts = 4};
    return OilSim(oil_sample(), oil_laws(),
                  {.time_step = 0.3 * dt_crit,
                   .gravity = {0.0, -9.81},
                   .skin = 0.01 * grain,
                   .max_initial_overlap = 0.2,
                   .log = nullptr},
                  {}, isotropic_platens(2e3, platens), LocalDamping{0.5});
}
} // namespace

TEST_CASE("resume with every shipped law (oil-sand law set) and automatic platen masses") {
    const auto setup = [](OilSim& s) { oil::detail::set_as_built_references(s); };
    {
        // Every rule holds contacts, so every law's state goes through the file.
        OilSim s = make_oil_sim();
        setup(s);
        s.run(200);
        std::vector<std::size_t> held;
        [&]<std::size_t... R>(std::index_sequence<R...>) {
            (held.push_back(s.contacts<R>().i.size() + s.contacts<R>().wall_pebble.size()), ...);
        }
        (std::make_index_sequence<oil::rule::count>{});
        for (std::size_t r = 0; r < held.size(); ++r) {
            CAPTURE(oil::rule::names[r]);
            CHECK(held[r] > 0);
        }
        CHECK(s.boundary().mass(0) > 0.0);
    }
    check_resume(make_oil_sim, setup, 400, 1600, "viscodem_resume_oil.vds");

    // The issue this fixes: handed over by restore(), the platens start with no mass, and the
    // first step scales their momentum to nothing; resume() keeps both.
    OilSim x = make_oil_sim();
    setup(x);
    x.run(700);
    const std::string path = temp_path("viscodem_platen_mass.vds");
    save_sample(x, path);
    const SampleData d = load_sample(path);
    OilSim handed = make_oil_sim(), resumed = make_oil_sim();
    setup(handed);
    setup(resumed);
    restore(handed, d);
    resume(resumed, d);
    CHECK(handed.boundary().mass(0) == 0.0);
    CHECK(same_bits(resumed.boundary().mass(0), x.boundary().mass(0)));
    std::filesystem::remove(path);
}

TEST_CASE("a Burgers law set resumes bit-identically") {
    using Sim = Simulation<Burgers, Leapfrog, PrescribedWalls, LocalDamping>;
    check_resume(
        [] {
            Assembly a;
            Lcg rng{5};
            for (int iy = 0; iy < 6; ++iy)
                for (int ix = 0; ix < 8; ++ix)
                    a.add_disc({.center = {(ix + 0.5) * 1.98e-3, (iy + 0.5) * 1.98e-3},
                                .radius = 1e-3 * (0.97 + 0.03 * rng.next()),
                                .density = 1010.0,
                                .phase = phase::bitumen});
            a.add_box_walls({0.0, 0.0}, {8 * 1.98e-3, 6 * 1.98e-3});
            a.walls[2].velocity = {0.0, -0.02};
            Burgers::Params p;
            p.normal = {1e6, 5e2, 4e5, 2e2};
            p.shear = {5e5, 2e2, 2e5, 1e2};
            p.friction = 0.4;
            p.tension = true;
            p.bond_gap = 1e-4;
            p.scheme = BurgersScheme::exact;
            return Sim(a, {p}, {.time_step = 2e-6, .skin = 2e-5, .log = nullptr}, {}, {},
                       LocalDamping{0.3});
        },
        no_setup, 1500, 2000, "viscodem_resume_burgers.vds");
}

TEST_CASE("a periodic sample continues bit-identically (positions wrapped at builds)") {
    Assembly a;
    a.domain = Domain::periodic({0.0, 0.0}, {0.03, 0.03});
    Lcg rng{9};
    for (int iy = 0; iy < 12; ++iy)
        for (int ix = 0; ix < 12; ++ix)
            a.add_disc({.center = {(ix + 0.5) * 2.5e-3, (iy + 0.5) * 2.5e-3},
                        .radius = 1e-3 * (0.9 + 0.2 * rng.next()),
                        .density = rho,
                        .velocity = {0.5 * (rng.next() - 0.5), 0.5 * (rng.next() - 0.5)}});
    const Linear::Params p{.normal_stiffness = 1e7, .tangential_stiffness = 5e6, .friction = 0.3};
    check_resume([&] { return Simulation<Linear>(a, {p}, {.time_step = dt, .log = nullptr}); },
                 no_setup, 2000, 2000, "viscodem_periodic.vds");
}

namespace {
// A law with a two-double state, to load a sample into the wrong laws.
struct TwoStateLaw {
    struct Params {
        double k = 1e7;
    };
    struct State {
        double a = 0.0, b = 0.0;
        template <class Archive>
        void serialize(Archive& ar) {
            ar("a", a);
            ar("b", b);
        }
    };
    static ContactResponse<State> evaluate(const Params& p, const State&,
                                           const ContactKinematics& k) {
        ContactResponse<State> r;
        if (k.overlap > 0.0) r.normal_force = p.k * k.overlap;
        return r;
    }
    static double stiffness(const Params& p) { return p.k; }
    static double reach(const Params&, double, double) { return 0.0; }
    static void validate(const Params&) {}
};
} // namespace

TEST_CASE("truncated, corrupt, newer or foreign sample files are refused with named errors") {
    Simulation<Laws, Leapfrog, Servo, LocalDamping> sim(mixed_sample(), law_params,
                                                        {.time_step = dt, .log = nullptr}, {},
                                                        make_servo(), LocalDamping{0.7});
    sim.run(400);
    const std::string path = temp_path("viscodem_bad.vds");
    save_sample(sim, path);
    const std::string good = read_text(path);
    REQUIRE_NOTHROW(load_sample(path));
    // Written through a temporary file and a rename: none is left behind.
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));

    CHECK_THROWS_WITH_AS(load_sample(temp_path("viscodem_no_such_file.vds")),
                         Contains("cannot read sample file"), input_error);

    // Cut anywhere: the checksum line is gone.
    Lcg rng{17};
    for (int k = 0; k < 8; ++k) {
        const std::size_t cut = std::size_t(rng.next() * double(good.size() - 1));
        CAPTURE(cut);
        write_text(path, good.substr(0, cut));
        CHECK_THROWS_WITH_AS(load_sample(path), Contains("truncated"), input_error);
    }
    // One byte changed anywhere behind the first line: the checksum fails.
    const std::size_t first_line = good.find('\n') + 1;
    for (int k = 0; k < 8; ++k) {
        std::string flipped = good;
        const std::size_t at =
            first_line + std::size_t(rng.next() * double(good.rfind("checksum") - first_line));
        CAPTURE(at);
        flipped[at] = char(flipped[at] ^ 0x04);
        write_text(path, flipped);
        CHECK_THROWS_WITH_AS(load_sample(path), Contains("fails its checksum: the file is corrupt"),
                             input_error);
    }

    // A newer format version is named before its checksum is looked at (its framing may differ).
    std::string newer = good;
    newer.replace(0, newer.find('\n'), "viscodem-sample 5");
    write_text(path, newer);
    CHECK_THROWS_WITH_AS(load_sample(path),
                         Contains("is format version 5, newer than this build reads (1 to 4)"),
                         input_error);

    // Behind a valid checksum: a missing contact line, a bad number, a bad index.
    std::string body = body_of(good);
    body.erase(body.rfind('\n', body.size() - 2) + 1);
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("file ends early"), input_error);

    body = body_of(good);
    const auto thick = body.find("thickness ");
    body.replace(thick, body.find('\n', thick) - thick, "thickness 1.0");
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("line 2 (thickness)"), input_error);

    body = body_of(good);
    body.replace(body.find("rules 2"), 7, "rules 1");
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("found 'rule 1"), input_error);

    body = body_of(good);
    const auto pebbles = body.find("\npebbles ");
    const auto first_pebble = body.find('\n', pebbles + 1) + 1;
    body.insert(first_pebble, "x");
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("is not a hexadecimal floating-point number"),
                         input_error);

    body = body_of(good);
    const auto state = body.find("{tangential_spring_force:r}");
    REQUIRE(state != std::string::npos);
    body.replace(state, 27, "{tangential_spring_force:q}");
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("is not name:kind"), input_error);

    // A good file into other laws: refused by name, the simulation left as it was.
    write_text(path, good);
    SampleData s = load_sample(path);
    s.settings.log = nullptr;
    Simulation<Linear> one_rule(s.assembly, {std::get<0>(law_params)}, s.settings);
    CHECK_THROWS_WITH_AS(restore(one_rule, s),
                         Contains("has 2 contact rules, the simulation has 1"), input_error);
    using Other = ByPhase<Rule<phase::quartz, phase::quartz, TwoStateLaw>,
                          Rule<phase::any, phase::wall, Linear>>;
    Simulation<Other> other(s.assembly, {TwoStateLaw::Params{}, std::get<1>(law_params)},
                            s.settings);
    CHECK_THROWS_WITH_AS(restore(other, s),
                         Contains("rule 0 is (quartz 0, quartz 0) with states "
                                  "{tangential_spring_force:r}, this simulation's rule 0 is "
                                  "(quartz 0, quartz 0) with states {a:r,b:r}: it was written "
                                  "with another law set"),
                         input_error);
    CHECK(other.step_count() == 0);
    using Swapped =
        ByPhase<Rule<phase::any, phase::wall, Linear>, Rule<phase::quartz, phase::quartz, Linear>>;
    Simulation<Swapped> swapped(s.assembly, {std::get<1>(law_params), std::get<0>(law_params)},
                                s.settings);
    CHECK_THROWS_WITH_AS(restore(swapped, s), Contains("another law set"), input_error);
    std::filesystem::remove(path);
}

TEST_CASE("resume refuses another run's settings, policies and old files by name") {
    using Sim = Simulation<Laws, Leapfrog, Servo, LocalDamping>;
    Sim sim(mixed_sample(), law_params, {.time_step = dt, .threads = 1, .log = nullptr}, {},
            make_servo(), LocalDamping{0.7});
    sim.run(300);
    const SampleData d = capture(sim);

    Sim other_dt(mixed_sample(), law_params, {.time_step = 0.5 * dt, .threads = 1, .log = nullptr},
                 {}, make_servo(), LocalDamping{0.7});
    CHECK_THROWS_WITH_AS(resume(other_dt, d), Contains("was written with time_step [s] = "),
                         input_error);
    Sim automatic(mixed_sample(), law_params,
                  {.auto_time_step = AutoTimeStep{.fraction = 0.3}, .threads = 1, .log = nullptr},
                  {}, make_servo(), LocalDamping{0.7});
    CHECK_THROWS_WITH_AS(resume(automatic, d),
                         Contains("was written with auto_time_step = off, this simulation has "
                                  "fraction 0.3, max_step 0 s, min_step 0 s"),
                         input_error);
#ifdef _OPENMP
    Sim two(mixed_sample(), law_params, {.time_step = dt, .threads = 2, .log = nullptr}, {},
            make_servo(), LocalDamping{0.7});
    CHECK_THROWS_WITH_AS(resume(two, d),
                         Contains("was written by a run on 1 thread(s), this "
                                  "simulation runs 2"),
                         input_error);
    CHECK_NOTHROW(resume(two, d, {.any_thread_count = true}));
#endif
    Simulation<Laws, Leapfrog, Haversine, LocalDamping> haversine(
        mixed_sample(), law_params, {.time_step = dt, .threads = 1, .log = nullptr}, {},
        Haversine({.amplitude = 1e4, .frequency = 10.0, .max_velocity = 0.1}), LocalDamping{0.7});
    CHECK_THROWS_WITH_AS(resume(haversine, d),
                         Contains("the saved run's boundary control is 'servo', this "
                                  "simulation's is 'haversine_servo'"),
                         input_error);

    // A version 2 file holds no policy state: handed over, yes; resumed, no.
    SampleData old = load_sample(VISCODEM_SOURCE_DIR "/tests/data/legacy_v2.vds");
    legacy::Sim fresh = legacy::make();
    CHECK_THROWS_WITH_AS(resume(fresh, old),
                         Contains("is format version 2, which holds no "
                                  "integrator, boundary or damping state"),
                         input_error);
}

TEST_CASE("a version 2 file (raw contact states) still loads and continues bit-identically") {
    const std::string file = VISCODEM_SOURCE_DIR "/tests/data/legacy_v2.vds";
    legacy::Sim uninterrupted = legacy::make();
    uninterrupted.run(legacy::steps);
    SampleData s = load_sample(file);
    CHECK(s.version == 2);
    REQUIRE(s.rules.size() == 2);
    CHECK(s.rules[0].raw_states);
    CHECK(s.rules[0].state_bytes == sizeof(Linear::State));
    uninterrupted.run(600);
    s.settings.log = nullptr;
    legacy::Sim continued(s.assembly, legacy::params(), s.settings, {}, legacy::servo(),
                          LocalDamping{0.7});
    restore(continued, s);
    continued.run(600);
    // The old file lacks the counters and the rescaling total: those are this run's own.
    CHECK(same_bits(uninterrupted.assembly().body_position, continued.assembly().body_position));
    CHECK(same_bits(uninterrupted.assembly().body_velocity, continued.assembly().body_velocity));
    CHECK(words(uninterrupted.contacts<0>().state) == words(continued.contacts<0>().state));
    CHECK(same_bits(uninterrupted.energy_ledger().wall_work, continued.energy_ledger().wall_work));

    // Written again only through a simulation (the raw bytes are not a version 3 or 4 state).
    CHECK_THROWS_WITH_AS(save_sample(s, temp_path("viscodem_v2_again.vds")),
                         Contains("keeps rule 0's contact states as raw bytes"), input_error);
    const std::string v4 = temp_path("viscodem_v2_as_v4.vds");
    save_sample(continued, v4);
    CHECK(load_sample(v4).version == 4);

    // Version 3 is version 4 without the automatic time step's line: read as a fixed step.
    std::string v3_body = body_of(read_text(v4));
    v3_body.replace(0, v3_body.find('\n'), "viscodem-sample 3");
    const std::size_t auto_line = v3_body.find("\nauto_time_step ");
    REQUIRE(auto_line != std::string::npos);
    v3_body.erase(auto_line, v3_body.find('\n', auto_line + 1) - auto_line);
    const std::string v3 = temp_path("viscodem_v3.vds");
    write_text(v3, with_checksum(v3_body));
    const SampleData d3 = load_sample(v3);
    CHECK(d3.version == 3);
    CHECK(!d3.settings.auto_time_step);
    CHECK(same_bits(d3.settings.time_step, continued.time_step()));
    std::filesystem::remove(v3);
    std::filesystem::remove(v4);

    // The same file as version 1 (no budgets line) reads too, without budgets.
    std::string body = body_of(read_text(file));
    body.replace(0, body.find('\n'), "viscodem-sample 1");
    body.erase(body.find("overlap_budgets"));
    const std::string v1 = temp_path("viscodem_v1.vds");
    write_text(v1, with_checksum(body));
    const SampleData one = load_sample(v1);
    CHECK(one.version == 1);
    CHECK(one.overlap_budget.empty());
    std::filesystem::remove(v1);
}

TEST_CASE("overlap budgets survive save and load") {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 1000.0});
    a.add_disc({.center = {1.95e-3, 0.0}, .radius = 1e-3, .density = 1000.0});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e6}},
                           {.time_step = 1e-6, .log = nullptr});
    sim.set_overlap_budgets({-1.0, 1e-4 / 3.0});
    const std::string path = temp_path("viscodem_budgets.vds");
    save_sample(sim, path);
    const SampleData d = load_sample(path);
    REQUIRE(d.overlap_budget.size() == 2);
    CHECK(d.overlap_budget[0] == -1.0);
    CHECK(d.overlap_budget[1] == 1e-4 / 3.0); // hexadecimal floats: exact
    Simulation<Linear> next(d.assembly, {Linear::Params{.normal_stiffness = 1e6}}, d.settings);
    restore(next, d);
    CHECK(next.overlap_budgets() == sim.overlap_budgets());
    std::filesystem::remove(path);
}

namespace {
struct Sample {
    double t = 0.0;
    std::int32_t n = 0;
    bool seen = false;
    template <class Archive>
    void serialize(Archive& ar) {
        ar("t", t);
        ar("n", n);
        ar("seen", seen);
    }
};
struct Loop {
    std::size_t step = 0;
    double best = std::numeric_limits<double>::infinity(); // "not measured yet"
    std::vector<double> values;
    std::deque<Sample> samples;
    std::array<double, 3> sums{};
    std::deque<std::array<double, 2>> pairs;
    Vec2 where{};
    template <class Archive>
    void serialize(Archive& ar) {
        ar("step", step);
        ar("best", best);
        ar("values", values);
        ar("samples", samples);
        ar("sums", sums);
        ar("pairs", pairs);
        ar("where", where);
    }
};
struct LoopInts { // the values as integers
    std::vector<std::int64_t> values;
    template <class Archive>
    void serialize(Archive& ar) {
        ar("values", values);
    }
};
struct LoopV2 { // the same with a field renamed
    std::size_t step = 0;
    double best = 0.0;
    template <class Archive>
    void serialize(Archive& ar) {
        ar("steps", step);
        ar("best", best);
    }
};
} // namespace

TEST_CASE("a program's records round-trip exactly and are read by name") {
    Simulation<Linear> sim(legacy::sample(), {std::get<0>(legacy::params())},
                           {.time_step = dt, .log = nullptr});
    sim.run(10);
    SampleData d = capture(sim);
    Loop loop;
    loop.step = 12345;
    loop.values = {1.0 / 3.0, -0.0, 1e-310, -2.5e300};
    loop.samples = {{0.1, -7, true}, {0.2, 8, false}};
    loop.sums = {1.0, 2.0, 3.0};
    loop.pairs = {{4.0, 5.0}};
    loop.where = {-1.25, 3.5};
    put_record(d, "loop", loop);
    const std::string path = temp_path("viscodem_records.vds");
    save_sample(d, path);
    const SampleData back = load_sample(path);
    Loop read;
    REQUIRE(get_record(back, "loop", read));
    CHECK(read.step == loop.step);
    CHECK(std::isinf(read.best));
    CHECK(same_bits(read.values, loop.values));
    REQUIRE(read.samples.size() == 2);
    CHECK(read.samples[0].n == -7);
    CHECK(read.samples[0].seen);
    CHECK(read.samples[1].t == 0.2);
    CHECK(read.sums == loop.sums);
    CHECK(read.pairs == loop.pairs);
    CHECK(same_bits(read.where, loop.where));
    CHECK_FALSE(get_record(back, "other", read));
    LoopV2 renamed;
    CHECK_THROWS_WITH_AS(get_record(back, "loop", renamed),
                         Contains("record 'loop': no field 'steps'"), input_error);
    // A record of another version of the loop, by its layout.
    LoopInts ints;
    CHECK_THROWS_WITH_AS(get_record(back, "loop", ints),
                         Contains("field 'values' holds r, this program reads it as i"),
                         input_error);

    // The checkpoint stamp: a checkpoint of another run is refused, one without a stamp too.
    CheckpointOptions o{.path = path, .resume = true, .fingerprint = 42};
    write_checkpoint(o, d);
    CHECK(load_checkpoint(o).has_value());
    o.fingerprint = 43;
    CHECK_THROWS_WITH_AS(load_checkpoint(o), Contains("belongs to another run"), input_error);
    save_sample(d, path);
    CHECK_THROWS_WITH_AS(load_checkpoint(o), Contains("is a sample file, not a checkpoint"),
                         input_error);
    o.resume = false;
    CHECK_FALSE(load_checkpoint(o).has_value());
    std::filesystem::remove(path);
}

TEST_CASE("a CSV file resumes at the length a checkpoint recorded") {
    const std::string path = temp_path("viscodem_resume.csv");
    std::uint64_t at = 0;
    {
        CsvWriter w(path, {"a", "b"});
        w.row({1.0, 2.0});
        at = w.bytes();
        w.row({3.0, 4.0}); // after the checkpoint: written again by the resumed run
    }
    {
        CsvWriter w(path, {"a", "b"}, CsvResume{at});
        w.row({3.0, 4.0});
        w.row({5.0, 6.0});
    }
    CHECK(read_text(path) == "a,b\n1,2\n3,4\n5,6\n");
    CHECK_THROWS_WITH_AS((CsvWriter(path, {"a", "c"}, CsvResume{at})),
                         Contains("its header is not this writer's"), input_error);
    CHECK_THROWS_WITH_AS((CsvWriter(path, {"a", "b"}, CsvResume{1000})), Contains("cannot resume"),
                         input_error);
    std::filesystem::remove(path);
}

namespace {
struct FileLength {
    std::uint64_t bytes = 0;
    template <class Archive>
    void serialize(Archive& ar) {
        ar("bytes", bytes);
    }
};
} // namespace

TEST_CASE("a run's history file resumes byte for byte from a checkpoint") {
    using Sim = Simulation<Linear>;
    const auto make = [] {
        return Sim(legacy::sample(), {std::get<0>(legacy::params())},
                   {.time_step = dt, .gravity = {0.0, -9.81}, .log = nullptr});
    };
    const std::string uninterrupted = temp_path("viscodem_history_a.csv");
    const std::string killed = temp_path("viscodem_history_b.csv");
    SampleData d;
    {
        Sim x = make();
        HistoryRecorder<Sim> h(uninterrupted, 7, history::standard_columns(x));
        x.run(300, h);
        d = capture(x);
        put_record(d, "history", h);
        put_record(d, "history_file", FileLength{h.bytes()});
        x.run(300, h);
    }
    // The killed run wrote past its checkpoint: the resumed one cuts that off and writes it
    // again.
    std::filesystem::copy_file(uninterrupted, killed,
                               std::filesystem::copy_options::overwrite_existing);
    Sim y = make();
    resume(y, d);
    FileLength at;
    REQUIRE(get_record(d, "history_file", at));
    HistoryRecorder<Sim> h(killed, 7, history::standard_columns(y), CsvResume{at.bytes});
    REQUIRE(get_record(d, "history", h));
    y.run(300, h);
    CHECK(h.rows() == 600 / 7);
    CHECK(read_text(killed) == read_text(uninterrupted));
    std::filesystem::remove(uninterrupted);
    std::filesystem::remove(killed);
}
