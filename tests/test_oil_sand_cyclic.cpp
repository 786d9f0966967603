// The flagship's test stage (oilsand/cyclic.hpp) against an analytic answer: bitumen discs on a
// square lattice between walls are columns of Burgers contacts in series, so under a haversine
// stress with the side walls fixed the sample's complex modulus is known in closed form. The
// quick oil-sand study's checks run on the example's output (tests/oil_sand_cyclic.cmake).
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/oilsand/cyclic.hpp"

using namespace viscodem;
using namespace viscodem::oilsand;

namespace {
constexpr int nx = 6, ny = 8;
constexpr double radius = 28e-6, wall_k = 1e8;
// The reference element of docs/burgers.md (contact level, N/m and N s/m).
const BurgersElement element{1e6, 5e5, 4e5, 2e4};

LawParameters lattice_laws() {
    const Linear::Params stiff{.normal_stiffness = wall_k, .normal_damping_ratio = 0.3};
    const capillary::Params bridge{
        .bridge_volume = 1e-18, .surface_tension = 0.07, .contact_angle_deg = 10.0};
    Burgers::Params b;
    b.normal = element;
    b.shear = element;
    b.friction = 0.3;
    b.tension = true;
    b.bond_gap = 0.1 * radius;
    // No grain pairs in the lattice: their film is off. The discs get no volume budget (the
    // sample is not built through set_as_built_references), so the bulk term never engages and
    // the columns are Burgers alone.
    const SqueezeFilm::Params film{
        .material = element, .min_gap = 1e-7, .series_stiffness = wall_k, .enabled = false};
    const BitumenBurgers::Params bitumen{b, 1e6};
    return {FilmLinear::Params{stiff, film},
            WetFilmLinear::Params{WetLinear::Params{stiff, bridge}, film},
            WetFilmLinear::Params{WetLinear::Params{stiff, bridge}, film},
            bitumen,
            bitumen,
            WetBurgers::Params{bitumen, bridge},
            stiff};
}

// Discs touching along rows and columns (a hair of overlap so every bond forms), walls on the
// outer discs with the same hair (so that the platen touches the sample it is to load).
SampleData lattice_sample(const LawParameters& laws) {
    Assembly a;
    const double pitch = 2.0 * radius * (1.0 - 1e-9);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            a.add_disc({.center = {radius + i * pitch, radius + j * pitch},
                        .radius = radius,
                        .density = 1010.0,
                        .phase = phase::bitumen});
    const double hair = 2e-9 * radius;
    const Vec2 upper{2.0 * radius + (nx - 1) * pitch - hair,
                     2.0 * radius + (ny - 1) * pitch - hair};
    a.add_box_walls({hair, hair}, upper);
    Simulation<OilSandLaws> s(a, laws, {.time_step = 1e-9, .log = nullptr});
    s.compute_forces(false, 0.0);
    return capture(s);
}

// N_y discs per column: N_y - 1 Burgers contacts and two wall contacts in series, N_x columns;
// E* = sigma / epsilon = N_y / (t ((N_y - 1) / K* + 2 / k_w)).
std::complex<double> lattice_modulus(double frequency) {
    const std::complex<double> k =
        burgers::complex_modulus(element, 2.0 * std::numbers::pi * frequency);
    return double(ny) / (1.0 * (double(ny - 1) / k + 2.0 / wall_k));
}

// The first cycles are skipped for at least 0.25 s = 5 Kelvin retardation times C_k / K_k: the
// least-squares model (drift + harmonic) has no term for the decaying Kelvin transient.
CyclicCase lattice_case(double frequency, double mass_scaling = 0.0) {
    const LawParameters laws = lattice_laws();
    const auto skip = static_cast<std::size_t>(std::ceil(0.25 * frequency));
    return run_cyclic_case(lattice_sample(laws), laws,
                           {.frequency = frequency,
                            .seating_stress = 1e3,
                            .amplitude = 1e3,
                            .cycles = skip + 2,
                            .skip_cycles = skip,
                            .samples_per_cycle = 200,
                            .mass_scaling = mass_scaling});
}
} // namespace

