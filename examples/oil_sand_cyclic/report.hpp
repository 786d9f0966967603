#pragma once
// The flagship's config and outputs: what the study is, and how its results are written.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "viscodem/io/config.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/oilsand/consolidate.hpp"
#include "viscodem/oilsand/cyclic.hpp"
#include "viscodem/oilsand/run_config.hpp"

namespace flagship {
using namespace viscodem;

/// The study's per-case defaults: three measured cycles after two conditioning ones, load
/// period 15 x the sample's lowest natural period.
inline oilsand::CyclicOptions study_cyclic_defaults() {
    oilsand::CyclicOptions c;
    c.cycles = 5;
    c.skip_cycles = 2;
    c.quasi_static_ratio = 15.0;
    return c;
}

/// One digital sample of the study: [sample], or in a sweep one [[samples]] entry laid over it.
struct SampleSpec {
    std::string name; ///< the entry's name; empty without [[samples]]
    oilsand::RunConfig run;
    /// FNV-1a of the sample's table as read (canonical text): a saved sample belongs to this
    /// config only if its prepared_<T>C.toml has the same.
    std::string fingerprint;
};

struct Study {
    oilsand::RunConfig sample; ///< [sample]: oil_sand_sample's keys (in a sweep, the first's)
    /// The samples, each prepared at every temperature and tested at every frequency: [sample]
    /// alone, or the [[samples]] entries (a sweep; `name` then tags their files and rows).
    std::vector<SampleSpec> samples;
    bool sweep = false; ///< [[samples]] given: outputs carry a sample column
    oilsand::CyclicOptions cyclic = study_cyclic_defaults(); ///< frequency set per case
    std::vector<double> temperatures{-30.0, 10.0};
    std::vector<double> frequencies{10.0, 7.0, 5.0, 3.0};
    /// sigma_0 per temperature [Pa] (amplitude_stress_Pa: one number, or one per temperature).
    std::vector<double> amplitudes;
    bool vtk = true;
    int threads = 0; ///< tasks (prepares, cases) at once, per rank under MPI; 0: one per core
    std::string
        measured_csv; ///< optional temperature_C,frequency_Hz,dynamic_modulus_Pa,phase_angle_deg
    /// [checkpoint]: how often each consolidation and each case writes its checkpoint.
    CheckpointOptions checkpoint;
};

/// The file-name tag of a case: two entries with the same tag would write the same files.
inline std::string tag(double temperature, double frequency = -1.0) {
    std::ostringstream s;
    s << temperature << "C";
    if (frequency > 0.0) s << "_" << frequency << "Hz";
    return s.str();
}
/// The same for a sample of a sweep: its name first (none without [[samples]]).
inline std::string tag(const std::string& sample, double temperature, double frequency = -1.0) {
    return sample.empty() ? tag(temperature, frequency)
                          : sample + "_" + tag(temperature, frequency);
}

/// The [[samples]] keys: what makes one digital sample differ from another (its image, crop,
/// seeds). The physics, the rest of [sample], is the study's: the same for every sample, so
/// that their spread is the spread of samples.
inline constexpr std::array<const char*, 6> sample_source_keys{
    "image_png", "labels_png", "meta_json", "pixel_size_m", "psd_csv", "quick"};
inline constexpr std::array<const char*, 2> sample_source_tables{"micrograph", "psd"};

namespace detail {
/// `top` laid over `base`: its keys replace base's, sub-tables merged key by key. A key moved
/// in keeps its own line (toml++ copies a key's source, not a value's).
inline void lay_over(toml::table& base, const toml::table& top) {
    for (const auto& [k, v] : top) {
        if (const auto* sub = v.as_table(); sub && base[k].is_table()) {
            lay_over(*base[k].as_table(), *sub);
            continue;
        }
        base.erase(k);
        base.insert(k, v);
    }
}

inline std::string fnv1a_hex(const std::string& text) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
    std::ostringstream hex;
    hex << std::hex << h;
    return hex.str();
}

/// The [[samples]] entries of cfg, each laid over [sample] (`base`, the [sample] table as
/// written) and read as a sample of its own.
inline std::vector<SampleSpec> read_sweep_samples(Config& cfg, const toml::table& base,
                                                  const std::filesystem::path& folder) {
    const toml::node* list = cfg.take("samples");
    const toml::array* entries = list ? list->as_array() : nullptr;
    if (!entries || entries->empty() || !entries->is_array_of_tables())
        throw cfg.key_error("samples", "samples must be a non-empty array of tables ([[samples]] "
                                       "entries, each with a name)");
    std::vector<SampleSpec> out;
    std::set<std::string> names;
    for (std::size_t k = 0; k < entries->size(); ++k) {
        const toml::table& entry = *entries->get(k)->as_table();
        const std::string at = viscodem::detail::concat("samples[", k, "]");
        Config e = Config::of(entry, cfg.where(), at + ".");
        SampleSpec spec;
        spec.name = e.get<std::string>("name");
        const bool valid = !spec.name.empty() && spec.name.size() <= 64 &&
                           std::isalpha(static_cast<unsigned char>(spec.name[0])) &&
                           std::all_of(spec.name.begin(), spec.name.end(), [](unsigned char c) {
                               return std::isalnum(c) || c == '_' || c == '-';
                           });
        if (!valid)
            throw e.key_error(
                "name", viscodem::detail::concat(at,
                                                 ".name must be 1-64 letters, digits, '_' or '-', "
                                                 "starting with a letter (it names files), got \"",
                                                 spec.name, "\""));
        if (!names.insert(spec.name).second)
            throw e.key_error("name", viscodem::detail::concat(
                                          at, ".name \"", spec.name,
                                          "\" is another entry's too: their files would clash"));
        for (const char* key : sample_source_keys) (void)e.take(key);
        for (const char* key : sample_source_tables) (void)e.take(key);
        try {
            e.finish();
        } catch (const input_error& error) {
            throw input_error(viscodem::detail::concat(
                error.what(), "\n", cfg.where(),
                ": a [[samples]] entry takes name, image_png, labels_png, meta_json, pixel_size_m, "
                "psd_csv, quick and the tables micrograph and psd; the rest of the physics is "
                "[sample]'s, the same for every sample"));
        }
        toml::table merged = base;
        // A sample of another image or sieve curve takes none of [sample]'s source, nor the
        // crop of its image.
        if (entry.contains("image_png") || entry.contains("psd_csv")) {
            for (const char* key : sample_source_keys) merged.erase(key);
            if (toml::table* crop = merged["micrograph"].as_table())
                for (const char* key :
                     {"crop_x_px", "crop_y_px", "crop_width_px", "crop_height_px"})
                    crop->erase(key);
        }
        toml::table top = entry;
        top.erase("name");
        lay_over(merged, top);
        Config sample = Config::of(
            std::move(merged), viscodem::detail::concat(cfg.where(), " (sample '", spec.name, "')"),
            "sample.");
        spec.fingerprint = fnv1a_hex(sample.canonical_text());
        spec.run = oilsand::read_run_config(sample, folder);
        out.push_back(std::move(spec));
    }
    return out;
}
} // namespace detail

