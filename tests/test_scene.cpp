// What the scene runner (examples/scene) is built from: a law picked at run time (OneOf), a
// boundary control swapped between stages, discs placed on a lattice, and the scene reader.
// The runner itself, its shipped scenes and its refusals are ctest cases (tests/scene.cmake).
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "viscodem/boundary/switchable.hpp"
#include "viscodem/contact/one_of.hpp"
#include "viscodem/sample/lattice.hpp"
#include "viscodem/scene/read.hpp"
#include "viscodem/scene/run.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;

namespace {
// 30 discs falling into a box, some touching the walls by the end.
Assembly falling() {
    Assembly a;
    a.add_box_walls({0.0, 0.0}, {0.03, 0.05});
    for (int k = 0; k < 30; ++k)
        a.add_disc({.center = {0.003 + 0.005 * (k % 5) + 1e-4 * (k % 3), 0.003 + 0.005 * (k / 5)},
                    .radius = 1.5e-3 + 2e-4 * (k % 4),
                    .density = 2650.0,
                    .velocity = {0.01 * (k % 7 - 3), 0.0}});
    return a;
}

template <class Sim>
std::vector<Vec2> fall(Sim sim) {
    sim.run(20000);
    return sim.assembly().body_position;
}

void check_same(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
    REQUIRE(a.size() == b.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, norm(a[k] - b[k]));
    // The same arithmetic; only a compiler that fuses multiply-adds differently in the two
    // force loops could leave round-off.
    CHECK(worst <= 1e-12);
}
} // namespace

TEST_CASE("OneOf: the picked law acts exactly as that law alone") {
    using L = OneOf<Linear, Burgers, Sum<Linear, Capillary<>>>;
    const Settings s{.time_step = 2e-6,
                     .gravity = {0.0, -9.81},
                     .threads = 1,
                     .log = nullptr,
                     .lane_loop = false};
    const Linear::Params lin{.normal_stiffness = 1e6,
                             .tangential_stiffness = 5e5,
                             .friction = 0.5,
                             .normal_damping_ratio = 0.3};
    check_same(fall(Simulation<Linear>(falling(), {lin}, s)),
               fall(Simulation<L>(falling(), {L::make<Linear>(lin)}, s)));
    const Burgers::Params bur{.normal = {1e6, 5e3, 1e6, 1e3},
                              .shear = {5e5, 2.5e3, 5e5, 5e2},
                              .friction = 0.4,
                              .tension = true,
                              .bond_gap = 1e-5,
                              .scheme = BurgersScheme::exact};
    check_same(fall(Simulation<Burgers>(falling(), {bur}, s)),
               fall(Simulation<L>(falling(), {L::make<Burgers>(bur)}, s)));
    const Sum<Linear, Capillary<>>::Params wet{lin,
                                               {.bridge_volume = 1e-11, .surface_tension = 0.0728}};
    check_same(fall(Simulation<Sum<Linear, Capillary<>>>(falling(), {wet}, s)),
               fall(Simulation<L>(falling(), {L::make<Sum<Linear, Capillary<>>>(wet)}, s)));

    // The hooks follow the pick.
    CHECK(L::stiffness(L::make<Linear>(lin)) == Linear::stiffness(lin));
    CHECK(L::stiffness(L::make<Burgers>(bur)) == Burgers::stiffness(bur));
    CHECK(L::reach(L::make<Burgers>(bur), 1e-3, 1e-3) == 1e-5);
    CHECK(L::reach(L::make<Sum<Linear, Capillary<>>>(wet), 1e-3, 1e-3) ==
          Capillary<>::reach(wet.second, 1e-3, 1e-3));
    CHECK(L::damping_ratio(L::make<Linear>(lin), 1e-3) == Linear::damping_ratio(lin, 1e-3));
    CHECK(L::damping_ratio(L::make<Burgers>(bur), 1e-3) == 0.0); // series dashpots only
    CHECK(L::index_of<Burgers>() == 2);
}