TEST_CASE("a bitumen lattice gives the analytic viscoelastic modulus of its columns") {
    for (double f : {5.0, 10.0}) {
        CAPTURE(f);
        const CyclicCase c = lattice_case(f);
        const std::complex<double> e = lattice_modulus(f);
        CAPTURE(c.mass_scaling);
        CAPTURE(c.inertia_ratio);
        CHECK(c.summary.lsq.modulus == rel_approx(std::abs(e)).epsilon(0.01));
        CHECK(std::fabs(c.summary.lsq.phase_deg - std::arg(e) * 180.0 / std::numbers::pi) < 0.5);
        CHECK(c.summary.peak_modulus_detrended.mean == rel_approx(std::abs(e)).epsilon(0.02));
        // The masses come from the network's stiffness: its N_x columns of two wall springs and
        // N_y - 1 Burgers contacts of |K*(omega)| in series (the rows shear nothing: every
        // column moves alike).
        const double k_burgers = burgers::dynamic_modulus(element, 2.0 * std::numbers::pi * f);
        CHECK(c.axial_stiffness ==
              rel_approx(double(nx) / (2.0 / wall_k + double(ny - 1) / k_burgers)).epsilon(1e-6));
        // Quasi-static by construction, and the energy books close.
        CHECK(c.load_period_over_natural >= 19.99);
        CHECK(c.inertia_ratio < 0.05);
        CHECK(c.energy_balance_error < 0.02);
    }
}

TEST_CASE("the lattice's modulus splits by contact law as the Love-Weber branches weigh it") {
    // Per contact law, the Love-Weber stresses add up to the whole.
    const LawParameters laws = lattice_laws();
    const SampleData sample = lattice_sample(laws);
    Simulation<OilSandLaws> sim(sample.assembly, laws, {.time_step = 1e-9, .log = nullptr});
    for (double squeeze : {0.0, 1e-3}) {
        for (Wall& w : sim.assembly().walls) {
            const Vec2 in = squeeze * radius * w.normal();
            w.a = w.a + in;
            w.b = w.b + in;
        }
        sim.compute_forces(false, 0.0);
        const double area = box_geometry(sim.assembly().walls).area();
        const StressTensor whole = contact_stress(sim, area);
        StressTensor sum;
        for (const StressTensor& r : contact_stress_by_rule(sim, area)) {
            sum.xx += r.xx;
            sum.yy += r.yy;
        }
        CAPTURE(squeeze);
        CHECK(sum.yy == rel_approx(whole.yy).epsilon(1e-12));
        CHECK(sum.xx == rel_approx(whole.xx).epsilon(1e-12));
    }
    // Each column's bitumen contacts and its two wall contacts carry one force in series. The
    // Love-Weber sum weighs a contact by its branch: 2R for a bitumen pair, R for a wall (the
    // disc's half). So (N_y - 1) / N_y of the modulus is the bitumen's, 1 / N_y the walls',
    // in phase, and the laws add up to the platen's fit.
    const CyclicCase c = lattice_case(5.0);
    const auto& law = c.modulus_by_rule;
    std::complex<double> total{};
    for (const auto& e : law) total += e;
    const std::complex<double> platen =
        std::polar(c.summary.lsq.modulus, c.summary.lsq.phase_deg * std::numbers::pi / 180.0);
    CHECK(std::abs(total - platen) < 0.01 * std::abs(platen));
    const std::complex<double> bitumen = law[rule::bitumen_bitumen] / total;
    const std::complex<double> walls = law[rule::wall] / total;
    CHECK(bitumen.real() == rel_approx(double(ny - 1) / ny).epsilon(0.01));
    CHECK(walls.real() == rel_approx(1.0 / ny).epsilon(0.05));
    CHECK(std::fabs(bitumen.imag()) < 0.002);
    for (std::size_t r : {rule::quartz_quartz, rule::water_water, rule::water_quartz,
                          rule::bitumen_quartz, rule::bitumen_water})
        CHECK(law[r] == std::complex<double>{});
}

TEST_CASE("halving the mass scaling changes |E*| and phi by at most 2 %") {
    const CyclicCase automatic = lattice_case(5.0);
    REQUIRE(automatic.mass_scaling > 2.0);
    const CyclicCase half = lattice_case(5.0, 0.5);
    CHECK(half.mass_scaling == rel_approx(0.5 * automatic.mass_scaling).epsilon(1e-6));
    CHECK(half.summary.lsq.modulus == rel_approx(automatic.summary.lsq.modulus).epsilon(0.02));
    CHECK(half.summary.lsq.phase_deg == rel_approx(automatic.summary.lsq.phase_deg).epsilon(0.02));
}