inline Study read_study(Config& cfg, const std::filesystem::path& base) {
    Study s;
    s.temperatures = cfg.get_or("temperatures_C", s.temperatures);
    s.frequencies = cfg.get_or("frequencies_Hz", s.frequencies);
    require(!s.temperatures.empty(), cfg.where() + ": temperatures_C is empty");
    require(!s.frequencies.empty(), cfg.where() + ": frequencies_Hz is empty");
    const auto check_entries = [&](const char* key, const std::vector<double>& v, double lo,
                                   double hi, auto tag_of) {
        std::map<std::string, double> seen;
        for (double x : v) {
            if (!(std::isfinite(x) && x >= lo && x <= hi))
                throw input_error(viscodem::detail::concat(
                    cfg.where(), ": ", key, " entries must be in [", lo, ", ", hi, "], got ", x));
            const auto [it, fresh] = seen.emplace(tag_of(x), x);
            if (!fresh)
                throw input_error(viscodem::detail::concat(
                    cfg.where(), ": ", key, " lists ", it->second, " and ", x,
                    ", which name the same output files (", it->first, ")"));
        }
    };
    check_entries("temperatures_C", s.temperatures, -273.15, 1000.0,
                  [](double T) { return tag(T); });
    check_entries("frequencies_Hz", s.frequencies, 1e-6, 1e6, [](double f) { return tag(0.0, f); });
    oilsand::CyclicOptions& c = s.cyclic;
    c.cycles = cfg.get_count("cycles", c.cycles, 2, 100000);
    c.skip_cycles = cfg.get_count("skip_cycles", c.skip_cycles, 0, 100000);
    c.samples_per_cycle = cfg.get_count("samples_per_cycle", c.samples_per_cycle, 20, 1000000);
    c.peak_half_window = cfg.get_in("peak_half_window_periods", c.peak_half_window, 0.0, 0.25);
    c.seating_stress = cfg.get_in("seating_stress_Pa", c.seating_stress, 0.0, 1e12);
    // One amplitude, or one per temperature: a linear response wants a strain amplitude of the
    // same order at every temperature (docs/oil-sand.md, "The load amplitude"), so a soft sample
    // takes a smaller stress, while a stiff one needs enough stress to stand out of the noise.
    if (cfg.is_array("amplitude_stress_Pa")) {
        s.amplitudes = cfg.get<std::vector<double>>("amplitude_stress_Pa");
        if (s.amplitudes.size() != s.temperatures.size())
            throw input_error(viscodem::detail::concat(
                cfg.where(), ": amplitude_stress_Pa lists ", s.amplitudes.size(),
                " amplitudes for ", s.temperatures.size(),
                " temperatures_C: give one number, or one per "
                "temperature"));
        for (double a : s.amplitudes)
            if (!(std::isfinite(a) && a >= 1e-9 && a <= 1e12))
                throw input_error(viscodem::detail::concat(
                    cfg.where(), ": amplitude_stress_Pa entries must be in [1e-09, 1e+12], got ",
                    a));
        c.amplitude = s.amplitudes.front();
    } else {
        c.amplitude = cfg.get_in("amplitude_stress_Pa", c.amplitude, 1e-9, 1e12);
        s.amplitudes.assign(s.temperatures.size(), c.amplitude);
    }
    // Below a few natural periods per load period the platen and the grains' inertia are part
    // of the measured response: not quasi-static.
    c.quasi_static_ratio = cfg.get_in("quasi_static_ratio", c.quasi_static_ratio, 5.0, 1e4);
    {
        const std::string side = cfg.get_or<std::string>("side_walls", "fixed");
        try {
            c.side_walls = oilsand::parse_side_walls(side);
        } catch (const input_error& e) {
            throw input_error(viscodem::detail::concat(cfg.where(), ": ", cfg.path("side_walls"),
                                                       ": ", e.what()));
        }
    }
    c.confining_stress = cfg.get_in("confining_stress_Pa", c.confining_stress, 0.0, 1e12);
    c.safety_factor = cfg.get_in("safety_factor", c.safety_factor, 1e-6, 1.0);
    c.mass_scaling = cfg.get_in("mass_scaling", c.mass_scaling, 0.0, 1e6);
    c.platen_mass = cfg.get_in("platen_mass_kg", c.platen_mass, 0.0, 1e30);
    c.vtk_snapshots = cfg.get_count("vtk_snapshots", c.vtk_snapshots, 1, 10000);
    s.vtk = cfg.get_or("vtk", s.vtk);
    s.threads = int(cfg.get_integer_in("threads", s.threads, 0, 4096));
    std::string measured = cfg.get_or<std::string>("measured_csv", "");
    if (!measured.empty()) {
        const std::filesystem::path q(measured);
        s.measured_csv = (q.is_absolute() ? q : base / q).lexically_normal().string();
        // Read now, so that a wrong file stops the run before any work.
        try {
            const CsvTable m = CsvTable::read(s.measured_csv);
            for (const char* col :
                 {"temperature_C", "frequency_Hz", "dynamic_modulus_Pa", "phase_angle_deg"})
                (void)m.values(col);
        } catch (const input_error& e) {
            throw input_error(viscodem::detail::concat(cfg.where(), ": measured_csv: ", e.what()));
        }
    }
    c.frequency = s.frequencies.front();
    c.validate();
    Config& sample = cfg.table("sample");
    if (sample.has("temperature_C"))
        throw input_error(
            viscodem::detail::concat(cfg.where(), ": ", sample.path("temperature_C"),
                                     " is not used by the study: give the temperatures in "
                                     "temperatures_C"));
    // The [sample] table is the prepared samples' fingerprint: how often a run checkpoints
    // must not make its samples another config's.
    if (sample.has("checkpoint"))
        throw input_error(viscodem::detail::concat(cfg.where(), ": ", sample.path("checkpoint"),
                                                   " belongs at the top level: give [checkpoint]"));
    if (sample.has("run_guard"))
        throw input_error(viscodem::detail::concat(cfg.where(), ": ", sample.path("run_guard"),
                                                   " belongs at the top level: give [run_guard]"));
    s.checkpoint = oilsand::read_checkpoint_options(cfg);
    c.guard = oilsand::read_run_guard(cfg); // the consolidations' too (below)
    s.sweep = cfg.has("samples");
    if (s.sweep) {
        s.samples = detail::read_sweep_samples(cfg, sample.as_toml(), base);
        sample.take_all(); // read through each sample above
    } else {
        s.samples.push_back({"", oilsand::read_run_config(sample, base),
                             detail::fnv1a_hex(sample.canonical_text())});
    }
    for (auto& each : s.samples) each.run.consolidation.guard = c.guard;
    s.sample = s.samples.front().run;
    cfg.finish();
    return s;
}