TEST_CASE("OneOf: unset is no law; a picked law's bad parameter is refused by that law") {
    using L = OneOf<Linear, Burgers>;
    const L::Params unset{};
    CHECK(!L::is_set(unset));
    L::validate(unset);
    CHECK(L::stiffness(unset) == 0.0);
    CHECK(L::reach(unset, 1e-3, 1e-3) == 0.0);
    const ContactKinematics k{.overlap = 1e-4,
                              .overlap_rate = 0.1,
                              .dt = 1e-6,
                              .effective_mass = 1e-3,
                              .radius_i = 1e-3,
                              .radius_j = 1e-3};
    const auto r = L::evaluate(unset, {}, k);
    CHECK(r.normal_force == 0.0);
    CHECK(r.tangential_force == 0.0);
    // A contact's state is that of its law, fresh where it held another's.
    const auto lin = L::evaluate(L::make<Linear>({.normal_stiffness = 1e6}), {}, k);
    CHECK(lin.normal_force == rel_approx(100.0));
    CHECK(lin.state.index() == 1);
    CHECK(error_of([] {
              L::validate(L::make<Linear>({.normal_stiffness = -1.0}));
          }).find("linear normal_stiffness [N/m] must be > 0") != std::string::npos);
}

TEST_CASE("lattice_positions: apart, inside, shuffled by the seed, around obstacles") {
    std::vector<double> d;
    for (int k = 0; k < 60; ++k) d.push_back(1e-3 + 1e-5 * k); // ascending, as a sieve gives
    const Vec2 lo{0.0, 0.0}, hi{0.02, 0.03};
    const auto at = lattice_positions(d, lo, hi, {.seed = 3});
    REQUIRE(at.size() == d.size());
    for (std::size_t i = 0; i < at.size(); ++i) {
        const double r = 0.5 * d[i];
        CHECK(at[i].x - r > lo.x);
        CHECK(at[i].x + r < hi.x);
        CHECK(at[i].y - r > lo.y);
        CHECK(at[i].y + r < hi.y);
        for (std::size_t j = 0; j < i; ++j) CHECK(norm(at[i] - at[j]) > r + 0.5 * d[j]);
    }
    // Rows fill from the bottom: pitch 1.05 of the largest diameter, 11 places a row (the
    // row stretched to the width), so six rows, the last half full.
    const double pitch = 1.05 * d.back();
    double top = 0.0;
    for (const Vec2& p : at) top = std::max(top, p.y);
    CHECK(top > 5.0 * pitch);
    CHECK(top < 6.0 * pitch);
    // The largest discs are not all in the last places (the order is shuffled).
    CHECK(at.back().y < top - 1e-3);
    CHECK(lattice_positions(d, lo, hi, {.seed = 3}) == at);
    CHECK(lattice_positions(d, lo, hi, {.seed = 4}) != at);

    // Periodic: apart through the seams too; an obstacle's neighbourhood stays free.
    const PebbleSpec big{{0.0, 0.0}, 4e-3, phase::quartz}; // at a corner: seen in all four
    LatticeOptions opt{.seed = 1, .periodic = true, .obstacles = {big}};
    const auto wrap = lattice_positions(d, lo, hi, opt);
    const Domain cell = Domain::periodic(lo, hi);
    for (std::size_t i = 0; i < wrap.size(); ++i) {
        CHECK(norm(cell.minimum_image(wrap[i] - big.center)) > big.radius + 0.5 * d[i]);
        for (std::size_t j = 0; j < i; ++j)
            CHECK(norm(cell.minimum_image(wrap[i] - wrap[j])) > 0.5 * (d[i] + d[j]));
    }
    // Too many for the rectangle: refused, saying how many fit.
    CHECK(error_of([&] {
              lattice_positions(d, lo, {0.01, 0.005}, {});
          }).find("60 discs of largest diameter 0.00159 m need as many places") !=
          std::string::npos);
}

TEST_CASE("SwitchableBoundary: holds the walls until a control is set, which runs and is read") {
    std::vector<Wall> walls(1);
    walls[0].a = {0.0, 1.0};
    walls[0].b = {1.0, 1.0};
    walls[0].velocity = {0.0, -2.0};
    SwitchableBoundary b;
    CHECK(b.holding());
    b(walls, {});
    CHECK(walls[0].velocity == Vec2{});
    b.set([](std::vector<Wall>& w, const StepInfo& i) { w[0].velocity = {i.time, 0.0}; });
    b(walls, {.time = 3.0});
    CHECK(walls[0].velocity == Vec2{3.0, 0.0});
    CHECK(b.get<StressPlatens>() == nullptr);
    b.set(PrescribedWalls{});
    CHECK(b.get<PrescribedWalls>() != nullptr);
    b.hold();
    b(walls, {});
    CHECK(walls[0].velocity == Vec2{});
}

