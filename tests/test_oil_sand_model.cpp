// The composed oil-sand model: consolidation of the quick micrograph sample to the target at
// -30 and 10 degC, the rule each phase pair goes to, save -> load into the test-stage type, and
// the refusal of bad parameters and configs. Inputs are SYNTHETIC (data/README.md).
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "viscodem/io/config.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/cyclic.hpp"
#include "viscodem/oilsand/model.hpp"
#include "viscodem/oilsand/run_config.hpp"

using namespace viscodem;
using namespace viscodem::oilsand;
using doctest::Contains;

namespace {
const std::string data = std::string(VISCODEM_SOURCE_DIR) + "/data/";

RunConfig quick_config(double temperature_C) {
    Config cfg = Config::parse(viscodem::detail::concat("image_png = 'oil_sand_micrograph.png'\n"
                                                        "meta_json = 'oil_sand_micrograph.json'\n"
                                                        "dsr_csv = 'bitumen_dsr.csv'\n"
                                                        "quick = true\n"
                                                        "temperature_C = ",
                                                        temperature_C, "\n"),
                               "quick test config");
    return read_run_config(cfg, data);
}

struct Prepared {
    RunConfig rc;
    OilSandSample sample;
    BitumenCalibration cal;
    ConsolidationResult result;
};

// Consolidated once per temperature and shared by the test cases (each run takes seconds).
const Prepared& prepare(double temperature_C) {
    static std::map<double, Prepared> done;
    auto it = done.find(temperature_C);
    if (it != done.end()) return it->second;
    Prepared p{quick_config(temperature_C), {}, {}, {}};
    p.sample = build_sample(p.rc);
    p.cal = calibrate_bitumen(p.rc.model);
    p.result = consolidate(p.sample, p.rc.model, p.cal, p.rc.consolidation);
    return done.emplace(temperature_C, std::move(p)).first->second;
}

// Converged; every wall within 0.5 % of the target; the Love-Weber average of the contacts
// (measure/stress.hpp) within 2 % of the walls'; the platens' overshoot at most 5 %.
void check_consolidated(const ConsolidationResult& r, double target) {
    CHECK(r.converged);
    for (double w :
         {r.wall_stress.bottom, r.wall_stress.right, r.wall_stress.top, r.wall_stress.left})
        CHECK(std::fabs(w - target) <= 0.005 * target);
    CHECK(std::fabs(r.contact_stress_tensor.mean() - r.wall_stress.mean()) <=
          0.02 * r.wall_stress.mean());
    CHECK(r.max_wall_stress <= 1.05 * target);
}

// Touching pairs (overlap > 0) per rule, counted from the geometry alone with expected_rule:
// pebbles of different bodies, and pebbles against walls.
std::array<std::size_t, rule::count> touching_by_geometry(const Assembly& a) {
    std::array<std::size_t, rule::count> n{};
    for (std::size_t i = 0; i < a.pebble_count(); ++i) {
        for (std::size_t j = i + 1; j < a.pebble_count(); ++j) {
            if (a.pebble_body[i] == a.pebble_body[j]) continue;
            const double d = norm(a.pebble_position[j] - a.pebble_position[i]);
            if (a.pebble_radius[i] + a.pebble_radius[j] - d > 0.0)
                ++n[std::size_t(expected_rule(a.pebble_phase[i], a.pebble_phase[j]))];
        }
        for (const Wall& w : a.walls) {
            const Vec2 x = a.pebble_position[i];
            if (a.pebble_radius[i] - norm(closest_point_on_segment(w.a, w.b, x) - x) > 0.0)
                ++n[rule::wall];
        }
    }
    return n;
}
} // namespace