inline int available_threads() {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/// fn(0) ... fn(n - 1) on up to `threads` threads; the first exception is rethrown once all
/// have finished, so that the other cases still write their files.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
    std::exception_ptr first;
    std::mutex guard;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
    for (std::ptrdiff_t k = 0; k < std::ptrdiff_t(n); ++k) {
        try {
            fn(std::size_t(k));
        } catch (...) {
            std::lock_guard lock(guard);
            if (!first) first = std::current_exception();
        }
    }
    if (first) std::rethrow_exception(first);
}

struct Prepared {
    std::string sample; ///< its name in a sweep, else empty
    double temperature = 0.0;
    oilsand::BitumenCalibration calibration;
    oilsand::ConsolidationResult consolidation; ///< filled when prepared in this run
    SampleData state;
    double bridge_volume = 0.0;
    double bitumen_area_change = 0.0; ///< as built to consolidated (prepared_<T>C.toml)
    bool built = false;               ///< the sample was built in this run (fractions below known)
    viscodem::PhaseFractions drawn_fractions, map_fractions, particle_fractions;
    viscodem::PhaseFractions disc_fractions; ///< particles with the films' area left on the discs
    std::size_t water_film_pixels = 0;
};

/// What the test stage needs of the prepare stage beyond the sample file.
inline void write_prepared(const std::string& path, const oilsand::ConsolidationResult& r,
                           const std::string& sample_fingerprint) {
    std::ofstream out(path);
    out.precision(17);
    out << "# prepare stage of oil_sand_cyclic\n"
        << "bridge_volume_m3 = " << r.bridge_volume << "\n"
        << "sample_config = \"" << sample_fingerprint << "\"\n"
        << "steps = " << r.steps << "\n"
        << "converged = " << (r.converged ? "true" : "false") << "\n"
        << "time_step_s = " << r.time_step << "\n"
        << "dt_over_dt_crit = " << r.dt_over_dt_crit << "\n"
        << "mass_scaling_max = " << r.mass_scaling_max << "\n"
        << "wall_stress_Pa = [" << r.wall_stress.bottom << ", " << r.wall_stress.right << ", "
        << r.wall_stress.top << ", " << r.wall_stress.left << "]\n"
        << "mean_stress_from_contacts_Pa = " << r.contact_stress_tensor.mean() << "\n"
        << "consolidation_time_s = " << r.consolidation_time << "\n"
        << "creep_strain_over_relaxation_time = " << r.creep_strain << "\n"
        << "wall_seconds = " << r.wall_seconds << "\n"
        << "bitumen_area_change_consolidation = "
        << oilsand::relative_change(r.bitumen_area_built, r.bitumen_area_consolidated) << "\n";
}

/// The bitumen's area change over consolidation, as the prepare stage recorded it.
inline double read_bitumen_area_change(const std::string& path) {
    Config c = Config::load(path);
    const double v = c.get<double>("bitumen_area_change_consolidation");
    require_finite(path + ": bitumen_area_change_consolidation", v);
    return v;
}

inline double read_bridge_volume(const std::string& path, const std::string& sample_fingerprint) {
    if (!std::filesystem::exists(path))
        throw input_error("missing '" + path + "': run the prepare stage first (--stage prepare)");
    Config c = Config::load(path);
    const double v = c.get<double>("bridge_volume_m3");
    require_positive(path + ": bridge_volume_m3", v);
    const std::string saved = c.get_or<std::string>("sample_config", "");
    if (saved != sample_fingerprint)
        throw input_error("'" + path +
                          "' was prepared from another [sample] section than this config's: run "
                          "the prepare stage again (--stage prepare or all)");
    if (!c.get_or("converged", true))
        throw input_error("'" + path +
                          "': its consolidation did not converge; prepare again with a larger "
                          "[sample.consolidation] max_steps or a looser tolerance");
    return v;
}

struct CaseRow {
    std::string sample; ///< its name in a sweep, else empty
    double temperature = 0.0;
    oilsand::CyclicCase result;
    /// The signed relative change of the bitumen's area from as built to consolidated.
    double bitumen_area_change_consolidation = 0.0;
};

using oilsand::failed_checks;
using oilsand::strain_fit_residual;

inline std::string checks_text(const oilsand::CyclicCase& c) {
    const auto f = failed_checks(c);
    if (f.empty()) return "pass";
    std::string t = "**FAIL**: ";
    for (std::size_t k = 0; k < f.size(); ++k) t += (k ? "; " : "") + f[k];
    return t;
}