namespace {
const std::string two_phases = R"(time_step_s = 1e-6
[box]
width_m = 0.02
height_m = 0.02
[[discs]]
phase = "quartz"
density_kg_per_m3 = 2650.0
sieve_opening_mm = [1.0, 1.4]
percent_passing = [0.0, 100.0]
area_fraction = 0.2
[[discs]]
phase = "water"
density_kg_per_m3 = 1000.0
x_m = [0.01]
y_m = [0.015]
radius_m = [0.5e-3]
velocity_y_m_per_s = [-0.5]
[contacts.quartz_quartz]
law = "linear"
normal_stiffness_N_per_m = 1e6
friction = 0.5
[contacts.water_quartz]
law = "burgers+capillary"
normal_maxwell_stiffness_N_per_m = 1e6
normal_maxwell_viscosity_N_s_per_m = 1e4
normal_kelvin_stiffness_N_per_m = 1e6
normal_kelvin_viscosity_N_s_per_m = 1e3
shear_maxwell_stiffness_N_per_m = 5e5
shear_maxwell_viscosity_N_s_per_m = 5e3
shear_kelvin_stiffness_N_per_m = 5e5
shear_kelvin_viscosity_N_s_per_m = 5e2
friction = inf
bridge_volume_m3 = 1e-12
surface_tension_N_per_m = 0.0728
[contacts.water_water]
law = "linear"
normal_stiffness_N_per_m = 1e5
friction = 0.0
[contacts.quartz_wall]
law = "linear"
normal_stiffness_N_per_m = 1e6
friction = 0.0
[contacts.wall_water]
law = "linear"
normal_stiffness_N_per_m = 1e6
friction = 0.0
[[stages]]
type = "hold"
duration_s = 1e-5
)";

scene::Spec read(const std::string& text) {
    Config cfg = Config::parse(text, "t.toml");
    return scene::read_scene(cfg);
}
} // namespace

TEST_CASE("read_scene: pairs named either way, laws by name, discs listed and from a curve") {
    const scene::Spec s = read(two_phases);
    using scene::Law, scene::rule_of;
    CHECK(s.laws[rule_of(phase::quartz, phase::quartz)].index() == 1);
    const auto& wet = s.laws[rule_of(phase::quartz, phase::water)];
    REQUIRE(wet.index() == Law::index_of<Sum<Burgers, Capillary<>>>());
    const auto& p = std::get<Law::index_of<Sum<Burgers, Capillary<>>>()>(wet);
    CHECK(p.first.normal.kelvin_viscosity == 1e3);
    CHECK(std::isinf(p.first.friction));
    CHECK(p.first.scheme == BurgersScheme::exact);
    CHECK(p.second.surface_tension == 0.0728);
    CHECK(Law::is_set(s.laws[rule_of(phase::water, phase::wall)]));
    CHECK(!Law::is_set(s.laws[rule_of(phase::bitumen, phase::bitumen)])); // no bitumen here

    // The curve's discs fill their area fraction (to the last disc); the listed one is as given.
    const Assembly a = scene::build_assembly(s);
    double quartz = 0.0;
    std::size_t water = 0;
    for (std::size_t k = 0; k < a.pebble_count(); ++k) {
        if (a.pebble_phase[k] == phase::water) {
            ++water;
            CHECK(a.pebble_radius[k] == 0.5e-3);
            CHECK(a.body_velocity[a.pebble_body[k]] == Vec2{0.0, -0.5});
            CHECK(a.body_mass[a.pebble_body[k]] == rel_approx(1000.0 * std::numbers::pi * 0.25e-6));
        } else {
            quartz += std::numbers::pi * a.pebble_radius[k] * a.pebble_radius[k];
        }
    }
    CHECK(water == 1);
    CHECK(std::fabs(quartz / (0.02 * 0.02) - 0.2) < std::numbers::pi * 0.49e-6 / (0.02 * 0.02));
    CHECK(a.walls.size() == 4);
    scene::SceneSimulation sim = scene::make_simulation(s, nullptr);
    sim.run(10);
}

