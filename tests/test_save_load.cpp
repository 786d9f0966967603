// Save and load of a prepared sample: a run saved mid-consolidation, loaded and continued must be
// bit-identical to the run that never stopped; files round-trip byte for byte; truncated or
// corrupt files and mismatched laws are refused with named errors.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "viscodem/boundary/servo.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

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
Assembly mixed_sample() {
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
                a.add_disc(
                    {.center = c, .radius = 1e-3 * (0.8 + 0.2 * rng.next()), .density = rho});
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

// Every state a run carries, compared bit for bit.
template <class Sim>
void check_identical(const Sim& x, const Sim& y) {
    const Assembly &a = x.assembly(), &b = y.assembly();
    CHECK(x.step_count() == y.step_count());
    CHECK(same_bits(x.time(), y.time()));
    CHECK(same_bits(a.body_position, b.body_position));
    CHECK(same_bits(a.body_velocity, b.body_velocity));
    CHECK(same_bits(a.body_angle, b.body_angle));
    CHECK(same_bits(a.body_angular_velocity, b.body_angular_velocity));
    CHECK(same_bits(a.body_force, b.body_force));
    CHECK(same_bits(a.body_torque, b.body_torque));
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
    CHECK(same_bits(x.energy_ledger().contact_dissipation, y.energy_ledger().contact_dissipation));
    CHECK(same_bits(x.energy_ledger().damping_dissipation, y.energy_ledger().damping_dissipation));
    CHECK(same_bits(x.energy_ledger().wall_work, y.energy_ledger().wall_work));
    const auto &lx = x.template contacts<0>(), &ly = y.template contacts<0>();
    CHECK(same_bits(lx.i, ly.i));
    CHECK(same_bits(lx.j, ly.j));
    CHECK(same_bits(lx.state, ly.state));
    CHECK(same_bits(lx.wall_state, ly.wall_state));
    CHECK(same_bits(x.template contacts<1>().wall_state, y.template contacts<1>().wall_state));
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

    // Save, load, save: the same bytes.
    const std::string again = temp_path("viscodem_again.vds");
    save_sample(load_sample(path), again);
    CHECK(read_text(path) == read_text(again));
    std::filesystem::remove(path);
    std::filesystem::remove(again);
}

} // namespace

TEST_CASE("saved, loaded and continued runs are bit-identical to an uninterrupted run") {
    SUBCASE("leapfrog") {
        check_continuation<Leapfrog>("viscodem_leapfrog.vds");
    }
    SUBCASE("velocity Verlet (forces carried between steps)") {
        check_continuation<VelocityVerlet>("viscodem_verlet.vds");
    }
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
    Simulation<Linear> x(a, {p}, {.time_step = dt, .log = nullptr});
    x.run(2000);
    const std::string path = temp_path("viscodem_periodic.vds");
    save_sample(x, path);
    x.run(2000);
    SampleData s = load_sample(path);
    s.settings.log = nullptr;
    Simulation<Linear> y(s.assembly, {p}, s.settings);
    restore(y, s);
    y.run(2000);
    CHECK(same_bits(x.assembly().body_position, y.assembly().body_position));
    CHECK(same_bits(x.assembly().body_velocity, y.assembly().body_velocity));
    CHECK(same_bits(x.contacts<0>().state, y.contacts<0>().state));
    CHECK(same_bits(x.energy_ledger().contact_dissipation, y.energy_ledger().contact_dissipation));
    std::filesystem::remove(path);
}

namespace {
// A law with a two-double state, to load a sample into the wrong laws.
struct TwoStateLaw {
    struct Params {
        double k = 1e7;
    };
    struct State {
        double a = 0.0, b = 0.0;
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

TEST_CASE("truncated, corrupt or mismatched sample files are refused with named errors") {
    using doctest::Contains;
    Simulation<Laws, Leapfrog, Servo, LocalDamping> sim(mixed_sample(), law_params,
                                                        {.time_step = dt, .log = nullptr}, {},
                                                        make_servo(), LocalDamping{0.7});
    sim.run(400);
    const std::string path = temp_path("viscodem_bad.vds");
    save_sample(sim, path);
    const std::string good = read_text(path);
    REQUIRE_NOTHROW(load_sample(path));

    CHECK_THROWS_WITH_AS(load_sample(temp_path("viscodem_no_such_file.vds")),
                         Contains("cannot read sample file"), input_error);

    write_text(path, good.substr(0, good.size() / 2));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("truncated"), input_error);

    // One mantissa digit of the first body's x position.
    std::string flipped = good;
    const auto at = flipped.find('.', flipped.find("\nbodies ") + 1) + 1;
    flipped[at] = flipped[at] == '0' ? '1' : '0';
    write_text(path, flipped);
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("corrupt"), input_error);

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
    body.replace(0, body.find('\n'), "viscodem-sample 7");
    write_text(path, with_checksum(body));
    CHECK_THROWS_WITH_AS(load_sample(path), Contains("format version 7"), input_error);

    // A good file into other laws.
    write_text(path, good);
    SampleData s = load_sample(path);
    s.settings.log = nullptr;
    Simulation<Linear> one_rule(s.assembly, {std::get<0>(law_params)}, s.settings);
    CHECK_THROWS_WITH_AS(restore(one_rule, s), Contains("sample has 2 contact rules"), input_error);
    using Other = ByPhase<Rule<phase::quartz, phase::quartz, TwoStateLaw>,
                          Rule<phase::any, phase::wall, Linear>>;
    Simulation<Other> other(s.assembly, {TwoStateLaw::Params{}, std::get<1>(law_params)},
                            s.settings);
    CHECK_THROWS_WITH_AS(restore(other, s), Contains("states of 8 bytes"), input_error);
    std::filesystem::remove(path);
}

TEST_CASE("overlap budgets survive save and load; a version 1 file reads without them") {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 1e-3, .density = 1000.0});
    a.add_disc({.center = {1.95e-3, 0.0}, .radius = 1e-3, .density = 1000.0});
    Simulation<Linear> sim(a, {Linear::Params{.normal_stiffness = 1e6}},
                           {.time_step = 1e-6, .log = nullptr});
    sim.set_overlap_budgets({-1.0, 1e-4 / 3.0});
    const std::string path =
        (std::filesystem::temp_directory_path() / "viscodem_budgets.vds").string();
    save_sample(sim, path);
    const SampleData d = load_sample(path);
    REQUIRE(d.overlap_budget.size() == 2);
    CHECK(d.overlap_budget[0] == -1.0);
    CHECK(d.overlap_budget[1] == 1e-4 / 3.0); // hexadecimal floats: exact
    Simulation<Linear> next(d.assembly, {Linear::Params{.normal_stiffness = 1e6}}, d.settings);
    restore(next, d);
    CHECK(next.overlap_budgets() == sim.overlap_budgets());
    // The same file as version 1 (no budgets line): read, with none.
    std::string text;
    {
        std::ifstream in(path, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        text = s.str();
    }
    std::string body = text.substr(0, text.rfind("checksum "));
    body.replace(body.find("viscodem-sample 2"), 17, "viscodem-sample 1");
    body.erase(body.find("overlap_budgets"));
    write_text(path, with_checksum(body));
    CHECK(load_sample(path).overlap_budget.empty());
    std::filesystem::remove(path);
}