TEST_CASE("the quick sample consolidates to the target at -30 and 10 degC") {
    for (double T : {-30.0, 10.0}) {
        CAPTURE(T);
        const Prepared& p = prepare(T);
        const ConsolidationResult& r = p.result;
        const double target = p.rc.consolidation.target_stress;
        MESSAGE("T = ", T, " degC: ", r.steps, " steps, ", r.consolidation_time, " s (",
                r.consolidation_time / r.relaxation_time, " relaxation times of ",
                r.relaxation_time, " s, Maxwell time ", r.maxwell_time, " s), creep ",
                r.creep_strain, " over the last of them, dt ", r.time_step,
                " s, uniform mass scaling ", r.mass_scaling_max, ", walls ", r.wall_stress.bottom,
                " ", r.wall_stress.right, " ", r.wall_stress.top, " ", r.wall_stress.left,
                " Pa, contacts ", r.contact_stress_tensor.mean(), " Pa, peak ", r.max_wall_stress,
                " Pa, platen mass ", r.platen_mass, " kg, ", r.wall_seconds, " s wall time");
        // The slower relaxation rate of the Burgers element, not its Maxwell time, sets the
        // length: at a fixed deformation, the force is down to 5 % after 3 of them.
        CHECK(r.relaxation_time > r.maxwell_time);
        CHECK(r.consolidation_time >= p.rc.consolidation.relaxation_times * r.relaxation_time);
        // Stopped creeping: the box strains moved by at most the tolerance over the last tau_R.
        CHECK(r.creep_strain <= p.rc.consolidation.creep_tolerance);
        check_consolidated(r, target);
    }
}

TEST_CASE("at 10 degC a creep limit below the remaining creep makes the consolidation go on") {
    // The quick sample at 10 degC still creeps after the minimum of 3 bitumen relaxation times
    // (5e-4 per relaxation time since the bitumen keeps its area, 2026-12-20; above the default
    // 1e-3 before). Without the creep check the consolidation stops there; with a tolerance of
    // half that creep it goes on until the box strains have come to rest (same time step, same
    // start).
    const Prepared& p = prepare(10.0);
    ConsolidationOptions unchecked = p.rc.consolidation;
    unchecked.creep_tolerance = 0.0;
    const ConsolidationResult r = consolidate(p.sample, p.rc.model, p.cal, unchecked);
    REQUIRE(r.converged);
    REQUIRE(std::isfinite(r.creep_strain));
    REQUIRE(r.creep_strain > 0.0);
    ConsolidationOptions tight = p.rc.consolidation;
    tight.creep_tolerance = 0.5 * r.creep_strain;
    const ConsolidationResult c = consolidate(p.sample, p.rc.model, p.cal, tight);
    MESSAGE("creep over the last relaxation time: ", r.creep_strain, " after ", r.steps,
            " steps unchecked; ", c.creep_strain, " after ", c.steps, " with tolerance ",
            tight.creep_tolerance);
    CHECK(c.converged);
    CHECK(c.time_step == r.time_step);
    CHECK(c.creep_strain <= tight.creep_tolerance);
    CHECK(c.steps > r.steps);
}