/// Mass fractions [%] of bitumen and water among the solids and liquids of area fractions f.
inline std::pair<double, double> mass_percent(const viscodem::PhaseFractions& f,
                                              const oilsand::OilSandParameters& m) {
    constexpr double water_density = 1000.0;
    const double total =
        f.quartz * m.quartz_density + f.bitumen * m.bitumen_density + f.water * water_density;
    if (!(total > 0.0)) return {0.0, 0.0};
    return {100.0 * f.bitumen * m.bitumen_density / total, 100.0 * f.water * water_density / total};
}

/// One case's lines in every output file and report.md table, rendered where the case ran (on
/// another MPI rank, it sends them to rank 0): every output then equals a one-process run's.
struct CaseRecord {
    std::string summary, checks, by_law, cycles;                // CSV lines, each ending '\n'
    std::string report_checks, report_results, report_contacts; // report.md table rows
    std::vector<std::string> warnings;                          // the failed checks, for stderr
};

/// The prepare stage's rows in report.md for one sample at one temperature.
struct PreparedRecord {
    std::string fractions, calibration;
};

namespace detail {
/// A CSV line as CsvWriter writes it: 12 significant digits, the sample's name first in a sweep.
inline std::string csv_line(const std::string& sample, const std::vector<double>& values) {
    std::ostringstream o;
    o.precision(12);
    if (!sample.empty()) o << sample << ",";
    for (std::size_t c = 0; c < values.size(); ++c) o << (c ? "," : "") << values[c];
    o << '\n';
    return o.str();
}
/// The first cell of a report.md row: the sample's, in a sweep.
inline std::string report_lead(const std::string& sample) {
    return sample.empty() ? std::string() : "| " + sample + " ";
}
} // namespace detail

inline std::vector<std::string> summary_columns() {
    return {"temperature_C",
            "frequency_Hz",
            "dynamic_modulus_Pa",
            "phase_angle_deg",
            "dynamic_modulus_lsq_Pa",
            "phase_angle_lsq_deg",
            "loop_area_J_per_m3",
            "dissipated_energy_J_per_m3",
            "cycles",
            "bitumen_area_change_consolidation",
            "bitumen_area_change_test"};
}
inline std::vector<std::string> checks_columns() {
    return {"temperature_C",
            "frequency_Hz",
            "mass_scaling",
            "mass_scaling_max",
            "platen_mass_kg",
            "time_step_s",
            "dt_over_dt_crit",
            "load_period_over_natural_period",
            "axial_stiffness_N_per_m",
            "inertia_ratio",
            "platen_work_J",
            "stored_plus_dissipated_J",
            "mass_rescaling_loss_J",
            "energy_balance_error",
            "mass_rescalings",
            "mass_scaling_final",
            "amplitude_stress_Pa",
            "strain_amplitude",
            "strain_second_harmonic",
            "strain_third_harmonic",
            "strain_fit_residual",
            "peak_phase_bound_deg",
            "loop_dissipation_mismatch",
            "drift_work_fraction",
            "failed_checks",
            "steps",
            "wall_s",
            "mpi_rank"};
}
inline std::vector<std::string> by_law_columns() {
    std::vector<std::string> law_columns{"temperature_C", "frequency_Hz"};
    for (const char* key : oilsand::rule::keys) {
        law_columns.push_back(std::string(key) + "_storage_modulus_Pa");
        law_columns.push_back(std::string(key) + "_loss_modulus_Pa");
    }
    return law_columns;
}
inline std::vector<std::string> cycles_columns() {
    return {"temperature_C",
            "frequency_Hz",
            "cycle",
            "dynamic_modulus_Pa",
            "dynamic_modulus_raw_Pa",
            "phase_angle_deg",
            "dynamic_modulus_lsq_Pa",
            "phase_angle_lsq_deg",
            "loop_area_J_per_m3",
            "loop_area_detrended_J_per_m3",
            "dissipated_energy_J_per_m3",
            "wall_work_J_per_m3",
            "strain_increment",
            "mean_strain"};
}

/// The CSV lines of case r, run on MPI rank `rank` (0 without MPI).
inline void render_case_csv(const CaseRow& r, int rank, CaseRecord& out) {
    const auto& c = r.result;
    const auto& s = c.summary;
    out.summary = detail::csv_line(
        r.sample,
        {r.temperature, c.frequency, s.peak_modulus_detrended.mean, s.peak_phase_deg.mean,
         s.lsq.modulus, s.lsq.phase_deg, s.work.mean, oilsand::mean_dissipated_per_cycle(c),
         double(s.cycles.size()), r.bitumen_area_change_consolidation,
         oilsand::relative_change(c.bitumen_area_start, c.bitumen_area_end)});
    out.checks = detail::csv_line(r.sample, {r.temperature,
                                             c.frequency,
                                             c.mass_scaling,
                                             c.mass_scaling_max,
                                             c.platen_mass,
                                             c.time_step,
                                             c.dt_over_dt_crit,
                                             c.load_period_over_natural,
                                             c.axial_stiffness,
                                             c.inertia_ratio,
                                             c.platen_work,
                                             c.stored_change + c.dissipated,
                                             c.rescaling_loss,
                                             c.energy_balance_error,
                                             double(c.mass_rescalings),
                                             c.mass_scaling_final,
                                             c.amplitude,
                                             s.lsq.strain.amplitude(),
                                             s.strain_distortion.second,
                                             s.strain_distortion.third,
                                             strain_fit_residual(s),
                                             oilsand::peak_phase_shift_bound_deg(s),
                                             oilsand::loop_dissipation_mismatch(c),
                                             oilsand::drift_work_fraction(c),
                                             double(failed_checks(c).size()),
                                             double(c.steps),
                                             c.wall_seconds,
                                             double(rank)});
    std::vector<double> law{r.temperature, c.frequency};
    for (const auto& e : c.modulus_by_rule) {
        law.push_back(e.real());
        law.push_back(e.imag());
    }
    out.by_law = detail::csv_line(r.sample, law);
    out.cycles.clear();
    for (const auto& y : s.cycles)
        out.cycles += detail::csv_line(
            r.sample, {r.temperature, c.frequency, double(y.index), y.peak.modulus_detrended,
                       y.peak.modulus, y.peak.phase_deg, y.lsq.modulus, y.lsq.phase_deg, y.work,
                       y.loop_area, c.dissipated_per_cycle[y.index], c.wall_work_per_cycle[y.index],
                       y.strain_increment, y.mean_strain});
}