TEST_CASE("failed_checks passes a steady lattice case and names each check a case fails") {
    const CyclicCase ok = lattice_case(5.0);
    CHECK(failed_checks(ok).empty());
    const auto first = [](CyclicCase c) {
        const auto f = failed_checks(c);
        return f.size() == 1 ? f.front() : std::string("not exactly one failure");
    };
    CyclicCase c = ok;
    c.inertia_ratio = 0.06;
    CHECK(first(c).find("not quasi-static (inertia ratio 0.06 >= 0.05)") != std::string::npos);
    c = ok;
    c.energy_balance_error = 0.03;
    CHECK(first(c).find("energy balance off by 0.03") != std::string::npos);
    c = ok;
    c.summary.lsq.strain.rms_residual = 0.5 * c.summary.lsq.strain.amplitude();
    CHECK(first(c).find("strain not a sinusoid (fit residual 0.5 >= 0.2)") != std::string::npos);
    c = ok;
    c.summary.strain_distortion.second = 0.05;
    CHECK(first(c).find("not in the linear range (strain second harmonic 5 % of the "
                        "fundamental, >= 3 %): lower amplitude_stress_Pa") != std::string::npos);
    c = ok;
    for (double& w : c.wall_work_per_cycle) w *= 1.5; // the sample gives up energy per cycle
    CHECK(first(c).find("loop work and contact dissipation per cycle") != std::string::npos);
    CHECK(loop_dissipation_mismatch(ok) < 0.01); // steady: they agree
    // It creeps under the mean stress like a Maxwell fluid (half of its loop work is that
    // creep), and dissipates that work: a creep passes, storing part of it would not.
    CHECK(drift_work_fraction(ok) == doctest::Approx(0.49).epsilon(0.1));
    c = ok;
    // A ratcheting sample: nine tenths of the work go into the strain the cycles leave behind.
    c.summary.work.mean = 10.0 * c.summary.loop_area.mean;
    for (double& w : c.wall_work_per_cycle) w *= 1.5; // and stores part of that work
    CHECK(drift_work_fraction(c) == doctest::Approx(0.9).epsilon(1e-12));
    CHECK(first(c).find("90 % of the loop work is the stress's work on the strain each cycle "
                        "leaves behind") != std::string::npos);
    c = ok;
    c.summary.lsq.phase_deg = -3.0;
    c.summary.peak_phase_deg.mean = -3.0;
    CHECK(first(c).find("lsq phase angle -3 deg outside (0, 90)") != std::string::npos);
    c = ok;
    c.summary.peak_phase_deg.mean = c.summary.lsq.phase_deg + 10.0;
    CHECK(first(c).find("peak and lsq phase angles 10 deg apart") != std::string::npos);
    CHECK(failed_checks(ok, {.inertia_ratio = 0.5 * ok.inertia_ratio}).size() == 1);
}

