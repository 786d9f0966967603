#pragma once
// The "test" stage of the oil-sand study: a consolidated sample under a haversine stress on the
// top platen (the other walls fixed), at one frequency, measured as |E*| and phi.
//
//   CyclicCase c = run_cyclic_case(prepared.state, prepared.laws, {.frequency = 10.0, ...});
//
// Quasi-static by construction. The masses are scaled up (density scaling, per body as in PFC)
// as far as the load allows: the sample's lowest natural period, estimated as the quarter-wave
// period of a column, T_n = 4 sqrt(M' / K) (M' the scaled sample mass, K the static axial
// stiffness of its contact network against the platen, measure/network_stiffness.hpp, with
// each law's springs at the load frequency: Burgers |K*(omega)|, linear k_n and k_t, no
// sliding and no bridges, so K errs high and T_n short for the axial mode; other modes are not
// estimated, and the measured inertia ratio is the check), must stay quasi_static_ratio times
// below the load period. Each body whose own critical step is short is scaled to a common
// step; the largest common step that keeps T_n in bounds is the time step. Reported checks:
// T / T_n(s), and the largest net inertial force sum m a of the bodies over the applied force
// amplitude sigma_0 W t (both walls and the sample balance it when inertia is negligible),
// both as means over each sampling interval: the history samples are such means (time at the
// interval's centre), which filters contact-scale ringing far above the load frequency.
//
// Energy: the platen work equals the change of stored contact energy and kinetic energy plus the
// dissipation of all contact laws (no body damping in this stage); both are reported per case,
// and per cycle the loop work (integral of sigma d epsilon) against the dissipation per volume.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/io/checkpoint.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/io/vtk.hpp"
#include "viscodem/measure/dynamic.hpp"
#include "viscodem/measure/network_stiffness.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/model.hpp"

namespace viscodem::oilsand {

/// The test stage: the consolidated sample, its top wall a stress-controlled platen with mass
/// (boundary/platen.hpp), no body damping.
using CyclicSim = Simulation<OilSandLaws, Leapfrog, StressPlatens, NoDamping>;

/// The side walls during the test.
enum class SideWalls {
    fixed, ///< held in place (the paper's test): lateral strain 0, a confined compression
    servo  ///< platens held at the confining stress, as in a triaxial (biaxial) test
};

inline SideWalls parse_side_walls(const std::string& s) {
    if (s == "fixed") return SideWalls::fixed;
    if (s == "servo") return SideWalls::servo;
    throw input_error(
        viscodem::detail::concat("side_walls must be \"fixed\" or \"servo\", got \"", s, "\""));
}

struct CyclicOptions {
    double frequency = 10.0;     ///< f [Hz]
    double seating_stress = 1e5; ///< sigma between pulses [Pa] (absolute; default: consolidation)
    /// sigma_0 [Pa] above seating: ASSUMED. It belongs in the sample's linear range, which
    /// depends on the sample and its temperature: failed_checks flags a strain second harmonic
    /// of 3 % or more (the study's defaults: 25 kPa at -30 degC, 10 kPa at 10 degC).
    double amplitude = 5e4;
    SideWalls side_walls = SideWalls::fixed;
    /// With side_walls = servo: the side platens' stress [Pa]; 0: the seating stress.
    double confining_stress = 0.0;
    std::size_t cycles = 4;      ///< load cycles
    std::size_t skip_cycles = 1; ///< leading cycles left out of the means
    std::size_t samples_per_cycle = 200;
    /// Peak times refined over +- this fraction of a period (dynamic::Options).
    double peak_half_window = dynamic::Options{}.peak_half_window;
    double quasi_static_ratio = 20.0; ///< load period / lowest natural period
    double safety_factor = 0.3;       ///< dt / dt_crit
    /// Multiplier of the automatic scaled mass (see above); 0 or 1: automatic. 0.5 halves it.
    double mass_scaling = 0.0;
    /// Platen mass [kg]; 0: a tenth of the scaled sample mass (at least 6 dt^2 K_c).
    double platen_mass = 0.0;
    RunGuardSettings guard{};  ///< the engine's run guard (simulation/run_guard.hpp)
    std::string history_csv{}; ///< time_s,stress_Pa,strain (compression positive); empty: none
    std::string vtk_dir{};     ///< VTK snapshots of the last cycle; empty: none
    std::string vtk_prefix = "case";
    std::size_t vtk_snapshots = 8; ///< over the last cycle
    /// |strain| above this stops the run: the platen went through the sample or the sample
    /// flew apart (a response no modulus describes).
    double max_strain = 0.5;