/// summary.csv, checks.csv, moduli_by_contact.csv and cycles.csv of the cases, in case order.
inline void write_summary(const std::string& dir, const Study& study,
                          const std::vector<CaseRecord>& cases) {
    const auto write = [&](const std::string& name, std::vector<std::string> columns,
                           std::string CaseRecord::*lines) {
        if (study.sweep) columns.insert(columns.begin(), "sample");
        const std::string path = dir + name;
        std::ofstream out(path, std::ios::binary);
        for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
        out << '\n';
        for (const CaseRecord& r : cases) out << r.*lines;
        out.flush();
        if (!out) throw input_error(viscodem::detail::concat("cannot write '", path, "'"));
    };
    write("summary.csv", summary_columns(), &CaseRecord::summary);
    write("checks.csv", checks_columns(), &CaseRecord::checks);
    write("moduli_by_contact.csv", by_law_columns(), &CaseRecord::by_law);
    write("cycles.csv", cycles_columns(), &CaseRecord::cycles);
}

/// What rank 0 holds of the whole study when it writes the outputs: the calibration per
/// temperature, each sample's size, and the records of the prepare stage (per sample and
/// temperature) and of the cases (per sample, temperature and frequency), in that order.
struct StudyResults {
    std::vector<oilsand::BitumenCalibration> calibrations;
    std::vector<std::pair<std::size_t, std::size_t>> sample_sizes; ///< bodies, particles
    std::vector<PreparedRecord> prepared;
    std::vector<CaseRecord> cases;
};

inline std::string quartz_stiffness_text(const Study& study,
                                         const std::vector<oilsand::BitumenCalibration>& cals) {
    std::ostringstream t;
    t.precision(3);
    for (std::size_t k = 0; k < cals.size(); ++k) {
        auto m = study.sample.model;
        m.temperature_C = study.temperatures[k];
        t << oilsand::resolved(m, cals[k]).quartz_normal_stiffness << " N/m at "
          << study.temperatures[k] << " degC; ";
    }
    return t.str();
}

/// Which digital sample rc is, and its size (bodies, particles; none when 0).
inline std::string sample_text(const oilsand::RunConfig& rc,
                               std::pair<std::size_t, std::size_t> size) {
    std::ostringstream t;
    if (!rc.psd_csv.empty()) {
        t << "from the sieve curve " << std::filesystem::path(rc.psd_csv).filename().string()
          << " (";
        if (rc.psd.shapes.count > 0)
            t << "grains of " << rc.psd.shapes.count << " random outlines, shape seed "
              << rc.psd.shapes.seed;
        else
            t << "round grains";
        t << ", seed " << rc.psd.seed << ")";
    } else {
        t << "micrograph " << std::filesystem::path(rc.image_png).filename().string();
    }
    if (rc.psd_csv.empty() && rc.quick)
        t << " (centre 300 x 225 px)";
    else if (rc.psd_csv.empty() && rc.micrograph.crop_width > 0)
        t << " (crop " << rc.micrograph.crop_width << " x " << rc.micrograph.crop_height
          << " px at " << rc.micrograph.crop_x << ", " << rc.micrograph.crop_y << ")";
    if (size.first > 0)
        t << ": " << size.first << " bodies, " << size.second
          << " particles (quartz pebbles and bitumen discs)";
    return t.str();
}

/// Which digital sample the study ran on, and its size; in a sweep, each.
inline std::string sample_text(const Study& study,
                               const std::vector<std::pair<std::size_t, std::size_t>>& sizes) {
    std::string t;
    for (std::size_t k = 0; k < study.samples.size(); ++k) {
        if (study.sweep) t += (k ? "; " : "") + study.samples[k].name + ": ";
        t += sample_text(study.samples[k].run,
                         k < sizes.size() ? sizes[k] : std::pair<std::size_t, std::size_t>{});
    }
    return t;
}

/// The load amplitude of each temperature, as the report lists it.
inline std::string amplitudes_text(const Study& study) {
    std::ostringstream t;
    t.precision(3);
    for (std::size_t k = 0; k < study.temperatures.size(); ++k)
        t << (k ? "; " : "") << study.amplitudes[k] << " Pa at " << study.temperatures[k]
          << " degC";
    return t.str();
}

/// The prepare stage's rows of report.md for p.
inline PreparedRecord render_prepared(const Study& study, const Prepared& p) {
    PreparedRecord out;
    const auto& m = study.sample.model;
    const std::string lead = detail::report_lead(p.sample);
    std::ostringstream o;
    o.precision(4);
    if (!p.built) {
        o << lead << "| " << p.temperature
          << " | sample of an earlier prepare stage | | | | | | |\n";
    } else {
        if (p.water_film_pixels > 0) {
            const auto& f = p.drawn_fractions;
            const auto [b, w] = mass_percent(f, m);
            o << lead << "| " << p.temperature << " | image | " << f.quartz << " | " << f.bitumen
              << " | " << f.water << " | " << f.air << " | " << b << " | " << w << " |\n";
        }
        std::vector<std::pair<const char*, viscodem::PhaseFractions>> fraction_rows{
            {p.water_film_pixels > 0 ? "map with films" : "map", p.map_fractions},
            {"particles", p.particle_fractions}};
        if (p.water_film_pixels > 0) fraction_rows.push_back({"discs as placed", p.disc_fractions});
        for (const auto& [what, f] : fraction_rows) {
            const auto [b, w] = mass_percent(f, m);
            o << lead << "| " << p.temperature << " | " << what << " | " << f.quartz << " | "
              << f.bitumen << " | " << f.water << " | " << f.air << " | " << b << " | " << w
              << " |\n";
        }
    }
    out.fractions = o.str();
    o.str("");
    const auto& f = p.calibration.fit;
    const auto& r = p.consolidation;
    const oilsand::BitumenTimes times = oilsand::bitumen_times(p.calibration);
    o << lead << "| " << p.temperature << " | "
      << (p.calibration.source == calibrate::BurgersSource::isotherm ? "its isotherm"
                                                                     : "master curve")
      << " | " << f.shear.maxwell_stiffness << " | " << f.shear.maxwell_viscosity << " | "
      << f.shear.kelvin_stiffness << " | " << f.shear.kelvin_viscosity << " | "
      << f.max_relative_error << " | " << times.maxwell << ", " << times.relaxation << " | "
      << p.bridge_volume << " | ";
    if (p.built)
        o << (r.converged ? "converged" : "**NOT converged**") << " in " << r.steps << " steps, "
          << r.consolidation_time << " s, creep " << r.creep_strain << " over the last tau_R | "
          << r.wall_stress.bottom << ", " << r.wall_stress.right << ", " << r.wall_stress.top
          << ", " << r.wall_stress.left << " | " << r.dt_over_dt_crit << " |\n";
    else
        o << "earlier prepare stage (prepared_" << tag(p.sample, p.temperature) << ".toml) | | |\n";
    out.calibration = o.str();
    return out;
}