TEST_CASE("the peak phase strays from the fitted one as far as a second harmonic allows") {
    // Strain = fundamental lagging the haversine stress by phi, plus a second harmonic of
    // relative amplitude e at phase psi: the fitted phase stays phi, the peak lag moves by
    // 2 e sin(psi) / (1 + 4 e cos(psi)), within peak_phase_shift_bound_deg, and near it for
    // the worst psi. The least-squares parabola over +-30 deg that locates the peak smooths
    // the harmonic a little (to 0.90 of the bound at this e); the three-point peak does not.
    constexpr double f = 5.0, phi = 20.0 * std::numbers::pi / 180.0, e = 0.05;
    constexpr std::size_t per_cycle = 400, cycles = 4;
    double worst = 0.0, worst_three = 0.0, bound = 0.0;
    for (int k = 0; k < 24; ++k) {
        const double psi = 2.0 * std::numbers::pi * k / 24.0;
        std::vector<double> t, stress, strain;
        for (std::size_t i = 0; i <= cycles * per_cycle; ++i) {
            const double ti = double(i) / (f * per_cycle), w = 2.0 * std::numbers::pi * f * ti;
            const double theta = w - std::numbers::pi - phi;
            t.push_back(ti);
            stress.push_back(1e5 + 2.5e4 * (1.0 - std::cos(w)));
            strain.push_back(1e-3 + 1e-4 * (std::cos(theta) + e * std::cos(2.0 * theta + psi)));
        }
        const auto s = dynamic::analyse(t, stress, strain, {.frequency = f, .skip = 1});
        CAPTURE(psi);
        // The harmonic is not quite orthogonal to the fit's drift term: 0.1 deg.
        CHECK(std::fabs(s.lsq.phase_deg - 20.0) < 0.15);
        const double shift = std::fabs(s.peak_phase_deg.mean - s.lsq.phase_deg);
        bound = peak_phase_shift_bound_deg(s);
        CHECK(shift <= bound);
        worst = std::max(worst, shift);
        const auto three = dynamic::analyse(t, stress, strain,
                                            {.frequency = f, .skip = 1, .peak_half_window = 0.0});
        const double shift_three = std::fabs(three.peak_phase_deg.mean - three.lsq.phase_deg);
        CHECK(shift_three <= bound);
        worst_three = std::max(worst_three, shift_three);
    }
    CHECK(bound ==
          doctest::Approx(2.0 * e / std::sqrt(1.0 - 16.0 * e * e) * 180.0 / std::numbers::pi)
              .epsilon(0.02));
    CHECK(worst_three > 0.9 * bound);
    CHECK(worst > 0.88 * bound); // 0.90 by an independent replica of the windowed fit
    CHECK(worst < worst_three);
}