TEST_CASE("read_scene: refusals name the file, the key or pair, the value and the line") {
    const auto refused = [](const std::string& from, const std::string& to) {
        std::string text = two_phases;
        const auto at = text.find(from);
        REQUIRE(at != std::string::npos);
        text.replace(at, from.size(), to);
        return error_of([&] { read(text); });
    };
    CHECK(refused("[contacts.water_water]", "[contacts.quartz_water]\nlaw = \"linear\"\n"
                                            "[contacts.water_water]") ==
          "t.toml: [contacts.quartz_water] and [contacts.water_quartz] are the same phase pair: "
          "give it once (line 22)");
    // The pair table for water-wall removed: a water disc in a box has no law against the walls.
    CHECK(refused("[contacts.wall_water]", "[contacts.wall_bitumen]") ==
          "t.toml: no law for the phase pair (water, wall): add a table [contacts.water_wall] "
          "with a law (discs[2], line 11 (water); the walls of [box], line 2)");
    CHECK(refused("friction = inf", "friction = -0.1") ==
          "t.toml: contacts.water_quartz.friction must be in [0, inf], got -0.1 (line 32)");
    CHECK(refused("phase = \"water\"", "phase = \"oil\"") ==
          "t.toml: discs[2].phase must be quartz, bitumen or water, got 'oil' (line 12)");
    CHECK(refused("radius_m = [0.5e-3]", "radius_m = [0.5e-3, 1e-3]") ==
          "t.toml: discs[2].radius_m has 2 values, x_m has 1: one per disc (line 16)");
    CHECK(refused("percent_passing = [0.0, 100.0]", "percent_passing = [0.0, 90.0]")
              .find("t.toml: discs[1].sieve_opening_mm: percent passing must reach 100 at the "
                    "largest opening, got 90 % at 1.4 mm (line 9)") != std::string::npos);
    CHECK(refused("area_fraction = 0.2", "area_fraction = 1.2") ==
          "t.toml: discs[1].area_fraction must be in (0, 1), got 1.2 (line 10)");
    CHECK(refused("type = \"hold\"\nduration_s = 1e-5", "type = \"pour\"\nduration_s = 1e-5") ==
          "t.toml: stages[1].type = 'pour' needs gravity: gravity_m_per_s2 is 0 (line 48)");
    CHECK(refused("type = \"hold\"", "type = \"servo\"\nstress_Pa = 1e3\nwalls = [\"top\", "
                                     "\"roof\"]") ==
          "t.toml: stages[1].walls: walls are bottom, right, top and left, got 'roof' (line 50)");
    CHECK(refused("[[stages]]", "[output]\npacking_window = [0.5, 0.0, 0.4, 1.0]\n[[stages]]") ==
          "t.toml: output.packing_window must be [x0, y0, x1, y1], fractions of the box with "
          "0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1 (line 48)");
}

TEST_CASE("read_scene: a sieve curve from a file beside the scene") {
    const auto dir = std::filesystem::temp_directory_path() / "viscodem_test_scene_csv";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "curve.csv") << "sieve_opening_mm,percent_passing\n1.0,0\n1.4,100\n";
    std::string text = two_phases;
    const std::string inline_curve =
        "sieve_opening_mm = [1.0, 1.4]\npercent_passing = [0.0, 100.0]";
    text.replace(text.find(inline_curve), inline_curve.size(), "sieve_csv = \"curve.csv\"");
    std::ofstream(dir / "scene.toml") << text;
    const scene::Spec s = scene::read_scene((dir / "scene.toml").string());
    REQUIRE(s.discs[0].sieve);
    CHECK(s.discs[0].sieve->opening == std::vector<double>{1.0e-3, 1.4e-3});
    CHECK(s.source == (dir / "scene.toml").string());
    // The same curve inline gives the same discs.
    CHECK(scene::build_assembly(s).body_position ==
          scene::build_assembly(read(two_phases)).body_position);
    std::filesystem::remove_all(dir);
}