TEST_CASE("a sample from the sieve curve: one connected body of clumps, the curve's sizes and "
          "the target fractions; it consolidates at -30 degC") {
    Config cfg = Config::parse("psd_csv = 'athabasca_psd.csv'\n"
                               "dsr_csv = 'bitumen_dsr.csv'\n"
                               "temperature_C = -30\n"
                               "[psd]\ngrains = 40\n",
                               "psd test config");
    const RunConfig rc = read_run_config(cfg, data);
    const OilSandSample s = build_sample(rc);
    const Assembly& a = s.assembly;
    CHECK(s.source == "sieve curve");
    REQUIRE(s.clumps >= 30);
    // Grains take the random outlines (grain_shapes.hpp, aspect 0.55-0.9): elongated, where
    // round grains (shapes = 0), refilled from pixels just the same, are not. Elongation: the
    // widest extent over the minimum width, for the grains the window did not cut.
    const auto mean_elongation = [](const OilSandSample& smp) {
        const Assembly& as = smp.assembly;
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t b = 0; b < smp.clumps; ++b) {
            std::vector<PebbleSpec> peb;
            bool cut = false;
            for (auto k = as.body_first_pebble[b];
                 k < as.body_first_pebble[b] + as.body_pebble_count[b]; ++k) {
                peb.push_back({as.pebble_position[k], as.pebble_radius[k]});
                const Vec2 x = as.pebble_position[k];
                const double r = as.pebble_radius[k] + 1e-6;
                cut = cut || x.x - r < smp.lower.x || x.y - r < smp.lower.y ||
                      x.x + r > smp.upper.x || x.y + r > smp.upper.y;
            }
            if (cut) continue;
            double reach = 0.0;
            for (const auto& p : peb)
                for (const auto& q : peb)
                    reach = std::max(reach, norm(p.center - q.center) + p.radius + q.radius);
            sum += reach / minimum_width(peb);
            ++n;
        }
        REQUIRE(n >= 10);
        return sum / double(n);
    };
    const double shaped = mean_elongation(s);
    Config round_cfg = Config::parse("psd_csv = 'athabasca_psd.csv'\n"
                                     "dsr_csv = 'bitumen_dsr.csv'\n"
                                     "[psd]\ngrains = 40\nshapes = 0\n",
                                     "psd test config, round grains");
    const double round = mean_elongation(build_sample(read_run_config(round_cfg, data)));
    MESSAGE("mean elongation of whole grains: ", shaped, " (outlines), ", round, " (round)");
    CHECK(shaped >= 1.25); // 1 / 0.725, the outlines' mean aspect, less the pixel fill's rounding
    CHECK(round <= 1.1);
    // One connected body: every grain, and all but a stray bitumen disc or two, reach each
    // other through touching pebbles. (A loose lattice of bitumen discs beside the grains once
    // left 440 islands in 2500 bodies: consolidation at -30 degC blew up.)
    std::vector<std::size_t> root(a.body_count());
    for (std::size_t b = 0; b < root.size(); ++b) root[b] = b;
    const auto find = [&](std::size_t x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    for (std::size_t i = 0; i < a.pebble_count(); ++i)
        for (std::size_t j = i + 1; j < a.pebble_count(); ++j)
            if (a.pebble_body[i] != a.pebble_body[j] &&
                norm(a.pebble_position[i] - a.pebble_position[j]) <
                    a.pebble_radius[i] + a.pebble_radius[j])
                root[find(a.pebble_body[i])] = find(a.pebble_body[j]);
    std::size_t apart = 0, grains_apart = 0;
    for (std::size_t b = 0; b < root.size(); ++b)
        if (find(b) != find(0)) {
            ++apart;
            grains_apart += b < s.clumps;
        }
    MESSAGE(apart, " of ", root.size(), " bodies apart from the rest");
    CHECK(grains_apart == 0);
    CHECK(apart <= root.size() / 100); // a stray bitumen disc beside an air pocket
    // The volume fractions of docs/parameters.md. The drawn map: quartz within the 0.005 the
    // packing correction aims at (it refuses beyond 0.01), water and air to the pixel. The
    // particles: quartz mass kept by the pebble fill (match_area), bitumen discs within 1 point as
    // for the shipped micrograph (image.hpp).
    const PsdSampleOptions& o = rc.psd;
    const PhaseFractions& map = s.input_fractions;
    const PhaseFractions& got = s.sample_fractions;
    MESSAGE("PSD sample: ", s.clumps, " grains, ", s.discs, " bitumen discs; map q ", map.quartz,
            " b ", map.bitumen, " w ", map.water, " a ", map.air, "; particles q ", got.quartz,
            " b ", got.bitumen);
    const double px_area = rc.psd.pixel_size * rc.psd.pixel_size;
    const double px_fraction = px_area / ((s.upper.x - s.lower.x) * (s.upper.y - s.lower.y));
    CHECK(std::fabs(map.quartz - o.quartz_fraction) <= 0.005);
    CHECK(std::fabs(map.water - o.water_fraction) <= px_fraction);
    CHECK(std::fabs(map.air - (1.0 - o.quartz_fraction - o.bitumen_fraction - o.water_fraction)) <=
          px_fraction);
    CHECK(s.grains_too_small <= s.clumps / 20); // slivers the window cut off grains
    CHECK(std::fabs(got.quartz - map.quartz) <= 0.01);
    CHECK(std::fabs(got.bitumen - map.bitumen) <= 0.01);
    CHECK(s.water_pebbles > 0);
    CHECK(s.candidate_bridges > 0);

    const BitumenCalibration cal = calibrate_bitumen(rc.model);
    const ConsolidationResult r = consolidate(s, rc.model, cal, rc.consolidation);
    const double target = rc.consolidation.target_stress;
    MESSAGE("PSD sample at -30 degC: ", r.steps, " steps, walls ", r.wall_stress.bottom, " ",
            r.wall_stress.right, " ", r.wall_stress.top, " ", r.wall_stress.left, " Pa, contacts ",
            r.contact_stress_tensor.mean(), " Pa, peak ", r.max_wall_stress, " Pa, ",
            r.wall_seconds, " s");
    // The contacts' Love-Weber stress was 3-11 % off the walls' while grains rattled against
    // the walls (before the sample was cut from inside its packing).
    check_consolidated(r, target);
}