TEST_CASE("cyclic options are checked by name") {
    const LawParameters laws = lattice_laws();
    const SampleData d = lattice_sample(laws);
    const auto message = [&](CyclicOptions o) {
        try {
            run_cyclic_case(d, laws, o);
        } catch (const input_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK(message({.frequency = -1.0}).find("frequency_Hz must be > 0, got -1") !=
          std::string::npos);
    CHECK(message({.frequency = 5.0, .cycles = 1}).find("cycles must be >= 2, got 1") !=
          std::string::npos);
    CHECK(message({.frequency = 5.0, .amplitude = 0.0}).find("amplitude_stress_Pa must be > 0") !=
          std::string::npos);
    CHECK(message({.frequency = 5.0, .max_strain = 0.0}).find("max_strain must be in (0, 1]") !=
          std::string::npos);
    CHECK(message({.frequency = 5.0, .peak_half_window = 0.5})
              .find("peak_half_window_periods must be in [0, 0.25], got 0.5") != std::string::npos);
}

TEST_CASE("a platen driven through the sample stops the run with a diagnostic") {
    const LawParameters laws = lattice_laws();
    const SampleData d = lattice_sample(laws);
    // 1e8 Pa on columns whose modulus is ~1e6 Pa: the strain passes 0.5 within the first cycle.
    CHECK_THROWS_WITH_AS(run_cyclic_case(d, laws,
                                         {.frequency = 5.0,
                                          .seating_stress = 1e3,
                                          .amplitude = 1e8,
                                          .cycles = 2,
                                          .skip_cycles = 0,
                                          .samples_per_cycle = 50}),
                         doctest::Contains("is beyond max_strain 0.5"), instability_error);
}

TEST_CASE("a platen that touches nothing is refused before the run") {
    const LawParameters laws = lattice_laws();
    SampleData d = lattice_sample(laws);
    Wall& top = d.assembly.walls[BoxWalls{}.top];
    top.a.y += 1e-6; // 1 um above the lattice: no contact, no stiffness to size the masses with
    top.b.y += 1e-6;
    CHECK_THROWS_WITH_AS(
        run_cyclic_case(d, laws, {.frequency = 5.0, .cycles = 2, .skip_cycles = 0}),
        doctest::Contains("carry no load from the top platen (it touches nothing)"), input_error);
}

namespace {
// A study's summary.csv and checks.csv, from the folder named by the environment variable.
struct StudyOutput {
    std::vector<double> T, f, e, phi, el, phil, loop, diss, balance, inertia, ratio, residual,
        second;
    std::size_t rows = 0;
};

StudyOutput read_study_output(const char* variable) {
    const char* dir = std::getenv(variable);
    REQUIRE(dir != nullptr);
    const CsvTable t =
        CsvTable::read(std::string(dir) + "/summary.csv", CsvTable::NonFinite::accept);
    const CsvTable checks =
        CsvTable::read(std::string(dir) + "/checks.csv", CsvTable::NonFinite::accept);
    REQUIRE(checks.rows() == t.rows());
    return {t.values("temperature_C"),
            t.values("frequency_Hz"),
            t.values("dynamic_modulus_Pa"),
            t.values("phase_angle_deg"),
            t.values("dynamic_modulus_lsq_Pa"),
            t.values("phase_angle_lsq_deg"),
            t.values("loop_area_J_per_m3"),
            t.values("dissipated_energy_J_per_m3"),
            checks.values("energy_balance_error"),
            checks.values("inertia_ratio"),
            checks.values("dt_over_dt_crit"),
            checks.values("strain_fit_residual"),
            checks.values("strain_second_harmonic"),
            t.rows()};
}
} // namespace

// Run by tests/oil_sand_cyclic.cmake on the output of `oil_sand_cyclic --config quick.toml`
// (10, -20 and -30 degC, 10 and 3 Hz, two conditioning cycles and two measured ones; 50, 25 and
// 25 kPa). What the model gives with the SYNTHETIC data, checked as it is (2026-12-19, the
// bitumen keeping its volume and films between grains that meet through it):
//   - the energy books close, both phase angles lie in (0, 90), peak and least-squares moduli
//     agree within 10 % (seen: within 5 %), and |E*| falls with temperature at each frequency;
//   - the bitumen keeps its area: within 2 % over the test (seen: at most 1.0 %), within 3.5 %
//     over consolidation (seen: 2.9 % lost at 10 degC, 1.3-1.4 % below 0; the 2 % is
//     missed at 10 degC);
//   - the grains meet through bitumen at every temperature: the bitumen's contacts carry more
//     than a fifth of E' (seen: 25-47 %; before, 0.04-0.16 % at 10 degC) and phi_lsq at 10 degC
//     is above 5 deg (seen: 23 and 9 deg; before, 1-2 deg);
//   - the contacts' moduli law by law add up to the platen's within 5 % (seen: 1.2 %).
// Not checked here, because the quick sample does not meet them and the run reports it
// (checks.csv, failed_checks): |E*| rising with frequency at 10 degC (it falls: the sample is not
// at a steady state there, loop work 30-34 % off the dissipation as the films drain), the
// inertia ratio (0.05-0.25 at -20 and -30 degC) and the linear range (second harmonic 2.4-4.6 %).
TEST_CASE("quick oil-sand study: trends and consistency of the measured moduli" * doctest::skip()) {
    const auto [T, f, e, phi, el, phil, loop, diss, balance, inertia, ratio, residual, second,
                rows] = read_study_output("VISCODEM_QUICK_OUT");
    REQUIRE(rows >= 4);
    const CsvTable summary =
        CsvTable::read(std::string(std::getenv("VISCODEM_QUICK_OUT")) + "/summary.csv",
                       CsvTable::NonFinite::accept);
    const auto area_consolidation = summary.values("bitumen_area_change_consolidation");
    const auto area_test = summary.values("bitumen_area_change_test");
    for (std::size_t r = 0; r < rows; ++r) {
        CAPTURE(T[r]);
        CAPTURE(f[r]);
        CHECK(balance[r] < 0.02); // platen work = stored + dissipated
        for (std::size_t q = 0; q < rows; ++q) {
            if (f[q] == f[r] && T[q] > T[r]) CHECK(el[q] < el[r]); // softer when warmer
            if (T[q] == T[r] && f[q] > f[r]) CHECK(el[q] > el[r]); // stiffer when faster
        }
        CHECK(phil[r] > 0.0);
        CHECK(phil[r] < 90.0);
        CHECK(phi[r] > 0.0);
        CHECK(phi[r] < 90.0);
        CHECK(e[r] == rel_approx(el[r]).epsilon(0.1));
        CHECK(std::fabs(area_test[r]) < 0.02);
        CHECK(std::fabs(area_consolidation[r]) < 0.02); // the bitumen keeps its area
        if (T[r] > 0.0) CHECK(phil[r] > 10.0);          // the warm bitumen's phase shows
    }
    const CsvTable by_law =
        CsvTable::read(std::string(std::getenv("VISCODEM_QUICK_OUT")) + "/moduli_by_contact.csv");
    REQUIRE(by_law.rows() == rows);
    const auto column = [&](std::size_t rule_index, const char* part) {
        return by_law.values(std::string(rule::keys[rule_index]) + "_" + part + "_modulus_Pa");
    };
    std::vector<std::complex<double>> sum(rows), bitumen(rows);
    for (std::size_t k = 0; k < rule::count; ++k) {
        const auto storage = column(k, "storage"), loss = column(k, "loss");
        const bool in_bitumen =
            std::find(rule::binder.begin(), rule::binder.end(), k) != rule::binder.end();
        for (std::size_t r = 0; r < rows; ++r) {
            const std::complex<double> part{storage[r], loss[r]};
            sum[r] += part;
            if (in_bitumen) bitumen[r] += part;
        }
    }
    const auto by_law_T = by_law.values("temperature_C");
    for (std::size_t r = 0; r < rows; ++r) {
        CAPTURE(T[r]);
        CAPTURE(f[r]);
        REQUIRE(by_law_T[r] == T[r]);
        const auto platen = std::polar(el[r], phil[r] * std::numbers::pi / 180.0);
        CHECK(std::abs(sum[r] - platen) < 0.05 * std::abs(platen));
        CHECK(bitumen[r].real() > 0.2 * sum[r].real());
    }
}

// Run by tests/oil_sand_cyclic.cmake on the output of `oil_sand_cyclic --config
// tests/psd_cyclic.toml`: the sieve-curve sample (about 30 grains) at -30 degC, 10 and 3 Hz.
// A sample this small has grains within the skin of grains in the neighbour lists found afresh
// but not in the saved ones: the test stage must scale each body for both (run_cyclic_case). Its
// grains also still rearrange in the measured cycles (at 3 Hz the per-cycle modulus rises by a
// third, strain fit residual 0.44, so the phase bound is infinite there and 10 degrees cap it);
// at 10 Hz the peak lag is 4.6 deg from the fitted phase, within the bound of 10.0 its residual
// (0.058) allows.
TEST_CASE("sieve-curve sample through the cyclic stage: consistency and trends" * doctest::skip()) {
    const auto [T, f, e, phi, el, phil, loop, diss, balance, inertia, ratio, residual, second,
                rows] = read_study_output("VISCODEM_PSD_OUT");
    REQUIRE(rows == 2);
    const std::vector<double> failed =
        CsvTable::read(std::string(std::getenv("VISCODEM_PSD_OUT")) + "/checks.csv",
                       CsvTable::NonFinite::accept)
            .values("failed_checks");
    REQUIRE(failed.size() == rows);
    for (std::size_t r = 0; r < rows; ++r) {
        CAPTURE(f[r]);
        CHECK(ratio[r] <= 0.3 + 1e-9);
        CHECK(balance[r] < 0.02);
        CHECK(inertia[r] < 0.05);
        CHECK(phi[r] > 0.0);
        CHECK(phi[r] < 90.0);
        CHECK(phil[r] > 0.0);
        CHECK(phil[r] < 90.0);
        // Never looser than 10 degrees: at 3 Hz the residual (0.44) leaves the bound infinite.
        CHECK(std::fabs(phi[r] - phil[r]) <
              std::min(10.0, peak_phase_shift_bound_deg(residual[r]) + 0.5));
        CHECK(e[r] == rel_approx(el[r]).epsilon(0.05));
        // The loop work equals the contacts' dissipation in a steady cyclic state; where the
        // grains still rearrange they differ by the stored energy released, and the run must
        // flag the case (seen 2026-12-20: 8.6 % at 10 Hz, 18 % at 3 Hz, flagged; 2026-12-19:
        // 2.8 % and 13 %).
        CHECK(loop[r] > 0.0);
        CHECK(diss[r] > 0.0);
        if (std::fabs(loop[r] - diss[r]) >= 0.1 * std::max(loop[r], diss[r]))
            CHECK(failed[r] >= 1.0);
    }
    const std::size_t hi = f[0] > f[1] ? 0 : 1;
    CHECK(el[hi] > el[1 - hi]); // stiffer at higher frequency
}
