// The oil-sand study's dispatch (examples/oil_sand_cyclic/tasks.hpp, launch.hpp) and its sweep
// config (report.hpp): the schedule hands tasks out only once their sample is prepared, skips
// what a failure leaves without a sample, and runs each task once however many threads take
// them; records survive packing byte for byte; rows render as CsvWriter writes them; [[samples]]
// entries are laid over [sample] and named in errors; a process started as one of several MPI
// ranks is recognised from its environment.
#include <doctest/doctest.h>

#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../examples/oil_sand_cyclic/launch.hpp"
#include "../examples/oil_sand_cyclic/tasks.hpp"
#include "viscodem/io/csv.hpp"

using namespace flagship;
using TaskState = Schedule::State;

TEST_CASE("the schedule releases a test when its prepare is done and skips it when it failed") {
    // Tasks 0, 1: prepares; 2, 3 need 0; 4 needs 1; 5 needs 4 (a chain).
    Schedule s({{}, {}, {0}, {0}, {1}, {4}});
    CHECK(s.take() == 0u);
    CHECK(s.take() == 1u);
    CHECK_FALSE(s.take().has_value()); // the tests wait for their samples
    s.finish(0, true);
    CHECK(s.state(2) == TaskState::ready);
    CHECK(s.state(4) == TaskState::waiting);
    CHECK(s.take() == 2u);
    s.finish(1, false); // prepare 1 failed: 4 and, through it, 5 are skipped
    CHECK(s.state(4) == TaskState::skipped);
    CHECK(s.state(5) == TaskState::skipped);
    CHECK(s.failed_need(5) == 4u);
    CHECK(s.failed_need(4) == 1u);
    CHECK_FALSE(s.resolved());
    CHECK(s.take() == 3u);
    s.finish(2, true);
    s.finish(3, true);
    CHECK(s.resolved());
    CHECK_THROWS_AS(s.finish(3, true), std::exception); // not running
}

TEST_CASE("threads taking tasks run each once, a test only after its prepare") {
    // 4 prepares, each with 5 tests; tasks take random times.
    std::vector<std::vector<std::size_t>> needs(4);
    for (std::size_t p = 0; p < 4; ++p)
        for (int f = 0; f < 5; ++f) needs.push_back({p});
    Schedule schedule(needs);
    ScheduleFeed feed(schedule);
    std::mutex guard;
    std::vector<int> runs(needs.size(), 0);
    std::vector<bool> finished(needs.size(), false);
    bool order_kept = true;
    std::atomic<int> running = 0, most = 0;
    const auto worker = [&](unsigned seed) {
        std::mt19937 rng(seed);
        while (const auto t = feed.next()) {
            {
                std::lock_guard lock(guard);
                ++runs[*t];
                for (std::size_t n : needs[*t]) order_kept = order_kept && finished[n];
            }
            const int now = ++running;
            most = std::max(most.load(), now);
            std::this_thread::sleep_for(std::chrono::microseconds(rng() % 3000));
            --running;
            {
                std::lock_guard lock(guard);
                finished[*t] = true;
            }
            TaskOutcome o;
            o.ok = true;
            feed.done(*t, o);
        }
    };
    std::vector<std::thread> threads;
    for (unsigned k = 0; k < 4; ++k) threads.emplace_back(worker, k + 1);
    for (auto& t : threads) t.join();
    CHECK(schedule.resolved());
    CHECK(order_kept);
    for (std::size_t t = 0; t < runs.size(); ++t) {
        CAPTURE(t);
        CHECK(runs[t] == 1);
        CHECK(schedule.state(t) == TaskState::done);
    }
    CHECK(most.load() > 1); // the threads did run tasks side by side
}

TEST_CASE("a record packed for MPI comes back byte for byte") {
    CaseRecord r{"a,1,2\n", "",        std::string("x\0y", 3),        "c\nd\n", "| 1 |\n",
                 "",        "| z |\n", {"first warning", "", "third"}};
    const CaseRecord back = case_record(unpack(pack(fields(r))));
    CHECK(back.summary == r.summary);
    CHECK(back.checks == r.checks);
    CHECK(back.by_law == r.by_law);
    CHECK(back.cycles == r.cycles);
    CHECK(back.report_checks == r.report_checks);
    CHECK(back.report_results == r.report_results);
    CHECK(back.report_contacts == r.report_contacts);
    CHECK(back.warnings == r.warnings);
    const std::string bytes = pack({"abc", "de"});
    CHECK(unpack(bytes) == std::vector<std::string>{"abc", "de"});
    CHECK_THROWS(unpack(bytes.substr(0, bytes.size() - 1)));
    CHECK_THROWS(unpack(bytes.substr(0, 5)));
}