TEST_CASE("every rule the quick sample produces has contacts, as its geometry says") {
    // Quartz-quartz (dry) contacts need two quartz pebbles of different grains touching: in the
    // SYNTHETIC micrograph every grain is coated by bitumen or water, and the quick crop has none
    // as built (overlaps between grains are also removed by clean_overlaps); consolidation may
    // squeeze a few together. Water-quartz pairs need a wet and a dry grain pressed together:
    // since the bitumen keeps its volume (2026-12-19) it keeps them apart at -30 degC (none
    // there; some at 10 degC, where the films drain). So: the engine's touching contacts per
    // rule equal an independent count from the geometry, and every rule but quartz-quartz and
    // water-quartz has some.
    for (double T : {-30.0, 10.0}) {
        CAPTURE(T);
        const ConsolidationResult& r = prepare(T).result;
        const auto geometric = touching_by_geometry(r.state.assembly);
        for (std::size_t k = 0; k < rule::count; ++k) {
            const std::string rule_name = rule::names[k];
            CAPTURE(rule_name);
            CHECK(r.contacts_by_rule[k] == geometric[k]);
            if (k != rule::quartz_quartz && k != rule::water_quartz)
                CHECK(r.contacts_by_rule[k] > 0);
        }
        MESSAGE("T = ", T,
                " degC: touching quartz-quartz and water-quartz pairs after "
                "consolidation: ",
                r.contacts_by_rule[rule::quartz_quartz], ", ",
                r.contacts_by_rule[rule::water_quartz]);
    }
}

TEST_CASE("each phase pair goes to the rule the model says") {
    static_assert(OilSandLaws::rule_for(phase::quartz, phase::quartz) == 0);
    for (PhaseId a : {phase::quartz, phase::bitumen, phase::water, phase::wall})
        for (PhaseId b : {phase::quartz, phase::bitumen, phase::water, phase::wall}) {
            if (a == phase::wall && b == phase::wall) continue;
            CHECK(OilSandLaws::rule_for(a, b) == expected_rule(a, b));
        }
    // In a built simulation: every listed pair's phases give its rule, and no bitumen disc is wet.
    const RunConfig rc = quick_config(10.0);
    OilSandSample s = build_sample(rc);
    for (std::size_t p = 0; p < s.assembly.pebble_count(); ++p)
        if (s.assembly.pebble_phase[p] == phase::water) CHECK(s.assembly.pebble_body[p] < s.clumps);
    CHECK(s.water_pebbles > 0);
    const BitumenCalibration cal = calibrate_bitumen(rc.model);
    s.assembly.add_box_walls(s.lower, s.upper);
    const Simulation<OilSandLaws> sim(
        s.assembly, law_parameters(rc.model, cal, 1e-15),
        {.time_step = 1e-300, .max_initial_overlap = 0.2, .log = nullptr});
    std::array<std::size_t, rule::count> seen{};
    sim.for_each_contact([&](const ContactView& c) {
        const auto& a = sim.assembly();
        const PhaseId pj = c.is_wall ? a.walls[c.j].phase : a.pebble_phase[c.j];
        CHECK(int(c.rule) == expected_rule(a.pebble_phase[c.i], pj));
        ++seen[c.rule];
    });
    // As built, no two quartz pebbles of different grains touch in the quick crop (see the next
    // test case): quartz-quartz is the one rule without contacts.
    for (std::size_t k = 0; k < rule::count; ++k) {
        CAPTURE(rule::names[k]);
        if (k == rule::quartz_quartz)
            CHECK(seen[k] == 0);
        else
            CHECK(seen[k] > 0);
    }
}