/// Every line case r adds to the outputs, run on MPI rank `rank` (0 without MPI).
inline CaseRecord render_case(const CaseRow& r, int rank) {
    CaseRecord out;
    render_case_csv(r, rank, out);
    const std::string lead = detail::report_lead(r.sample);
    const auto& c = r.result;
    const auto& s = c.summary;
    std::ostringstream o;
    o.precision(4);
    o << lead << "| " << r.temperature << " | " << c.frequency << " | " << c.mass_scaling << " | "
      << c.platen_mass << " | " << c.time_step << " | " << c.dt_over_dt_crit << " | "
      << c.axial_stiffness << " | " << c.load_period_over_natural << " | " << c.inertia_ratio
      << " | " << c.platen_work << " | " << c.stored_change + c.dissipated << " | "
      << c.energy_balance_error << " | " << c.mass_rescalings << " | " << c.mass_scaling_final
      << " | " << c.steps << " | " << c.wall_seconds << " | " << checks_text(c) << " |\n";
    out.report_checks = o.str();
    o.str("");
    o << lead << "| " << r.temperature << " | " << c.frequency << " | "
      << s.peak_modulus_detrended.mean << " | " << s.peak_phase_deg.mean << " | " << s.lsq.modulus
      << " | " << s.lsq.phase_deg << " | " << s.work.mean << " | "
      << oilsand::mean_dissipated_per_cycle(c) << " | " << s.strain_increment.mean << " | "
      << (s.cycles.empty() ? 0.0 : s.cycles.front().strain_increment) << " | "
      << s.lsq.strain.amplitude() << " | " << 100.0 * s.strain_distortion.second << ", "
      << 100.0 * s.strain_distortion.third << " | " << strain_fit_residual(s) << " | "
      << oilsand::peak_phase_shift_bound_deg(s) << " |\n";
    out.report_results = o.str();
    o.str("");
    namespace rule = oilsand::rule;
    const auto& law = c.modulus_by_rule;
    std::complex<double> grains{}, bitumen{};
    for (std::size_t k : rule::grains) grains += law[k];
    for (std::size_t k : rule::binder) bitumen += law[k];
    const std::complex<double> walls = law[rule::wall], sum = grains + bitumen + walls;
    const auto shares = [&](double (*part)(const std::complex<double>&)) {
        std::ostringstream t;
        t.precision(3);
        t << 100.0 * part(grains) / part(sum) << ", " << 100.0 * part(bitumen) / part(sum) << ", "
          << 100.0 * part(walls) / part(sum);
        return t.str();
    };
    o << lead << "| " << r.temperature << " | " << c.frequency << " | "
      << shares([](const std::complex<double>& z) { return z.real(); }) << " | "
      << shares([](const std::complex<double>& z) { return z.imag(); }) << " | "
      << std::arg(sum) * 180.0 / std::numbers::pi << " | " << std::abs(sum) / s.lsq.modulus
      << " |\n";
    out.report_contacts = o.str();
    const std::string where =
        (r.sample.empty() ? std::string() : r.sample + ", ") +
        viscodem::detail::concat(r.temperature, " degC, ", c.frequency, " Hz: ");
    for (const std::string& f : failed_checks(c)) out.warnings.push_back(where + f);
    return out;
}