TEST_CASE("a rendered CSV line is what CsvWriter writes") {
    const std::vector<double> v{-30.0, 10.0, 596077484.535123, 1.0 / 3.0, 1e-300, 0.0, 2.5e-7};
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() / "viscodem_study_tasks_line.csv";
    {
        CsvWriter w(path.string(), {"a", "b", "c", "d", "e", "f", "g"});
        w.row(v);
    }
    std::ifstream in(path);
    std::string header, line;
    std::getline(in, header);
    std::getline(in, line);
    CHECK(flagship::detail::csv_line("", v) == line + "\n");
    CHECK(flagship::detail::csv_line("crop_b", v) == "crop_b," + line + "\n");
    std::filesystem::remove(path);
}

namespace {
const std::string sweep_top = R"(
temperatures_C = [-30.0, 10.0]
frequencies_Hz = [10.0]

[sample]
image_png = "../data/oil_sand_micrograph.png"
labels_png = "../data/oil_sand_micrograph_grains.png"
meta_json = "../data/oil_sand_micrograph.json"
dsr_csv = "../data/bitumen_dsr.csv"

[sample.micrograph]
crop_width_px = 150
crop_height_px = 110
quartz_max_pebbles = 12
)";

Study study_of(const std::string& text) {
    Config cfg = Config::parse(text, "sweep.toml");
    return read_study(cfg, std::filesystem::path(VISCODEM_SOURCE_DIR) / "tests");
}

std::string error_of(const std::string& text) {
    try {
        (void)study_of(text);
    } catch (const std::exception& e) {
        return e.what();
    }
    return "no error";
}
} // namespace

TEST_CASE("[[samples]] entries are laid over [sample]") {
    const Study s = study_of(sweep_top + R"(
[[samples]]
name = "a"
micrograph = { crop_x_px = 425, crop_y_px = 320 }

[[samples]]
name = "b-2"
micrograph = { crop_x_px = 200, crop_y_px = 500, water_mass_fraction = 0.02, water_film_seed = 9 }

[[samples]]
name = "grains"
psd_csv = "../data/athabasca_psd.csv"
psd = { seed = 4, grains = 20 }
)");
    REQUIRE(s.sweep);
    REQUIRE(s.samples.size() == 3);
    const auto& a = s.samples[0].run;
    CHECK(s.samples[0].name == "a");
    CHECK(a.micrograph.crop_x == 425);
    CHECK(a.micrograph.crop_width == 150); // from [sample.micrograph]
    CHECK(a.micrograph.quartz_fill.max_pebbles == 12);
    CHECK(a.micrograph.water_mass_fraction == 0.0);
    const auto& b = s.samples[1].run;
    CHECK(b.micrograph.crop_y == 500);
    CHECK(b.micrograph.crop_width == 150);
    CHECK(b.micrograph.water_mass_fraction == 0.02); // the entry's
    CHECK(b.micrograph.water_films.seed == 9u);
    CHECK(b.micrograph.quartz_fill.max_pebbles == 12);
    // Another source: none of [sample]'s image, nor its crop.
    const auto& g = s.samples[2].run;
    CHECK(g.image_png.empty());
    CHECK(g.psd_csv.ends_with("athabasca_psd.csv"));
    CHECK(g.psd.seed == 4u);
    CHECK(g.psd.grains == 20u);
    CHECK(g.micrograph.crop_width == 0);
    CHECK(g.micrograph.quartz_fill.max_pebbles == 12); // not the image's: kept
    CHECK(g.model.dsr_csv == a.model.dsr_csv);         // the physics is shared
    CHECK(s.samples[0].fingerprint != s.samples[1].fingerprint);
    CHECK(s.samples[0].fingerprint != s.samples[2].fingerprint);
    CHECK(s.sample.micrograph.crop_x == 425); // the report's sample: the first
}