TEST_CASE("save -> load into the test-stage simulation keeps the state bit for bit") {
    const Prepared& p = prepare(10.0);
    const std::string file =
        (std::filesystem::temp_directory_path() / "viscodem_oil_sand_sample.vds").string();
    save_sample(p.result.state, file);
    const SampleData s = load_sample(file);
    TestStageSim next(s.assembly, p.result.laws, s.settings, {},
                      Haversine({.seating_stress = 1e5,
                                 .amplitude = 1e4,
                                 .frequency = 10.0,
                                 .start_time = s.time,
                                 .max_velocity = 0.05}));
    restore(next, s);
    const SampleData back = capture(next);
    const SampleData& orig = p.result.state;
    REQUIRE(back.assembly.body_count() == orig.assembly.body_count());
    CHECK(std::memcmp(back.assembly.body_position.data(), orig.assembly.body_position.data(),
                      sizeof(Vec2) * orig.assembly.body_count()) == 0);
    CHECK(std::memcmp(back.assembly.body_mass.data(), orig.assembly.body_mass.data(),
                      sizeof(double) * orig.assembly.body_count()) == 0);
    CHECK(back.assembly.pebble_phase == orig.assembly.pebble_phase);
    REQUIRE(back.rules.size() == orig.rules.size());
    for (std::size_t k = 0; k < orig.rules.size(); ++k) {
        CAPTURE(rule::names[k]);
        CHECK(back.rules[k].i == orig.rules[k].i);
        CHECK(back.rules[k].j == orig.rules[k].j);
        CHECK(back.rules[k].pair_state == orig.rules[k].pair_state);
        CHECK(back.rules[k].wall_state == orig.rules[k].wall_state);
    }
    CHECK(next.time_step() == p.result.test_time_step);
    CHECK_NOTHROW(next.run(10));
    std::filesystem::remove(file);
}