    void validate() const {
        require_positive("frequency_Hz", frequency);
        require_non_negative("seating_stress_Pa", seating_stress);
        require_positive("amplitude_stress_Pa", amplitude);
        require_non_negative("confining_stress_Pa", confining_stress);
        require(side_walls != SideWalls::servo || confining_stress > 0.0 || seating_stress > 0.0,
                "side_walls = \"servo\" needs a confining (or seating) stress above 0");
        require(cycles >= 2, viscodem::detail::concat("cycles must be >= 2, got ", cycles));
        require(skip_cycles < cycles, viscodem::detail::concat("skip_cycles must be < cycles (",
                                                               cycles, "), got ", skip_cycles));
        require(
            samples_per_cycle >= 20,
            viscodem::detail::concat("samples_per_cycle must be >= 20, got ", samples_per_cycle));
        require(peak_half_window >= 0.0 && peak_half_window <= 0.25,
                viscodem::detail::concat("peak_half_window_periods must be in [0, 0.25], got ",
                                         peak_half_window));
        require_positive("quasi_static_ratio", quasi_static_ratio);
        require(safety_factor > 0.0 && safety_factor <= 1.0,
                viscodem::detail::concat("safety_factor must be in (0, 1], got ", safety_factor));
        require_non_negative("mass_scaling", mass_scaling);
        require_non_negative("platen_mass_kg", platen_mass);
        require(max_strain > 0.0 && max_strain <= 1.0,
                viscodem::detail::concat("max_strain must be in (0, 1], got ", max_strain));
    }
};

/// One loading case, measured.
struct CyclicCase {
    double frequency = 0.0;
    double amplitude = 0.0;                   ///< sigma_0 [Pa]
    dynamic::Summary summary;                 ///< |E*|, phi per cycle and over cycles skip..N-1
    std::vector<double> time, stress, strain; ///< the sampled history
    std::vector<double> dissipated_per_cycle; ///< contact dissipation / volume [J/m^3]
    /// Work of every wall per cycle / volume [J/m^3], from the ledger: the loop work of the
    /// axial platen plus, with servo side walls, the side platens' work (negative where the
    /// sample pushes them out).
    std::vector<double> wall_work_per_cycle;
    /// The complex modulus split by contact law, E' + i E'' [Pa]: each law's Love-Weber
    /// vertical stress (measure/stress.hpp), fitted over the measured cycles as the platen
    /// stress is, over the platen strain's fundamental. They add up to the contacts' modulus
    /// (the platen's, less inertia): which phases carry the cyclic load, and at what phase (an
    /// elastic contact in series with bitumen carries the bitumen's).
    std::array<std::complex<double>, rule::count> modulus_by_rule{};
    double volume = 0.0;           ///< W H0 t [m^3]
    double mass_scaling = 1.0;     ///< scaled total mass / true total mass
    double mass_scaling_max = 1.0; ///< largest factor of one body
    double platen_mass = 0.0;      ///< [kg]
    double time_step = 0.0, dt_over_dt_crit = 0.0;
    double axial_stiffness = 0.0; ///< K of the contact network against the platen [N/m]
    double natural_period = 0.0;  ///< T_n = 4 sqrt(M' / K) with the scaled masses [s]
    double load_period_over_natural = 0.0;
    double inertia_ratio = 0.0;        ///< max |sum m a| / (sigma_0 W t), measured cycles
    double platen_work = 0.0;          ///< [J]
    double stored_change = 0.0;        ///< contact stored + kinetic energy change [J]
    double dissipated = 0.0;           ///< by all contact laws [J]
    double rescaling_loss = 0.0;       ///< kinetic energy removed by mass rescaling [J]
    std::size_t mass_rescalings = 0;   ///< body rescalings during the test (per body and rebuild)
    double mass_scaling_final = 1.0;   ///< scaled total mass / true total mass at the end
    double energy_balance_error = 0.0; ///< |W - (dE + D + rescaling loss)| / W
    std::size_t steps = 0;
    double wall_seconds = 0.0;
    /// bitumen_area() (consolidate.hpp) at the start and the end of the test [m^2].
    double bitumen_area_start = 0.0, bitumen_area_end = 0.0;
};

namespace detail {
/// What the sampling loop of a case carries from step to step beside the simulation: in each
/// checkpoint, so that a resumed case samples, stops and writes as the uninterrupted one.
struct CyclicProgress {
    std::size_t next_sample = 1;              ///< the sampling interval under way (1 ... samples)
    std::size_t step_in_sample = 0;           ///< its steps done
    std::size_t steps = 0;                    ///< steps of the intervals completed
    std::vector<double> time, stress, strain; ///< the samples so far
    std::vector<double> dissipation_at_sample, wall_work_at_sample, rule_stress_time;
    std::array<std::vector<double>, rule::count> rule_stress;
    // The interval under way: sums of the steps since the last sample.
    double stress_sum = 0.0, strain_sum = 0.0, force_sum = 0.0;
    std::size_t summed = 0;
    double inertia_ratio = 0.0;
    std::uint64_t history_bytes = 0; ///< CsvWriter::bytes() of the history at the checkpoint