TEST_CASE("without [[samples]] the sample and its fingerprint are [sample]'s") {
    Config cfg = Config::parse(sweep_top, "one.toml");
    const Study s = read_study(cfg, std::filesystem::path(VISCODEM_SOURCE_DIR) / "tests");
    CHECK_FALSE(s.sweep);
    REQUIRE(s.samples.size() == 1);
    CHECK(s.samples[0].name.empty());
    // The FNV-1a of [sample]'s canonical text, as prepared_<T>C.toml files have always held it.
    Config again = Config::parse(sweep_top, "one.toml");
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : again.table("sample").canonical_text()) h = (h ^ ch) * 1099511628211ull;
    std::ostringstream hex;
    hex << std::hex << h;
    CHECK(s.samples[0].fingerprint == hex.str());
    CHECK(tag("", -30.0, 10.0) == "-30C_10Hz");
    CHECK(tag("b-2", -30.0, 10.0) == "b-2_-30C_10Hz");
}

TEST_CASE("a [[samples]] entry's errors name the entry, its key and its line") {
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"a\"\nquartz = { friction = 0.2 }\n")
              .starts_with("sweep.toml: unknown key 'samples[0].quartz', a table (line 17)"));
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"a\"\nquartz = { friction = 0.2 }\n")
              .find("the rest of the physics is [sample]'s") != std::string::npos);
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"a\"\nmicrograph = { crop_x_px = -5 }\n") ==
          "sweep.toml (sample 'a'): sample.micrograph.crop_x_px must be in [0, 1000000], got -5 "
          "(line 17)");
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"a\"\n[[samples]]\nname = \"a\"\n") ==
          "sweep.toml: samples[1].name \"a\" is another entry's too: their files would clash "
          "(line 18)");
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"2a\"\n")
              .starts_with("sweep.toml: samples[0].name must be 1-64 letters, digits, '_' or '-', "
                           "starting with a "
                           "letter"));
    CHECK(error_of(sweep_top + "[[samples]]\nname = \"a/b\"\n").find("got \"a/b\"") !=
          std::string::npos);
    CHECK(error_of(sweep_top + "[[samples]]\nnmae = \"a\"\n") ==
          "sweep.toml: missing key 'samples[0].name'; the file has 'samples[0].nmae' (line 16)");
    CHECK(error_of("samples = 3\n" + sweep_top)
              .starts_with("sweep.toml: samples must be a non-empty array of tables"));
    CHECK(error_of("samples = []\n" + sweep_top)
              .starts_with("sweep.toml: samples must be a non-empty array of tables"));
}

namespace {
/// Sets or clears environment variables for one scope.
struct Environment {
    std::vector<std::string> names;
    using Vars = std::vector<std::pair<std::string, std::string>>;
    explicit Environment(const Vars& vars) {
        for (const char* n :
             {"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK", "PMI_SIZE", "PMI_RANK", "PMIX_RANK",
              "MV2_COMM_WORLD_SIZE", "MV2_COMM_WORLD_RANK", "MPI_LOCALNRANKS"}) {
            names.push_back(n);
            unsetenv(n);
        }
        for (const auto& [n, v] : vars) setenv(n.c_str(), v.c_str(), 1);
    }
    ~Environment() {
        for (const auto& n : names) unsetenv(n.c_str());
    }
};
} // namespace

TEST_CASE("a process started as one of several MPI ranks is recognised") {
    {
        Environment e(Environment::Vars{});
        CHECK_FALSE(started_as_mpi_rank().has_value());
        CHECK_FALSE(refuse_without_mpi("p").has_value());
    }
    {
        Environment e(
            Environment::Vars{{"OMPI_COMM_WORLD_SIZE", "1"}, {"OMPI_COMM_WORLD_RANK", "0"}});
        CHECK_FALSE(started_as_mpi_rank().has_value()); // mpirun -n 1: runs as one process
    }
    {
        Environment e(
            Environment::Vars{{"OMPI_COMM_WORLD_SIZE", "4"}, {"OMPI_COMM_WORLD_RANK", "0"}});
        CHECK(started_as_mpi_rank() == "OMPI_COMM_WORLD_SIZE=4");
        const auto refusal = refuse_without_mpi("oil_sand_cyclic");
        REQUIRE(refusal.has_value());
        CHECK(refusal->find("built without MPI") != std::string::npos);
    }
    {
        Environment e(Environment::Vars{{"PMI_SIZE", "2"}}); // MPICH, Intel MPI
        CHECK(started_as_mpi_rank() == "PMI_SIZE=2");
    }
    {
        Environment e(Environment::Vars{{"PMIX_RANK", "3"}}); // a PMIx launcher (srun --mpi=pmix)
        CHECK(started_as_mpi_rank() == "PMIX_RANK=3");
    }
    {
        Environment e(Environment::Vars{{"PMI_SIZE", "x"}, {"PMIX_RANK", "0"}});
        CHECK_FALSE(started_as_mpi_rank().has_value());
    }
}