TEST_CASE("bad parameters and configs are refused with named errors") {
    OilSandParameters p;
    p.dsr_csv = data + "bitumen_dsr.csv";
    p.quartz_normal_stiffness = -1.0;
    CHECK_THROWS_WITH_AS(p.validate(), Contains("quartz normal_stiffness"), input_error);
    p.quartz_normal_stiffness = 4e9;
    p.temperature_C = 120.0;
    CHECK_THROWS_WITH_AS(calibrate_bitumen(p), Contains("outside the range"), input_error);
    p.temperature_C = -45.0;
    CHECK_THROWS_WITH_AS(calibrate_bitumen(p), Contains("temperature_C = -45"), input_error);

    const auto read = [](const std::string& text) {
        Config cfg = Config::parse(text, "bad.toml");
        return read_run_config(cfg, data);
    };
    CHECK_THROWS_WITH_AS(read("image_png = 'a.png'\npsd_csv = 'b.csv'\ndsr_csv = 'd.csv'\n"),
                         Contains("exactly one of 'psd_csv' and 'image_png' (got both)"),
                         input_error);
    CHECK_THROWS_WITH_AS(read("dsr_csv = 'd.csv'\n"), Contains("(got neither)"), input_error);
    CHECK_THROWS_WITH_AS(
        read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\nradius = 3\n"),
        Contains("unknown key 'radius'"), input_error);
    CHECK_THROWS_WITH_AS(read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\n"
                              "[quartz]\nnormal_stiffness_N_per_m = -4e9\n"),
                         Contains("bad.toml: quartz.normal_stiffness_N_per_m must be in [0, "
                                  "1e+16], got -4000000000"),
                         input_error);
    // Every number names its key; counts are checked before they are narrowed to unsigned.
    const auto table = [&](const std::string& keys) {
        return read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\n" + keys);
    };
    CHECK_THROWS_WITH_AS(table("[consolidation]\nhold_steps = -1\n"),
                         Contains("consolidation.hold_steps must be in [0, 100000000], got -1"),
                         input_error);
    CHECK_THROWS_WITH_AS(table("[consolidation]\ncreep_tolerance = -1e-3\n"),
                         Contains("consolidation.creep_tolerance must be in [0, 1], got -0.001"),
                         input_error);
    CHECK_THROWS_WITH_AS(table("[consolidation]\nmax_steps = 0\n"),
                         Contains("consolidation.max_steps must be in [1, "), input_error);
    CHECK_THROWS_WITH_AS(table("[consolidation]\nhistory_every = -3\n"),
                         Contains("consolidation.history_every must be in [1, "), input_error);
    CHECK_THROWS_WITH_AS(table("[consolidation]\nplaten_max_velocity_m_per_s = -1\n"),
                         Contains("consolidation.platen_max_velocity_m_per_s must be in [0, "),
                         input_error);
    CHECK(table("[consolidation]\nplaten_max_velocity_m_per_s = 0.2\n")
              .consolidation.platen_max_velocity == 0.2);
    CHECK_THROWS_WITH_AS(table("[consolidation]\ncontrol = 'walls'\n"),
                         Contains("consolidation.control: consolidation control must be"),
                         input_error);
    CHECK_THROWS_WITH_AS(table("[quartz]\nfriction = -1\n"),
                         Contains("quartz.friction must be in [0, 10], got -1"), input_error);
    CHECK_THROWS_WITH_AS(table("[bitumen]\ndensity_kg_per_m3 = 0\n"),
                         Contains("bitumen.density_kg_per_m3 must be > 0, got 0"), input_error);
    CHECK_THROWS_WITH_AS(table("[bitumen]\nshift = 'foo'\n"),
                         Contains("bitumen.shift: shift must be \"best\""), input_error);
    CHECK_THROWS_WITH_AS(table("[bitumen]\nwindow_lo_rad_s = 200\nwindow_hi_rad_s = 100\n"),
                         Contains("bitumen.window_lo_rad_s = 200 must be below "
                                  "bitumen.window_hi_rad_s = 100"),
                         input_error);
    CHECK_THROWS_WITH_AS(table("[water]\ncontact_angle_deg = nan\n"),
                         Contains("water.contact_angle_deg must be in [0, 90], got nan"),
                         input_error);
    CHECK_THROWS_WITH_AS(table("pixel_size_m = -1\n"),
                         Contains("pixel_size_m must be in [0, 1], got -1"), input_error);
    const auto image = [&](const std::string& keys) {
        return read("image_png = 'oil_sand_micrograph.png'\ndsr_csv = 'bitumen_dsr.csv'\n"
                    "pixel_size_m = 1e-5\n" +
                    keys);
    };
    CHECK_THROWS_WITH_AS(image("[micrograph]\ncrop_x_px = -5\n"),
                         Contains("micrograph.crop_x_px must be in [0, 1000000], got -5"),
                         input_error);
    CHECK_THROWS_WITH_AS(image("quick = true\n[micrograph]\ncrop_x_px = 5\n"),
                         Contains("quick = true and the micrograph.crop_*_px keys both choose"),
                         input_error);
    CHECK_THROWS_WITH_AS(
        image("[micrograph]\nquartz_min_radius_px = 9\nquartz_max_radius_px = 8\n"),
        Contains("micrograph.quartz_min_radius_px = 9 exceeds "
                 "micrograph.quartz_max_radius_px = 8"),
        input_error);
    CHECK_THROWS_WITH_AS(image("[micrograph]\nwater_mass_fraction = 0.7\n"),
                         Contains("micrograph.water_mass_fraction must be in [0, 0.49], got 0.7"),
                         input_error);
    CHECK_THROWS_WITH_AS(image("[micrograph]\nwater_mass_fraction = 0.02\nwater_film_px = 0\n"),
                         Contains("micrograph.water_film_px must be in [1, 100], got 0"),
                         input_error);
    CHECK_THROWS_WITH_AS(
        read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\n"
             "[micrograph]\nwater_mass_fraction = 0.02\n"),
        Contains("micrograph.water_mass_fraction = 0.02 applies to image_png only"), input_error);
    CHECK_THROWS_WITH_AS(image("[micrograph]\nwater_film_px = 3\n"),
                         Contains("micrograph.water_film_px is used only with "
                                  "micrograph.water_mass_fraction > 0"),
                         input_error);
    CHECK_THROWS_WITH_AS(image("[micrograph]\nwater_mass_fraction = 0.02\nwater_film_seed = -1\n"),
                         Contains("micrograph.water_film_seed must be in [0, "), input_error);
    const auto psd = [&](const std::string& keys) {
        return read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\n[psd]\n" + keys);
    };
    CHECK_THROWS_WITH_AS(psd("shapes = -2\n"), Contains("psd.shapes must be in [0, 1000], got -2"),
                         input_error);
    CHECK_THROWS_WITH_AS(psd("grains = -5\n"), Contains("psd.grains must be in [4, 40000], got -5"),
                         input_error);
    CHECK_THROWS_WITH_AS(psd("grain_aspect_min = 0.95\n"),
                         Contains("psd.grain_aspect_min = 0.95 exceeds psd.grain_aspect_max = 0.9"),
                         input_error);
    CHECK_THROWS_WITH_AS(psd("grain_roughness = 0.3\n"),
                         Contains("psd.grain_roughness must be in [0, 0.15], got 0.3"),
                         input_error);
    CHECK_THROWS_WITH_AS(psd("grain_max_pebbles = 1\n"),
                         Contains("psd.grain_max_pebbles must be in [2, 64], got 1"), input_error);
    CHECK_THROWS_WITH_AS(psd("pixel_size_m = 0\n"), Contains("psd.pixel_size_m must be in"),
                         input_error);
    CHECK_THROWS_WITH_AS(psd("water_film_px = 0.5\n"),
                         Contains("psd.water_film_px must be in [1, 100], got 0.5"), input_error);
    CHECK_THROWS_WITH_AS(psd("aspect = 0\n"), Contains("psd.aspect must be in"), input_error);
    // Accepted by the config, refused by the sample: grains under 5 px get no pebbles.
    CHECK_THROWS_WITH_AS(build_sample(psd("pixel_size_m = 2e-5\n")),
                         Contains("psd pixel_size_m = 2e-05 leaves the smallest grains (7.5e-05 "
                                  "m) under 2 quartz_min_radius_px = 5 px"),
                         input_error);
    CHECK_THROWS_WITH_AS(
        read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\nquick = true\n"),
        Contains("apply to image_png only"), input_error);
    CHECK_THROWS_WITH_AS(read("psd_csv = 'athabasca_psd.csv'\ndsr_csv = 'bitumen_dsr.csv'\n"
                              "[micrograph]\ncrop_width_px = 100\n"),
                         Contains("micrograph.crop_*_px keys apply to image_png only"),
                         input_error);
}