    template <class Archive>
    void serialize(Archive& ar) {
        ar("next_sample", next_sample);
        ar("step_in_sample", step_in_sample);
        ar("steps", steps);
        ar("time", time);
        ar("stress", stress);
        ar("strain", strain);
        ar("dissipation_at_sample", dissipation_at_sample);
        ar("wall_work_at_sample", wall_work_at_sample);
        ar("rule_stress_time", rule_stress_time);
        for (std::size_t r = 0; r < rule::count; ++r)
            ar(std::string("rule_stress.") + rule::keys[r], rule_stress[r]);
        ar("stress_sum", stress_sum);
        ar("strain_sum", strain_sum);
        ar("force_sum", force_sum);
        ar("summed", summed);
        ar("inertia_ratio", inertia_ratio);
        ar("history_bytes", history_bytes);
    }
};
inline constexpr const char* cyclic_record = "cyclic_case";
inline constexpr const char* cyclic_vtk_record = "cyclic_vtk";

/// A contact as the network solve sees it.
struct SpringSite {
    double overlap = 0.0;                  ///< [m] (< 0: a gap)
    double radius_i = 0.0, radius_j = 0.0; ///< [m]; radius_j 0 against a wall
    double thickness = 1.0;                ///< [m]
    bool carries = false;                  ///< touching, or bonded across a gap (force on it)
    bool budgeted = false; ///< a pebble of the pair keeps its volume (an overlap budget)
};

/// The springs each law puts into the network solve at angular frequency omega [rad/s]: Burgers
/// elements their dynamic stiffness |K*(omega)| (the instantaneous Maxwell spring overstates a
/// cold bitumen contact at the load), linear laws k_n and k_t (sticking), the bitumen's bulk
/// spring wherever the contact carries (it errs high where a contact is not compacted past its
/// reference), a squeeze film its element's |K*(omega)| at the contact's gap, a water bridge
/// none (its force follows the gap slowly: a small stiffness beside the contact springs).
template <class Law>
ContactSprings law_springs(const typename Law::Params& p, double omega, const SpringSite& c) {
    if constexpr (std::is_same_v<Law, Linear>) {
        return c.carries && c.overlap >= 0.0
                   ? ContactSprings{p.normal_stiffness, p.tangential_stiffness}
                   : ContactSprings{};
    } else if constexpr (std::is_same_v<Law, Burgers>) {
        return c.carries ? ContactSprings{burgers::dynamic_modulus(p.normal, omega),
                                          burgers::dynamic_modulus(p.shear, omega)}
                         : ContactSprings{};
    } else if constexpr (std::is_same_v<Law, BitumenBurgers>) {
        ContactSprings k = law_springs<Burgers>(p.inner, omega, c);
        if (c.carries && c.budgeted && c.overlap >= 0.0)
            k.normal +=
                BitumenBurgers::bulk_contact_stiffness(p, c.overlap, c.radius_i, c.radius_j);
        return k;
    } else if constexpr (std::is_same_v<Law, SqueezeFilm>) {
        if (!p.enabled || !(-c.overlap < SqueezeFilm::reach(p, c.radius_i, c.radius_j))) return {};
        const double rs = SqueezeFilm::reduced_radius(c.radius_i, c.radius_j);
        const BurgersElement e =
            SqueezeFilm::element(p, rs, std::max(-c.overlap, p.min_gap), c.thickness);
        return {burgers::dynamic_modulus(e, omega), 0.0};
    } else if constexpr (std::is_same_v<Law, Capillary<>>) {
        return {};
    } else {
        const ContactSprings a = law_springs<typename Law::first_law>(p.first, omega, c);
        const ContactSprings b = law_springs<typename Law::second_law>(p.second, omega, c);
        return {a.normal + b.normal, a.tangential + b.tangential};
    }
}

/// Axial stiffness of the sample's contact network against the top wall at the load's angular
/// frequency [N/m]: contacts in touch, Burgers contacts that carry force across a gap (the
/// bonds; a water bridge on a bitumen-water contact counts too, a small over-estimate), and
/// grain pairs within reach of their squeeze film.
template <class Sim>
double axial_network_stiffness(const Sim& sim, const LawParameters& laws, double omega,
                               const BoxWalls& walls) {
    const Assembly& a = sim.assembly();
    return wall_network_stiffness(sim, walls.top, [&](const ContactView& c) {
        const bool bonded =
            std::find(rule::binder.begin(), rule::binder.end(), c.rule) != rule::binder.end() &&
            (c.force_on_i.x != 0.0 || c.force_on_i.y != 0.0);
        const auto& budget = sim.overlap_budgets();
        const bool budgeted =
            !budget.empty() && !c.is_wall && (budget[c.i] >= 0.0 || budget[c.j] >= 0.0);
        const SpringSite site{
            c.overlap,   a.pebble_radius[c.i],       c.is_wall ? 0.0 : a.pebble_radius[c.j],
            a.thickness, c.overlap >= 0.0 || bonded, budgeted};
        ContactSprings k{};
        for_each_rule_index([&](auto r) {
            constexpr std::size_t R = decltype(r)::value;
            using Law = typename std::tuple_element_t<R, OilSandLaws::rules>::law;
            if (R == c.rule) k = law_springs<Law>(std::get<R>(laws), omega, site);
        });
        return k;
    });
}

} // namespace detail

/// Runs one frequency on a copy of the prepared (consolidated) state. `checkpoint`: checkpoints
/// of the case (path empty: none); with resume, the case goes on from the checkpoint where there
/// is one, with its history file and VTK series.
inline CyclicCase run_cyclic_case(const SampleData& prepared, const LawParameters& laws,
                                  const CyclicOptions& o,
                                  const CheckpointOptions& checkpoint = {}) {
    o.validate();
    checkpoint.validate();
    const auto clock0 = std::chrono::steady_clock::now();
    CyclicCase out;
    out.frequency = o.frequency;
    out.amplitude = o.amplitude;
    out.bitumen_area_start = bitumen_area(prepared.assembly);
    const double period = 1.0 / o.frequency;
    const BoxWalls walls{};
    const BoxGeometry box0 = box_geometry(prepared.assembly.walls, walls);
    const double thickness = prepared.assembly.thickness;

    // Density scaling per body (PFC): every body whose own critical step is short gets the mass
    // that brings it to a common step dt / safety, and dt is the largest for which the scaled
    // sample's lowest natural period 4 sqrt(M' / K) is still quasi_static_ratio x below the
    // load period, i.e. M' = multiplier x K (T / (4 ratio))^2.
    // A tiny step: the probe only measures (the prepared step is for the true masses).
    Settings probe_settings = prepared.settings;
    probe_settings.time_step = 1e-300;
    probe_settings.log = nullptr;
    std::vector<double> dt_body;
    double stiffness = 0.0;
    {
        Simulation<OilSandLaws> probe(prepared.assembly, laws, probe_settings);
        // The test simulation is built (and checked against dt_crit) on neighbour lists found
        // afresh before the saved ones are restored; a body can have a stiff candidate in one
        // set that the other lacks (a grain within the skin of a grain), so each body's step is
        // the shorter of the two.
        dt_body = probe.body_critical_time_steps();
        restore(probe, prepared);
        stiffness = detail::axial_network_stiffness(probe, laws,
                                                    2.0 * std::numbers::pi * o.frequency, walls);
        require(stiffness > 0.0,
                "cyclic test: the sample's contacts carry no load from the top platen (it touches "
                "nothing): consolidate the sample first");
        const std::vector<double> restored = probe.body_critical_time_steps();
        for (std::size_t b = 0; b < dt_body.size(); ++b)
            dt_body[b] = std::min(dt_body[b], restored[b]);
    }
    const std::vector<double>& m0 = prepared.assembly.body_mass;
    double mass = 0.0;
    for (double m : m0) mass += m;
    const auto scaled_mass = [&](double dt) {
        double total = 0.0;
        for (std::size_t b = 0; b < m0.size(); ++b) {
            const double r = dt / (o.safety_factor * dt_body[b]);
            total += m0[b] * std::max(1.0, r * r);
        }
        return total;
    };
    double dt_lo = o.safety_factor * *std::min_element(dt_body.begin(), dt_body.end());
    const double multiplier = o.mass_scaling > 0.0 ? o.mass_scaling : 1.0;
    const double target =
        multiplier * stiffness * std::pow(period / (4.0 * o.quasi_static_ratio), 2);
    double dt = dt_lo;
    if (scaled_mass(dt_lo) < target) {
        double dt_hi = dt_lo;
        while (scaled_mass(dt_hi) < target) dt_hi *= 2.0;
        for (int it = 0; it < 60; ++it) {
            const double mid = std::sqrt(dt_lo * dt_hi);
            (scaled_mass(mid) < target ? dt_lo : dt_hi) = mid;
        }
        dt = dt_lo;
    }
    std::vector<double> factor(m0.size(), 1.0);
    for (std::size_t b = 0; b < m0.size(); ++b) {
        const double r = dt / (o.safety_factor * dt_body[b]);
        factor[b] = std::max(1.0, r * r);
        out.mass_scaling_max = std::max(out.mass_scaling_max, factor[b]);
    }
    out.mass_scaling = scaled_mass(dt) / mass;
    out.axial_stiffness = stiffness;
    out.natural_period = 4.0 * std::sqrt(scaled_mass(dt) / stiffness);
    out.load_period_over_natural = period / out.natural_period;
    Assembly scaled = prepared.assembly;
    for (std::size_t b = 0; b < scaled.body_count(); ++b) scaled.scale_body_mass(b, factor[b]);
    // A whole number of steps per sample, at most dt.
    const double sample_dt = period / double(o.samples_per_cycle);
    const std::size_t steps_per_sample =
        std::max<std::size_t>(1, std::size_t(std::ceil(sample_dt / dt)));
    out.time_step = sample_dt / double(steps_per_sample);
    double dt_crit;
    {
        Simulation<OilSandLaws> probe(scaled, laws, probe_settings);
        restore(probe, prepared);
        probe.scale_body_masses(factor);
        dt_crit = probe.critical_time_step();
    }
    out.dt_over_dt_crit = out.time_step / dt_crit;

    Settings settings = prepared.settings;
    settings.time_step = out.time_step;
    settings.log = nullptr;
    // Contacts that form during the test (grains meeting where bitumen flowed away) can be
    // stiffer than those the masses were scaled for: rescaled at each rebuild (as PFC does).
    settings.mass_rescaling_safety = o.safety_factor;
    settings.guard = o.guard;
    const double t0 = prepared.time;
    // Platen mass: a tenth of the (scaled) sample, and at least what the explicit step needs
    // on the wall contacts' springs; light enough that its own resonance on the sample is
    // above the sample's, heavy enough that the wall contacts' dashpots stay stable
    // (an overdamped light platen needs m_p > c dt / 2).
    double sample_mass = 0.0;
    for (double m : scaled.body_mass) sample_mass += m;
    const double wall_k = std::max(prepared.assembly.walls[walls.top].contact_stiffness,
                                   detail::rule_stiffness(laws)[rule::wall]);
    out.platen_mass = o.platen_mass > 0.0 ? o.platen_mass
                                          : std::max(0.1 * sample_mass,
                                                     6.0 * out.time_step * out.time_step * wall_k);
    const HaversineStress load{.seating_stress = o.seating_stress,
                               .amplitude = o.amplitude,
                               .frequency = o.frequency,
                               .start_time = t0};
    const PlatenSettings platens{.mass = out.platen_mass, .box = walls};
    CyclicSim sim(
        scaled, laws, settings, {},
        o.side_walls == SideWalls::servo
            ? triaxial_platens(
                  load, o.confining_stress > 0.0 ? o.confining_stress : o.seating_stress, platens)
            : haversine_platens(load, platens),
        {});
    restore(sim, prepared);
    // Through the simulation, so that the contacts' dashpots see the scaled masses (written into
    // the assembly after restore, the pairs kept the true masses' effective masses until a
    // neighbour rebuild: the quartz-quartz dashpots then damped at about 1e-4 of their ratio).
    sim.scale_body_masses(factor);

    const double h0 = box0.height(), width = box0.width();
    out.volume = width * h0 * thickness;
    const auto strain_now = [&] {
        return (h0 - box_geometry(sim.assembly().walls, walls).height()) / h0;
    };
    const auto platen_work = [&] {
        double w = 0.0;
        for (const auto& wall : sim.assembly().walls) w += wall.work;
        return w;
    };
    const auto energy_now = [&] { return sim.stored_energy() + sim.assembly().kinetic_energy(); };
    const double w_start = platen_work(), e_start = energy_now();
    const double d_start = sim.energy_ledger().contact_dissipation;
    const double r_start = sim.energy_ledger().mass_rescaling;

    // Resumed: the simulation, the sampling loop and the outputs as at the checkpoint; what the
    // stopped run did after it is done again.
    detail::CyclicProgress g;
    const std::optional<SampleData> saved = load_checkpoint(checkpoint);
    const auto need_record = [&](bool found, const char* what) {
        if (!found)
            throw input_error(viscodem::detail::concat("checkpoint '", checkpoint.path,
                                                       "' holds no ", what, " record"));
    };
    if (saved) {
        resume(sim, *saved);
        need_record(get_record(*saved, detail::cyclic_record, g), detail::cyclic_record);
    }
    std::optional<CsvWriter> history;
    // Stress and strain compression positive; the study's report.md says where the data come from.
    if (!o.history_csv.empty()) {
        const std::vector<std::string> columns{"time_s", "stress_Pa", "strain"};
        if (saved)
            history.emplace(o.history_csv, columns, CsvResume{g.history_bytes});
        else
            history.emplace(o.history_csv, columns);
    }
    std::optional<VtkWriter> vtk;
    std::size_t vtk_every = 0;
    if (!o.vtk_dir.empty()) {
        vtk.emplace(o.vtk_dir, o.vtk_prefix, std::size_t(1) << 62);
        vtk_every = std::max<std::size_t>(1, o.samples_per_cycle /
                                                 std::max<std::size_t>(1, o.vtk_snapshots));
        if (saved)
            need_record(get_record(*saved, detail::cyclic_vtk_record, *vtk),
                        detail::cyclic_vtk_record);
    }
    CheckpointSchedule schedule(checkpoint);
    schedule.resumed_at(g.steps + g.step_in_sample);
    const auto take_checkpoint = [&] {
        if (history) g.history_bytes = history->bytes();
        SampleData d = capture(sim);
        put_record(d, detail::cyclic_record, g);
        if (vtk) put_record(d, detail::cyclic_vtk_record, *vtk);
        write_checkpoint(checkpoint, std::move(d));
        schedule.written(g.steps + g.step_in_sample);
    };

    // One sample past the last cycle: samples are interval means stamped at the interval's
    // centre, so the last cycle's end needs the next interval to be on record.
    const std::size_t samples = o.cycles * o.samples_per_cycle + 1;
    const double force_amplitude = o.amplitude * width * thickness;
    // g.rule_stress: each law's vertical stress at the sample instants (not interval means: a
    // pass over the contacts per step would cost as much as the step), stamped at those
    // instants (g.rule_stress_time). Each sample is the mean over the steps since the previous
    // one (a data logger's anti-alias filter): contact-scale ringing, far above the load
    // frequency, averages out.
    const auto record = [&] {
        const double t = sim.time() - t0 - 0.5 * double(g.summed - 1) * out.time_step;
        const double s = g.stress_sum / double(g.summed);
        const double e = g.strain_sum / double(g.summed);
        if (g.summed > 1 && t >= double(o.skip_cycles) * period) // the measured cycles only
            g.inertia_ratio = std::max(g.inertia_ratio,
                                       std::fabs(g.force_sum / double(g.summed)) / force_amplitude);
        g.stress_sum = g.strain_sum = g.force_sum = 0.0;
        g.summed = 0;
        // Checked per sample, so that the history up to here is on file when the run stops.
        const auto stop = [&](const std::string& what) {
            if (history) history->row({t, s, e});
            throw instability_error(viscodem::detail::concat(
                "cyclic test at ", o.frequency, " Hz stopped at t = ", t, " s: ", what,
                " (seating ", o.seating_stress, " Pa, amplitude ", o.amplitude, " Pa",
                history ? "; the history so far is kept in " + o.history_csv : std::string(), ")"));
        };
        if (!std::isfinite(s) || !std::isfinite(e)) stop("the stress or the strain is not finite");
        // The sample's mean strain and the strain now: within one sampling interval a platen
        // can go through the sample before the mean shows it.
        for (const double strain : {e, strain_now()})
            if (std::fabs(strain) > o.max_strain)
                stop(viscodem::detail::concat(
                    "strain ", strain, " is beyond max_strain ", o.max_strain,
                    ": the platen went through the sample or it flew apart"));
        g.time.push_back(t);
        g.stress.push_back(s);
        g.strain.push_back(e);
        g.dissipation_at_sample.push_back(sim.energy_ledger().contact_dissipation - d_start);
        g.wall_work_at_sample.push_back(platen_work() - w_start);
        g.rule_stress_time.push_back(sim.time() - t0);
        const auto by_rule =
            contact_stress_by_rule(sim, box_geometry(sim.assembly().walls, walls).area());
        for (std::size_t r = 0; r < rule::count; ++r) g.rule_stress[r].push_back(by_rule[r].yy);
        if (history) history->row({t, s, e});
    };
    if (!saved) {
        g.stress_sum = sim.assembly().walls[walls.top].normal_stress(thickness);
        g.strain_sum = strain_now();
        g.summed = 1;
        record();
    }
    for (; g.next_sample <= samples; ++g.next_sample, g.step_in_sample = 0) {
        const std::size_t k = g.next_sample;
        while (g.step_in_sample < steps_per_sample) {
            sim.step();
            double fy = 0.0;
            for (const Vec2& f : sim.assembly().body_force) fy += f.y;
            g.force_sum += fy;
            g.stress_sum += sim.assembly().walls[walls.top].normal_stress(thickness);
            g.strain_sum += strain_now();
            ++g.summed;
            ++g.step_in_sample;
            // A resumed case starts with the next step (or this interval's sample).
            if (schedule.due(g.steps + g.step_in_sample)) take_checkpoint();
        }
        g.steps += steps_per_sample;
        record();
        if (vtk && k > samples - o.samples_per_cycle && k % vtk_every == 0) vtk->write(sim);
    }
    // The loop is done: a case killed from here on only redoes what follows.
    if (checkpoint.enabled()) take_checkpoint();
    out.steps = g.steps;
    out.inertia_ratio = g.inertia_ratio;
    out.time = std::move(g.time);
    out.stress = std::move(g.stress);
    out.strain = std::move(g.strain);
    const std::vector<double>& dissipation_at_sample = g.dissipation_at_sample;
    const std::vector<double>& rule_stress_time = g.rule_stress_time;
    const std::array<std::vector<double>, rule::count>& rule_stress = g.rule_stress;

    out.bitumen_area_end = bitumen_area(sim.assembly());
    out.platen_work = platen_work() - w_start;
    out.stored_change = energy_now() - e_start;
    out.dissipated = sim.energy_ledger().contact_dissipation - d_start;
    out.rescaling_loss = sim.energy_ledger().mass_rescaling - r_start;
    out.mass_rescalings = sim.mass_rescalings();
    out.energy_balance_error =
        std::fabs(out.platen_work - out.stored_change - out.dissipated - out.rescaling_loss) /
        std::fabs(out.platen_work);
    double final_mass = 0.0;
    for (std::size_t b = 0; b < sim.assembly().body_count(); ++b) {
        final_mass += sim.assembly().body_mass[b];
        out.mass_scaling_max = std::max(out.mass_scaling_max, sim.assembly().body_mass[b] / m0[b]);
    }
    out.mass_scaling_final = final_mass / mass;
    const auto per_cycle = [&](const std::vector<double>& at_sample, std::size_t c) {
        return (at_sample[(c + 1) * o.samples_per_cycle] - at_sample[c * o.samples_per_cycle]) /
               out.volume;
    };
    for (std::size_t c = 0; c < o.cycles; ++c) {
        out.dissipated_per_cycle.push_back(per_cycle(dissipation_at_sample, c));
        out.wall_work_per_cycle.push_back(per_cycle(g.wall_work_at_sample, c));
    }
    out.summary = dynamic::analyse(out.time, out.stress, out.strain,
                                   {.frequency = o.frequency,
                                    .start_time = 0.0,
                                    .skip = o.skip_cycles,
                                    .peak_half_window = o.peak_half_window});
    const dynamic::Options whole{.frequency = o.frequency, .start_time = 0.0};
    const double t_begin = double(o.skip_cycles) * period, t_end = double(o.cycles) * period;
    const auto phasor = [](const dynamic::SinusoidFit& y) {
        return std::complex<double>(y.cos_coef, -y.sin_coef); // y = Re(Y exp(i w t))
    };
    const std::complex<double> strain = phasor(out.summary.lsq.strain);
    const auto by_rule =
        dynamic::fit_sinusoids(rule_stress_time, rule_stress, whole, t_begin, t_end);
    for (std::size_t r = 0; r < rule::count; ++r)
        out.modulus_by_rule[r] = phasor(by_rule[r]) / strain;
    out.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
    return out;
}

/// Root mean square residual of the strain's "sinusoid + drift" fit over its amplitude: how far
/// the response is from linear viscoelastic, and why the peak lag (which sees every harmonic)
/// can differ from the fitted phase (the fundamental's).
inline double strain_fit_residual(const dynamic::Summary& s) {
    const double a = s.lsq.strain.amplitude();
    // A strain without a fundamental is no sinusoid at all (analyse refuses it): not a residual
    // of 0, which would pass every check.
    return a > 0.0 ? s.lsq.strain.rms_residual / a : std::numeric_limits<double>::infinity();
}

/// How far the peak method's phase may stray from the fitted one [deg], given how far the strain
/// is from a sinusoid. The fit sees the fundamental alone, the peak lag every harmonic: the peak
/// of cos(theta) + e cos(2 theta + psi) sits 2 e sin(psi) / (1 + 4 e cos(psi)) rad early, at most
/// 2 e / sqrt(1 - 16 e^2) rad. All of the residual taken as that one harmonic, e = sqrt(2) x the
/// relative rms residual, the worst case for a second harmonic; a creep that is not linear
/// within the cycle can move a flat peak further (then the check flags the case). Infinite
/// from e = 1/4 on (the peak may jump).
inline double peak_phase_shift_bound_deg(double strain_fit_residual) {
    const double e = std::sqrt(2.0) * strain_fit_residual;
    if (!(16.0 * e * e < 1.0)) return std::numeric_limits<double>::infinity();
    return 2.0 * e / std::sqrt(1.0 - 16.0 * e * e) * 180.0 / std::numbers::pi;
}
inline double peak_phase_shift_bound_deg(const dynamic::Summary& s) {
    return peak_phase_shift_bound_deg(strain_fit_residual(s));
}

namespace detail {
inline double mean_after_skip(const std::vector<double>& d, std::size_t skip) {
    if (d.size() <= skip) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (std::size_t k = skip; k < d.size(); ++k) sum += d[k];
    return sum / double(d.size() - skip);
}
} // namespace detail

/// Contact dissipation per unit volume and cycle, mean over the cycles after skip [J/m^3] (NaN
/// when there are none: no measurement, not a dissipation of 0).
inline double mean_dissipated_per_cycle(const CyclicCase& c) {
    return detail::mean_after_skip(c.dissipated_per_cycle, c.summary.skip);
}

/// The walls' work per unit volume and cycle, mean over the cycles after skip [J/m^3] (NaN
/// when there are none): the energy put in per cycle, side platens included.
inline double mean_wall_work_per_cycle(const CyclicCase& c) {
    return detail::mean_after_skip(c.wall_work_per_cycle, c.summary.skip);
}

/// The walls' work against contact dissipation per measured cycle: |W - D| / D of their means
/// over the cycles after skip (infinite without dissipation). W is the axial platen's loop work
/// and, with servo side walls, the side platens' work too (without it a sample that flows
/// sideways would look as if it stored the work it does on them). They differ by the energy the
/// sample stores or releases per cycle: 0 in a steady cyclic state, large while grains
/// rearrange and give up energy stored in consolidation, or while the sample compacts under the
/// mean stress and part of that work charges springs (drift_work_fraction says how much of the
/// loop work that is).
inline double loop_dissipation_mismatch(const CyclicCase& c) {
    const double d = mean_dissipated_per_cycle(c);
    if (!(d > 0.0)) return std::numeric_limits<double>::infinity();
    return std::fabs(mean_wall_work_per_cycle(c) - d) / d;
}

/// The share of the loop work per measured cycle that is the work of the stress on the strain
/// the cycle leaves behind (W minus the detrended loop's area, over W; NaN without work): near
/// 0 for a closed loop, near 1 for a sample that compacts (ratchets) from cycle to cycle.
inline double drift_work_fraction(const CyclicCase& c) {
    const double w = c.summary.work.mean;
    if (!(w != 0.0)) return std::numeric_limits<double>::quiet_NaN();
    return (w - c.summary.loop_area.mean) / w;
}

/// What a case must meet for its |E*| and phi to be a quasi-static, linear material response.
/// Inertia and energy: the quick test's limits; the strain fit residual: above the largest of a
/// default-run case whose peak and fitted phases agree (0.17); the strain's second harmonic:
/// in an amplitude sweep of the quick sample at -30 degC, 10 Hz (docs/oil-sand.md, "The load
/// amplitude") |E*| stayed within the scatter of the smallest amplitudes up to 2.7 % and was
/// about 8 % above them at 5.5 %.
struct CaseCheckLimits {
    double inertia_ratio = 0.05;
    double energy_balance_error = 0.02;
    double strain_fit_residual = 0.2;
    double strain_second_harmonic = 0.03;
    /// loop_dissipation_mismatch: a sample at rest closes its loops on its dissipation (the
    /// default crop did within 3.1 % while its bitumen flowed away into overlaps); a sample that
    /// still compacts does not (docs/oil-sand.md, "Why the loop work fails").
    double loop_dissipation_mismatch = 0.1;
};

/// The checks `c` fails, each as a sentence; empty when it passes them all (phi_lsq must also
/// lie in (0, 90) deg, and the peak phase within peak_phase_shift_bound_deg + 0.5 deg of it).
inline std::vector<std::string> failed_checks(const CyclicCase& c, const CaseCheckLimits& l = {}) {
    std::vector<std::string> f;
    if (!(c.inertia_ratio < l.inertia_ratio))
        f.push_back(viscodem::detail::concat("not quasi-static (inertia ratio ", c.inertia_ratio,
                                             " >= ", l.inertia_ratio, ")"));
    if (!(c.energy_balance_error < l.energy_balance_error))
        f.push_back(viscodem::detail::concat("energy balance off by ", c.energy_balance_error,
                                             " (>= ", l.energy_balance_error, ")"));
    const double residual = strain_fit_residual(c.summary);
    if (!(residual < l.strain_fit_residual))
        f.push_back(viscodem::detail::concat("strain not a sinusoid (fit residual ", residual,
                                             " >= ", l.strain_fit_residual,
                                             "): phi is not a material phase"));
    const double second = c.summary.strain_distortion.second;
    if (!(second < l.strain_second_harmonic))
        f.push_back(viscodem::detail::concat(
            "not in the linear range (strain second harmonic ", 100.0 * second,
            " % of the fundamental, >= ", 100.0 * l.strain_second_harmonic,
            " %): lower amplitude_stress_Pa"));
    const double mismatch = loop_dissipation_mismatch(c);
    if (!(mismatch < l.loop_dissipation_mismatch))
        f.push_back(viscodem::detail::concat(
            "loop work and contact dissipation per cycle ", 100.0 * mismatch,
            " % apart (>= ", 100.0 * l.loop_dissipation_mismatch,
            " %): the sample stores or releases energy from cycle to cycle (",
            100.0 * drift_work_fraction(c),
            " % of the loop work is the stress's work on the strain each cycle "
            "leaves behind)"));
    const double phi = c.summary.lsq.phase_deg;
    if (!(phi > 0.0 && phi < 90.0))
        f.push_back(viscodem::detail::concat("lsq phase angle ", phi, " deg outside (0, 90)"));
    // Half a degree on top for the sampling: the peak is located between samples.
    const double apart = std::fabs(c.summary.peak_phase_deg.mean - phi);
    const double bound = peak_phase_shift_bound_deg(residual) + 0.5;
    if (!(apart <= bound))
        f.push_back(viscodem::detail::concat("peak and lsq phase angles ", apart,
                                             " deg apart, more than ", bound,
                                             " deg that the strain's harmonics explain"));
    return f;
}

} // namespace viscodem::oilsand
