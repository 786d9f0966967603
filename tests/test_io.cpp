// Observers: history CSV, VTK snapshots, progress line. Each is checked against what the
// simulation itself reports, and all three together must leave the run bit-for-bit unchanged.
// The VTK files are also read back by VTK itself (tests/vtk_check.py, ctest case vtk_reader).
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "viscodem/contact/linear.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/history.hpp"
#include "viscodem/io/progress.hpp"
#include "viscodem/io/vtk.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
namespace fs = std::filesystem;

namespace {
// 20 discs (5 columns x 4 rows) in a 0.13 m x 0.2 m box, falling 5 mm onto the bottom wall.
// Even bodies: r = 10 mm, quartz; odd bodies: r = 8 mm, bitumen. tests/vtk_check.py relies on
// exactly this layout, dt and snapshot interval.
constexpr double dt = 1e-4;
constexpr double width = 0.13, height = 0.2, rho = 2650.0, g = 9.81;

Assembly falling_discs() {
    Assembly a;
    for (int k = 0; k < 20; ++k) {
        const bool even = k % 2 == 0;
        a.add_disc({.center = {0.015 + 0.025 * (k % 5), 0.015 + 0.025 * (k / 5)},
                    .radius = even ? 0.01 : 0.008,
                    .density = rho,
                    .phase = even ? phase::quartz : phase::bitumen});
    }
    a.add_box_walls({0.0, 0.0}, {width, height});
    return a;
}

// Frictionless, so the side walls carry no weight and the floor carries all of it at rest.
using Sim = Simulation<Linear>;
Sim make_sim() {
    const Linear::Params p{.normal_stiffness = 1e5, .normal_damping_ratio = 0.5};
    return Sim(falling_discs(), {p}, {.time_step = dt, .gravity = {0.0, -g}, .log = nullptr});
}

double total_weight() {
    double m = 0.0;
    for (int k = 0; k < 20; ++k) {
        const double r = k % 2 == 0 ? 0.01 : 0.008;
        m += rho * std::numbers::pi * r * r * 1.0;
    }
    return m * g;
}

fs::path scratch(const std::string& name) {
    const fs::path p =
        fs::temp_directory_path() / ("viscodem_test_io_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
}

// Values are written with 12 significant digits.
bool same_to_12_digits(double written, double value) {
    return std::fabs(written - value) <= 1e-11 * std::max(std::fabs(written), std::fabs(value));
}

struct Sample {
    std::size_t step;
    double time, kinetic_energy, contacts, floor_stress, contact_dissipation;
};
} // namespace

TEST_CASE("history recorder: header, one row per interval, values equal the simulation's") {
    const fs::path dir = scratch("history");
    const std::string path = (dir / "history.csv").string();
    auto sim = make_sim();
    int calls = 0;
    HistoryRecorder<Sim> h(path, 50, history::standard_columns(sim));
    h.add(history::step());
    h.add({"calls", [&calls](const auto&) { return double(++calls); }});
    std::vector<Sample> seen;
    const auto probe = [&](const Sim& s) {
        if (s.step_count() % 50 == 0)
            seen.push_back({s.step_count(), s.time(), s.assembly().kinetic_energy(),
                            double(s.active_contacts()),
                            s.assembly().walls[0].normal_stress(s.assembly().thickness),
                            s.energy_ledger().contact_dissipation});
    };
    // 0.6 s: the pile forms and comes to rest (checked below through the floor stress).
    sim.run(6000, h, probe);

    const CsvTable t = CsvTable::read(path);
    CHECK(t.names() == std::vector<std::string>{"time_s", "kinetic_energy_J", "contacts",
                                                "wall0_stress_Pa", "wall1_stress_Pa",
                                                "wall2_stress_Pa", "wall3_stress_Pa",
                                                "contact_dissipation_J", "damping_dissipation_J",
                                                "wall_work_J", "step", "calls"});
    REQUIRE(t.rows() == 120);
    REQUIRE(seen.size() == 120);
    CHECK(calls == 120); // the columns run at output steps only
    const auto time = t.values("time_s"), ke = t.values("kinetic_energy_J"),
               contacts = t.values("contacts"), floor = t.values("wall0_stress_Pa"),
               diss = t.values("contact_dissipation_J"), step = t.values("step");
    for (std::size_t k = 0; k < t.rows(); ++k) {
        CAPTURE(k);
        CHECK(step[k] == double(50 * (k + 1)));
        CHECK(time[k] == rel_approx(double(50 * (k + 1)) * dt).epsilon(1e-9));
        CHECK(same_to_12_digits(time[k], seen[k].time));
        CHECK(same_to_12_digits(ke[k], seen[k].kinetic_energy));
        CHECK(contacts[k] == seen[k].contacts);
        CHECK(same_to_12_digits(floor[k], seen[k].floor_stress));
        CHECK(same_to_12_digits(diss[k], seen[k].contact_dissipation));
    }
    // At rest (kinetic energy below 1e-6 of W x 1 cm), the floor carries the weight of the pile:
    // sigma = W / (L t), to 0.1 % (measured 0.02 %: the pile still breathes a little).
    CHECK(ke.back() < 1e-6 * total_weight() * 0.01);
    CHECK(floor.back() == rel_approx(total_weight() / width).epsilon(0.001));
    CHECK(diss.back() > 0.0);

    CHECK_THROWS_AS(h.add(history::wall_work()), input_error); // after the first row

    fs::remove_all(dir);
}

TEST_CASE("history recorder: a run shorter than the interval leaves the header and no rows") {
    const fs::path dir = scratch("history_short");
    auto s2 = make_sim();
    const std::string p2 = (dir / "short.csv").string();
    HistoryRecorder<Sim> h2(p2, 100, {history::time(), history::contacts()});
    s2.run(10, h2);
    const CsvTable t2 = CsvTable::read(p2);
    CHECK(t2.names() == std::vector<std::string>{"time_s", "contacts"});
    CHECK(t2.rows() == 0);
    fs::remove_all(dir);
}

TEST_CASE("history recorder: bad input names the field") {
    const fs::path dir = scratch("history_bad");
    const std::string path = (dir / "h.csv").string();
    CHECK_THROWS_WITH_AS(HistoryRecorder<Sim>(path, 0, {history::time()}),
                         doctest::Contains("interval"), input_error);
    CHECK_THROWS_WITH_AS(HistoryRecorder<Sim>(path, 1, {history::time(), history::time()}),
                         doctest::Contains("'time_s' appears twice"), input_error);
    CHECK_THROWS_WITH_AS(HistoryRecorder<Sim>(path, 1, {{"a,b", [](const auto&) { return 0.0; }}}),
                         doctest::Contains("'a,b'"), input_error);
    fs::remove_all(dir);
}

TEST_CASE("history recorder: creates its folder, and says why a file cannot be opened") {
    using doctest::Contains;
    const fs::path dir = scratch("history_folder");
    {
        auto sim = make_sim();
        const fs::path nested = dir / "no/such/dir/h.csv";
        HistoryRecorder<Sim> h(nested.string(), 5, {history::time()});
        CHECK(fs::is_directory(dir / "no/such/dir"));
        sim.run(10, h);
        CHECK(CsvTable::read(nested.string()).rows() == 2);
    }
    // A folder in the way of the file: the system's reason, not just "cannot write".
    const std::string is_dir =
        detail::concat("cannot write history file '", dir.string(), "': ", std::strerror(EISDIR));
    CHECK_THROWS_WITH_AS(HistoryRecorder<Sim>(dir.string(), 1, {history::time()}),
                         Contains(is_dir.c_str()), input_error);
    // A file in the way of the folder.
    std::ofstream(dir / "plain") << "x\n";
    const std::string blocked =
        detail::concat("cannot create the folder '", (dir / "plain/sub").string(),
                       "' of history file '", (dir / "plain/sub/h.csv").string(), "': ");
    CHECK_THROWS_WITH_AS(
        HistoryRecorder<Sim>((dir / "plain/sub/h.csv").string(), 1, {history::time()}),
        Contains(blocked.c_str()), input_error);
    try {
        HistoryRecorder<Sim>((dir / "plain/sub/h.csv").string(), 1, {history::time()});
        FAIL("no error");
    } catch (const input_error& e) {
        const std::string what = e.what();
        CAPTURE(what);
        CHECK(what.size() > blocked.size()); // a reason follows
    }
    fs::remove_all(dir);
}

// Also run by the ctest case vtk_reader with VISCODEM_VTK_OUT set, which then reads the files with
// VTK. Keep the name: tests/vtk.cmake selects this case by it.
TEST_CASE("vtk writer: snapshots and series") {
    const char* env = std::getenv("VISCODEM_VTK_OUT");
    const fs::path dir = env && *env ? fs::path(env) : scratch("vtk");
    auto sim = make_sim();
    VtkWriter vtk(dir, "fall", 500);
    sim.run(2000, vtk);
    REQUIRE(vtk.snapshots() == 4);

    for (const char* kind : {"", "_contacts", "_walls"}) {
        CAPTURE(kind);
        const std::string series = slurp(dir / (std::string("fall") + kind + ".pvd"));
        CHECK(count(series, "<DataSet ") == 4);
        for (int n = 0; n < 4; ++n) {
            const std::string file =
                "fall" + std::string(kind) + "_00000" + std::to_string(n) + ".vtp";
            CAPTURE(file);
            CHECK(fs::exists(dir / file));
            CHECK(count(series, "file=\"" + file + "\"") == 1);
        }
        CHECK(!fs::exists(dir / (std::string("fall") + kind + ".pvd.tmp")));
    }
    const std::string discs = slurp(dir / "fall_000003.vtp");
    CHECK(count(discs, "NumberOfPoints=\"20\"") == 1);
    for (const char* name : {"radius", "velocity", "angular_velocity", "angle", "phase", "body"})
        CHECK(count(discs, std::string("Name=\"") + name + "\"") == 1);
    const std::string walls = slurp(dir / "fall_walls_000003.vtp");
    CHECK(count(walls, "NumberOfLines=\"4\"") == 1);
    std::size_t contacts = 0;
    sim.for_each_contact([&](const ContactView&) { ++contacts; });
    CHECK(contacts > 0);
    CHECK(count(slurp(dir / "fall_contacts_000003.vtp"),
                "NumberOfLines=\"" + std::to_string(contacts) + "\"") == 1);

    // A second write at the same step adds nothing.
    vtk.write(sim);
    CHECK(vtk.snapshots() == 4);

    CHECK_THROWS_WITH_AS(VtkWriter(dir, "fall", 0), doctest::Contains("interval"), input_error);
    CHECK_THROWS_WITH_AS(VtkWriter(dir, "a/b", 1), doctest::Contains("'a/b'"), input_error);
    if (!env || !*env) fs::remove_all(dir);
}

TEST_CASE("observers only read: the run is bit-for-bit the same with and without them") {
    const fs::path dir = scratch("identity");
    auto with = make_sim();
    auto without = make_sim();
    HistoryRecorder<Sim> h((dir / "h.csv").string(), 7, history::standard_columns(with));
    VtkWriter vtk(dir / "vtk", "id", 300);
    std::ostringstream sink;
    Progress progress({.out = &sink, .force = true, .min_duration_s = 0.0, .decide_after_s = 0.0});
    with.run(1500, h, vtk, progress);
    without.run(1500);
    const auto &a = with.assembly(), &b = without.assembly();
    CHECK(a.body_position == b.body_position);
    CHECK(a.body_velocity == b.body_velocity);
    CHECK(a.body_angular_velocity == b.body_angular_velocity);
    CHECK(with.energy_ledger().contact_dissipation == without.energy_ledger().contact_dissipation);
    CHECK(with.active_contacts() == without.active_contacts());
    CHECK(h.rows() == 1500 / 7);
    CHECK(vtk.snapshots() == 5);
    CHECK(!sink.str().empty());
    fs::remove_all(dir);
}

namespace {
// One free disc: the progress tests need steps, not physics.
Sim lone_disc() {
    Assembly a;
    a.add_disc({.center = {0.0, 0.0}, .radius = 0.01, .density = rho});
    const Linear::Params p{.normal_stiffness = 1e5};
    return Sim(a, {p}, {.time_step = dt, .gravity = {0.0, -g}, .log = nullptr});
}
} // namespace

TEST_CASE("progress: rate, ETA and the expected-duration rule, on a simulated clock") {
    auto sim = lone_disc();
    std::ostringstream out;
    double seconds_per_step = 0.002;
    // Wall time advances with the step count, so the rate is exactly 1 / seconds_per_step.
    const auto clock = [&] { return seconds_per_step * double(sim.step_count()); };

    SUBCASE("a 4 s run shows the line") {
        Progress p({.out = &out, .force = true, .clock = clock});
        sim.run(2000, p);
        const std::string s = out.str();
        CHECK(p.active());
        CHECK(s.find("500 steps/s") != std::string::npos);
        // Decided at 1 s (500 steps done, 1500 to go at 500 steps/s).
        CHECK(s.find(" 25.0 %  500 steps/s  t = 0.05 s  ETA 0:03") != std::string::npos);
        CHECK(s.find("100.0 %  500 steps/s  t = 0.2 s  done in 0:04") != std::string::npos);
        CHECK(s.back() == '\n');
        CHECK(count(s, "\n") == 1);
        // Updates from 1 s to 4 s, at most one per 0.2 s, plus the final line.
        const std::size_t lines = count(s, "\r");
        CHECK(lines >= 14);
        CHECK(lines <= 17);
    }
    SUBCASE("a run expected to last 2 s stays silent") {
        seconds_per_step = 0.001;
        Progress p({.out = &out, .force = true, .clock = clock});
        sim.run(2000, p);
        CHECK(!p.active());
        CHECK(out.str().empty());
    }
    SUBCASE("without force it prints only to a terminal") {
        Progress p({.out = &out, .clock = clock});
        sim.run(2000, p);
        CHECK(p.active() == (::isatty(2) == 1));
        CHECK(out.str().empty() == (::isatty(2) != 1));
    }
    SUBCASE("the real clock: a fast run decides nothing and prints nothing") {
        Progress p({.out = &out, .force = true});
        sim.run(100, p);
        CHECK(out.str().empty());
    }
    SUBCASE("bad options name the field") {
        CHECK_THROWS_AS(Progress({.out = nullptr}), input_error);
        CHECK_THROWS_WITH_AS(Progress({.min_duration_s = -1.0}),
                             doctest::Contains("min_duration_s"), input_error);
    }
}

TEST_CASE("Config's range getters name the key and the value, and check counts before narrowing") {
    Config cfg = Config::parse("a = 2.5\nn = -1\nbig = 5000000000\nx = nan\nz = 0\n"
                               "[t]\nk = 7\n",
                               "c.toml");
    using doctest::Contains;
    CHECK(cfg.get_in("a", 0.0, 0.0, 3.0) == 2.5);
    CHECK_THROWS_WITH_AS(cfg.get_in("a", 0.0, 0.0, 1.0),
                         Contains("c.toml: a must be in [0, 1], got 2.5"), input_error);
    CHECK_THROWS_WITH_AS(cfg.get_in("x", 0.0, -1e300, 1e300), Contains("x must be in"),
                         input_error);
    CHECK_THROWS_WITH_AS(cfg.get_positive("z", 1.0), Contains("c.toml: z must be > 0, got 0"),
                         input_error);
    CHECK_THROWS_WITH_AS(cfg.get_count("n", 3, 0, 10), Contains("n must be in [0, 10], got -1"),
                         input_error);
    CHECK_THROWS_WITH_AS(cfg.get_integer_in("big", 0, 0, 1000000000),
                         Contains("big must be in [0, 1000000000], got 5000000000"), input_error);
    CHECK_THROWS_WITH_AS(cfg.get_in("n", 0.0, 0.0, 1.0), Contains("n must be in [0, 1], got -1"),
                         input_error);
    // Absent keys take the fallback as given (0 often means "automatic").
    CHECK(cfg.get_positive("absent", 0.0) == 0.0);
    CHECK(cfg.get_count("absent_count", 7, 1, 5) == 7);
    CHECK_THROWS_WITH_AS(cfg.table("t").get_count("k", 1, 1, 5),
                         Contains("t.k must be in [1, 5], got 7"), input_error);
    CHECK_THROWS_WITH_AS(cfg.get_count("a", 1, 0, 5), Contains("'a' must be an integer"),
                         input_error);
}

TEST_CASE("Config errors give the file, the key's line, the key's path and the value") {
    using doctest::Contains;
    Config cfg = Config::parse("a = 2.5\n"
                               "s = \"word\"\n"
                               "\n"
                               "[t]\n"
                               "k = 7\n"
                               "list = [1, \"two\"]\n"
                               "u = 4\n",
                               "c.toml");
    CHECK(cfg.line("a") == 1u);
    CHECK(cfg.line("t") == 4u);
    CHECK(!cfg.line("absent"));
    CHECK_THROWS_WITH_AS(cfg.get_in("a", 0.0, 0.0, 1.0),
                         Contains("c.toml: a must be in [0, 1], got 2.5 (line 1)"), input_error);
    CHECK_THROWS_WITH_AS(cfg.get<double>("s"),
                         Contains("c.toml: 's' must be a number, got 'word' (line 2)"),
                         input_error);
    CHECK_THROWS_WITH_AS(cfg.table("s"),
                         Contains("c.toml: 's' must be a table, got 'word' (line 2)"), input_error);
    Config& t = cfg.table("t");
    CHECK_THROWS_WITH_AS(t.get_count("k", 1, 1, 5),
                         Contains("c.toml: t.k must be in [1, 5], got 7 (line 5)"), input_error);
    CHECK_THROWS_WITH_AS(
        t.get<std::vector<double>>("list"),
        Contains("'t.list' must be an array of numbers, got [ 1, 'two' ] (line 6)"), input_error);
    CHECK_THROWS_WITH_AS(t.get<bool>("u"), Contains("'t.u' must be true or false, got 4 (line 7)"),
                         input_error);
    // A program's own check on a value it read points at the same place.
    CHECK(std::string(t.key_error("u", "t.u = 4 is odd").what()) ==
          "c.toml: t.u = 4 is odd (line 7)");
    // A required key that is absent points to a near one the file does give.
    Config typo = Config::parse("[normal]\nmaxwel_stiffness = 1e6\n", "m.toml");
    CHECK_THROWS_WITH_AS(typo.table("normal").get<double>("maxwell_stiffness"),
                         Contains("m.toml: missing key 'normal.maxwell_stiffness'; the file has "
                                  "'normal.maxwel_stiffness' (line 2)"),
                         input_error);
}

TEST_CASE("Config: an unknown key suggests the nearest key read from its table, if near") {
    using doctest::Contains;
    const auto unknown = [](const std::string& text) {
        Config cfg = Config::parse(text, "run.toml");
        cfg.get_or("radius_m", 0.05);
        cfg.get_or("time_step_s", 1e-4);
        cfg.get_or("scheme", std::string("central"));
        Config& n = cfg.table("normal");
        n.get_or("maxwell_stiffness_N_per_m", 1e6);
        n.get_or("kelvin_stiffness_N_per_m", 4e5);
        try {
            cfg.finish();
        } catch (const input_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK(unknown("radius_m = 0.05\ntime_step_s = 1e-4\n[normal]\n") == "no error");
    CHECK(unknown("radius_m = 0.05\ntme_step_s = 1e-4\n") ==
          "run.toml: unknown key 'tme_step_s' = 0.0001 (line 2); did you mean 'time_step_s'?");
    // Far from every key: nothing is suggested.
    const std::string far = unknown("\ncolour = 'red'\n");
    CHECK(far == "run.toml: unknown key 'colour' = 'red' (line 2)");
    CHECK(far.find("did you mean") == std::string::npos);
    // A transposition is one edit; a sub-table's keys come with their path.
    CHECK(unknown("[normal]\nmaxwell_stiffnses_N_per_m = 1e6\n") ==
          "run.toml: unknown key 'normal.maxwell_stiffnses_N_per_m' = 1000000 (line 2); did you "
          "mean 'normal.maxwell_stiffness_N_per_m'?");
    // A misspelt table, and a top-level key written below a table header.
    CHECK(unknown("[normall]\nx = 1\n") ==
          "run.toml: unknown key 'normall', a table (line 1); did you mean 'normal'?");
    CHECK(unknown("[normal]\nkelvin_stiffness_N_per_m = 4e5\ntime_step_s = 1e-4\n") ==
          "run.toml: unknown key 'normal.time_step_s' = 0.0001 (line 3); did you mean "
          "'time_step_s'? (keys below a [table] header belong to that table)");
    // Every unknown key, in the order of the file.
    CHECK(unknown("[normal]\nmaxwell = 1\n[extra]\n\nschem = 'exact'\n") ==
          "run.toml: unknown key 'normal.maxwell' = 1 (line 2)\n"
          "run.toml: unknown key 'extra', a table (line 3)");
    CHECK(unknown("schem = 'exact'\nradius = 1\n") ==
          "run.toml: unknown key 'schem' = 'exact' (line 1); did you mean 'scheme'?\n"
          "run.toml: unknown key 'radius' = 1 (line 2); did you mean 'radius_m'?");

    CHECK(detail::edit_distance("time_step_s", "tiem_step_s") == 1);
    CHECK(detail::edit_distance("tme_step_s", "time_step_s") == 1);
    CHECK(detail::edit_distance("", "abc") == 3);
    CHECK(detail::edit_distance("kitten", "sitting") == 3);
    CHECK(detail::nearest_keys("n", {"x", "m"}).empty()); // one letter is no typo of another
}

TEST_CASE("Config: arrays of tables and of strings") {
    using doctest::Contains;
    Config cfg = Config::parse("n = 1\n"
                               "[[stage]]\n"
                               "type = 'pour'\n"
                               "walls = ['top', 'left']\n"
                               "\n"
                               "[[stage]]\n"
                               "type = 'hold'\n"
                               "duratoin_s = 2\n",
                               "s.toml");
    (void)cfg.get<int>("n");
    const auto stages = cfg.tables("stage");
    REQUIRE(stages.size() == 2);
    CHECK(stages[0]->get<std::string>("type") == "pour");
    CHECK(stages[0]->get<std::vector<std::string>>("walls") ==
          std::vector<std::string>{"top", "left"});
    CHECK(stages[0]->header_line() == 2u);
    CHECK(stages[1]->header_line() == 6u);
    CHECK(stages[1]->path("type") == "stage[2].type");
    CHECK(cfg.tables("stage")[1] == stages[1]); // the same child each time
    CHECK(cfg.tables("absent").empty());
    // A required key missing from an element names that element's header line, after the
    // near key the file has.
    CHECK_THROWS_WITH_AS(stages[1]->get<double>("duration_s"),
                         Contains("s.toml: missing key 'stage[2].duration_s'; the file has "
                                  "'stage[2].duratoin_s' (line 8) (in the table from line 6)"),
                         input_error);
    (void)stages[1]->get<std::string>("type");
    CHECK_THROWS_WITH_AS(cfg.finish(),
                         Contains("s.toml: unknown key 'stage[2].duratoin_s' = 2 (line 8)"),
                         input_error);
    CHECK_THROWS_WITH_AS(stages[0]->get<std::vector<std::string>>("type"),
                         Contains("'stage[1].type' must be an array of strings, got 'pour' "
                                  "(line 3)"),
                         input_error);
    CHECK_THROWS_WITH_AS(cfg.tables("n"),
                         Contains("s.toml: 'n' must be an array of tables ([[n]] headers), got 1 "
                                  "(line 1)"),
                         input_error);
}