// Issue 7's quasi-static criterion on the oil-sand sample itself (the lattice test in
// test_oil_sand_cyclic.cpp has no grains to rearrange): the quick sample at -30 degC, 10 Hz,
// the study's quasi_static_ratio 15, once with the automatic scaled mass and once with half of
// it. |E*| and phi_lsq within 2 %.
TEST_CASE("halving the mass scaling on the quick oil-sand sample changes |E*| and phi by <= 2 %") {
    const Prepared& p = prepare(-30.0);
    const auto run = [&](double multiplier) {
        return run_cyclic_case(p.result.state, p.result.laws,
                               {.frequency = 10.0,
                                .cycles = 4,
                                .skip_cycles = 2,
                                .samples_per_cycle = 100,
                                .quasi_static_ratio = 15.0,
                                .mass_scaling = multiplier});
    };
    const CyclicCase automatic = run(0.0), half = run(0.5);
    MESSAGE("|E*| lsq ", automatic.summary.lsq.modulus, " -> ", half.summary.lsq.modulus,
            " Pa, phi lsq ", automatic.summary.lsq.phase_deg, " -> ", half.summary.lsq.phase_deg,
            " deg, mass scaling ", automatic.mass_scaling, " -> ", half.mass_scaling);
    CHECK(half.mass_scaling == doctest::Approx(0.5 * automatic.mass_scaling).epsilon(0.01));
    CHECK(half.summary.lsq.modulus == doctest::Approx(automatic.summary.lsq.modulus).epsilon(0.02));
    CHECK(half.summary.lsq.phase_deg ==
          doctest::Approx(automatic.summary.lsq.phase_deg).epsilon(0.02));
    CHECK(half.summary.peak_modulus_detrended.mean ==
          doctest::Approx(automatic.summary.peak_modulus_detrended.mean).epsilon(0.02));
}