inline void write_report(const std::string& path, const Study& study, const StudyResults& results,
                         double seconds) {
    std::ofstream o(path);
    o.precision(4);
    const auto& m = study.sample.model;
    // A sweep's tables lead with the sample.
    const std::string sweep_head = study.sweep ? "| sample " : "";
    const std::string sweep_rule = study.sweep ? "|---" : "";
    o << "# Oil-sand cyclic compression: report\n\n"
      << "All inputs are **SYNTHETIC** (data/README.md): the bitumen G', G'' data, the "
         "micrograph and the sieve curve. No measured oil-sand |E*| or phase angle is shipped"
      << (study.measured_csv.empty() ? "; none was given"
                                     : "; measured values: " + study.measured_csv)
      << ".\n\nWall time of this run: " << seconds << " s.\n\n"
      << "## Parameters and their sources\n\n| parameter | value | source |\n|---|---|---|\n"
      << "| sample | " << sample_text(study, results.sample_sizes)
      << " | input (the shipped ones are SYNTHETIC, data/README.md) |\n"
      << "| quartz k_n | " << quartz_stiffness_text(study, results.calibrations) << " | "
      << (m.quartz_normal_stiffness > 0.0
              ? std::string("one value at every temperature: ASSUMED (a tenth of the quartz "
                            "rod E t), or the config's quartz.normal_stiffness_N_per_m")
              : std::string("the quartz rod E t at every temperature (E UNCONFIRMED)"))
      << " |\n"
      << "| bitumen bulk modulus K_b (excluded volume: contacts resist compaction past their "
         "as-built overlap) | "
      << m.bitumen_bulk_modulus
      << " Pa | numerical: a tenth of bitumen's ~2 GPa (ASSUMED, 1-3 GPa of heavy oils and "
         "binders) |\n"
      << "| squeeze films between grains meeting through bitumen | "
      << (m.films ? viscodem::detail::concat("on: min gap ", m.film_min_gap, " m, cutoff ",
                                             m.film_cutoff_ratio,
                                             " R*; the fitted shear Burgers element")
                  : std::string("off"))
      << " | ASSUMED (min gap: roughness of quartz grains) |\n"
      << "| quartz E, Poisson ratio (series spring of bitumen-quartz contacts) | "
      << m.quartz_young_modulus << " Pa, " << m.quartz_poisson_ratio << " | standard, "
      << "UNCONFIRMED (docs/parameters.md) |\n"
      << "| quartz k_n/k_t | " << m.quartz_stiffness_ratio << " | ASSUMED |\n"
      << "| quartz friction | " << m.quartz_friction << " | ASSUMED |\n"
      << "| quartz damping ratio | " << m.quartz_damping_ratio << " | ASSUMED |\n"
      << "| wall k_n | "
      << (m.wall_normal_stiffness > 0.0 ? viscodem::detail::concat(m.wall_normal_stiffness, " N/m")
                                        : std::string("as quartz"))
      << ", damping ratio " << m.wall_damping_ratio << ", frictionless | "
      << (m.wall_normal_stiffness > 0.0 ? "config" : "ASSUMED") << " |\n"
      << "| quartz density | " << m.quartz_density << " kg/m3 | standard |\n"
      << "| bitumen density | " << m.bitumen_density << " kg/m3 | AGS Rep. 57 |\n"
      << "| bitumen Burgers G1, eta1, G2, eta2 | per temperature below | fitted to SYNTHETIC DSR "
         "data "
      << std::filesystem::path(m.dsr_csv).filename().string()
      << " (an isotherm's own fit at "
         "its temperature, between isotherms the master curve with the "
      << (m.shift ? calibrate::name(*m.shift) : "best-fitting closed-form") << " shift, reference "
      << (m.reference_temperature_C ? viscodem::detail::concat(*m.reference_temperature_C, " degC")
                                    : std::string("the mid-range isotherm"))
      << ", window " << m.window.lo_rad_s << "-" << m.window.hi_rad_s << " rad/s), "
      << (m.burgers_scheme == BurgersScheme::exact ? "exact" : "central") << " Burgers update |\n"
      << "| bitumen disc radius | " << m.bitumen_disc_radius << " m | ASSUMED (resolution) |\n"
      << "| bitumen Poisson ratio | " << m.bitumen_poisson_ratio << " | ASSUMED |\n"
      << "| bitumen friction, bond gap | " << m.bitumen_friction << ", " << m.bond_gap_ratio
      << " R | ASSUMED |\n"
      << "| water surface tension, contact angle | " << m.surface_tension << " N/m, "
      << m.contact_angle_deg << " deg | standard, ASSUMED |\n"
      << "| water bridge depth (out of plane) | " << m.bridge_depth << " m | ASSUMED |\n"
      << "| thickness t | " << m.thickness << " m | ASSUMED (PFC2D unit thickness) |\n"
      << "| consolidation stress | " << study.sample.consolidation.target_stress
      << " Pa | ASSUMED |\n"
      << "| consolidation: control, local damping, wall tolerance, duration, creep | "
      << (study.sample.consolidation.control == oilsand::WallControl::platens ? "platens" : "servo")
      << ", " << study.sample.consolidation.local_damping << ", "
      << study.sample.consolidation.tolerance << ", at least "
      << study.sample.consolidation.relaxation_times
      << " bitumen relaxation times tau_R, box strains changed by at most "
      << study.sample.consolidation.creep_tolerance
      << " over the last tau_R | ASSUMED (PFC local damping 0.7) |\n"
      << "| seating stress | " << study.cyclic.seating_stress << " Pa | ASSUMED |\n"
      << "| amplitude sigma_0 | " << amplitudes_text(study)
      << " | ASSUMED, in the linear range (docs/oil-sand.md) |\n"
      << "| cycles (skipped), samples per cycle | " << study.cyclic.cycles << " ("
      << study.cyclic.skip_cycles << "), " << study.cyclic.samples_per_cycle << " | config |\n"
      << "| peak times: least-squares parabola over +- | " << study.cyclic.peak_half_window
      << " of a period around the largest sample (0: three samples) | config |\n"
      << "| time step safety dt/dt_crit, load period / natural period | "
      << study.cyclic.safety_factor << ", " << study.cyclic.quasi_static_ratio << " | config |\n"
      << "| mass scaling multiplier, platen mass | "
      << (study.cyclic.mass_scaling > 0.0 ? viscodem::detail::concat(study.cyclic.mass_scaling)
                                          : std::string("automatic"))
      << ", "
      << (study.cyclic.platen_mass > 0.0 ? viscodem::detail::concat(study.cyclic.platen_mass, " kg")
                                         : std::string("automatic"))
      << " | config |\n\n";
    o << "## Sample phase fractions\n\nBy area; mass percentages of bitumen and water over "
         "quartz + bitumen + water, against the study's 14.5 % and 2.2 % (docs/parameters.md). The "
         "image is the (cropped or drawn) phase map as read; where [sample.micrograph] "
         "water_mass_fraction asks for more water than the image resolves, water films are "
         "laid on grains (ASSUMED: connate water is a film about 10 nm thick, far below a "
         "pixel): they wet the grains and carry water to the bridges but take no room from the "
         "bitumen discs, so their area is booked as water out of the bitumen beside them (map "
         "with films). The particles are what the DEM sample holds (water: its pixels, carried "
         "by bridges), with the films booked the same way; 'discs as placed' leaves the films' "
         "area on the bitumen discs, whose mass the DEM integrates: the bitumen discs are the "
         "bitumen and the films between them and the grains.\n\n"
      << sweep_head << "| T [degC] | of | quartz | bitumen | water | air | bitumen [% mass] | "
      << "water [% mass] |\n"
      << sweep_rule << "|---|---|---|---|---|---|---|---|\n";
    for (const PreparedRecord& p : results.prepared) o << p.fractions;
    o << "\n";
    o << "## Bitumen calibration and consolidation per temperature\n\n"
      << sweep_head
      << "| T [degC] | fit to | G1 [Pa] | eta1 [Pa s] | G2 [Pa] | eta2 [Pa s] | fit max rel. "
         "error | tau_M, tau_R [s] | bridge volume [m3] | consolidation | wall stresses bottom, "
         "right, top, left [Pa] | dt/dt_crit |\n"
      << sweep_rule << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const PreparedRecord& p : results.prepared) o << p.calibration;
    if (!results.calibrations.empty()) {
        const auto& set = results.calibrations.front().masters;
        o << "\nMaster curve at " << set.reference_temperature_C
          << " degC, rms log residual per shift form:";
        for (const auto& mc : set.fits)
            o << " " << calibrate::name(mc.shift.form) << " " << mc.rms_log_residual;
        o << "; used between isotherms: "
          << calibrate::name(results.calibrations.front().master.shift.form) << ".\n";
    }
    o << "\ntau_M: Maxwell time C_m / K_m of the bitumen-quartz normal contact; tau_R: its "
         "slower relaxation time 1 / r1, which sets the consolidation's length ("
      << study.sample.consolidation.relaxation_times << " x tau_R at least).\n";
    o << "\n## Cases: quasi-static check, time step, energy\n\n"
      << "Mass scaling is chosen per case so that the load period is "
      << study.cyclic.quasi_static_ratio
      << " x the sample's lowest natural period, estimated as the quarter-wave period "
         "4 sqrt(M' / K) of a column with K the contact network's axial stiffness against the "
         "platen at the load frequency (a static solve); "
         "the inertia ratio is the largest net body force sum m a over the force amplitude. "
         "Bodies whose critical step falls below dt / safety when contacts form during the test "
         "are made heavier at the neighbour rebuild (momentum kept, the kinetic energy removed "
         "booked in the energy balance): the rescalings and the mass scaling at the end are "
         "listed.\n\n"
      << sweep_head
      << "| T [degC] | f [Hz] | mass scaling | platen mass [kg] | dt [s] | dt/dt_crit | K [N/m] "
         "| T_load/T_n | inertia ratio | platen work [J] | stored + dissipated [J] | energy error "
         "| mass rescalings | mass scaling at end | steps | wall [s] | checks |\n"
      << sweep_rule << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const CaseRecord& r : results.cases) o << r.report_checks;
    o << "\nChecks: inertia ratio < 0.05 (quasi-static), energy error < 0.02, strain fit "
         "residual < 0.2 (a steady sinusoidal response), strain second harmonic < 3 % of the "
         "fundamental (the linear range), the walls' work (the loop work, and the side platens' "
         "with "
         "servo side walls) and contact dissipation per cycle within "
         "10 % (a steady cyclic state: a sample that still compacts stores part of its work, and "
         "checks.csv's drift_work_fraction is the share of the loop work that went into the "
         "strain the cycles leave behind), 0 < phi_lsq < 90 deg, and the peak phase within the "
         "bound that the strain's harmonics allow (+ 0.5 deg) of phi_lsq; a case that fails one "
         "is reported, not a material property.\n";
    o << "\n## Results\n\n"
      << sweep_head
      << "| T [degC] | f [Hz] | abs(E*) peak [Pa] | phi peak [deg] | abs(E*) lsq "
         "[Pa] | "
         "phi lsq [deg] | loop work [J/m3] | dissipated [J/m3] | strain per cycle | strain in "
         "the first cycle | strain amplitude | strain 2nd, 3rd harmonic [%] | strain fit "
         "residual | peak phase bound [deg] |\n"
      << sweep_rule << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const CaseRecord& r : results.cases) o << r.report_results;
    o << "\nStrain fit residual: rms residual of the strain's sinusoid-plus-drift fit over its "
         "amplitude (0 for a linear viscoelastic response); the peak lag sees every harmonic, the "
         "fitted phase only the fundamental, so the two phase angles part as it grows. Peak phase "
         "bound: how far they may part, 2 e / sqrt(1 - 16 e^2) rad with e = sqrt(2) x the "
         "residual, all of it taken as a second harmonic (the worst case for one). Strain "
         "harmonics: amplitudes of the strain's second and third harmonics over its fundamental "
         "(a harmonic n of relative amplitude e moves the peak lag by up to n e rad); the "
         "amplitude sigma_0 is in the linear range when they are small and |E*| does not change "
         "with it.\n";
    o << "\n## Which contacts carry the cyclic load\n\n"
         "Each contact law's Love-Weber vertical stress, fitted over the measured cycles against "
         "the platen strain as the platen stress is, gives its part of the complex modulus, "
         "E' + i E'' (moduli_by_contact.csv, per law). Shares of the sum over the laws: grain "
         "contacts (quartz pebbles, dry or wet: linear), bitumen (Burgers, with quartz or wet "
         "quartz) and the walls (linear; the boundary pebbles' half branches). The sum against "
         "the platen's fit checks the split. A share of E'' is the lag of the stress a law "
         "carries, not its dissipation: an elastic contact in series with bitumen carries the "
         "bitumen's phase.\n\n"
      << sweep_head
      << "| T [degC] | f [Hz] | E' grains, bitumen, walls [%] | E'' grains, bitumen, walls [%] "
         "| phi of the sum [deg] | abs(sum) / abs(E*) lsq |\n"
      << sweep_rule << "|---|---|---|---|---|---|\n";
    for (const CaseRecord& r : results.cases) o << r.report_contacts;
    o << "\n## Files\n\n"
         "Every CSV is plain: one header line with units, data below.\n\n"
         "- summary.csv: one row per case; bitumen parameters fitted to SYNTHETIC DSR data "
         "(data/README.md); compression positive; dynamic_modulus_Pa and phase_angle_deg by the "
         "peak method on the detrended cycle, *_lsq by a sinusoid with drift fitted over the "
         "cycles "
         "after the skipped ones; loop area = the integral of stress d(strain) per cycle.\n"
         "- checks.csv: the quasi-static, time-step and energy checks of each case; failed_checks "
         "counts the failed ones.\n"
         "- moduli_by_contact.csv: E' and E'' of each contact law, its Love-Weber vertical stress "
         "fitted over the measured cycles against the platen strain; they add up to the "
         "contacts' complex modulus.\n"
         "- history_<T>C_<f>Hz.csv, consolidation_<T>C.csv, cycles.csv: time histories "
         "(compression positive).\n\n"
         "Figures: strain_response.png, modulus_phase.png, hysteresis.png, "
         "hysteresis_detrended.png (plot.py).\n";
}

} // namespace flagship
