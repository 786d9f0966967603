// Dynamic modulus and phase from sampled cyclic records (measure/dynamic.hpp) against signals
// whose |E*|, phi, drift and loop area are known exactly: a linear-viscoelastic sinusoid with
// drift, an ellipse, and the exact response of a Burgers element to a haversine stress.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/measure/dynamic.hpp"

using namespace viscodem;
using std::numbers::pi;

namespace {

struct Record {
    std::vector<double> t, stress, strain;
};

/// n samples per cycle over `cycles` cycles, t_i = t0 + (i + offset) / (f n), the last one at or
/// just past the end of the last cycle.
Record sample(double f, std::size_t per_cycle, std::size_t cycles, double t0, double offset,
              const std::function<double(double)>& stress,
              const std::function<double(double)>& strain) {
    Record r;
    const double h = 1.0 / (f * double(per_cycle));
    for (std::size_t i = 0;; ++i) {
        const double t = t0 + (double(i) + offset) * h;
        if (t > t0 + double(cycles) / f + 0.5 * h) break;
        r.t.push_back(t);
        r.stress.push_back(stress(t - t0));
        r.strain.push_back(strain(t - t0));
    }
    return r;
}

dynamic::Summary analyse(const Record& r, const dynamic::Options& o) {
    return dynamic::analyse(r.t, r.stress, r.strain, o);
}

// A linear-viscoelastic material under a haversine: the strain is the stress's periodic part
// divided by |E*| and delayed by phi, on top of an offset and a linear creep drift.
struct LinearCase {
    double f = 5.0;         // [Hz]
    double sigma_c = 5.0e3; // [Pa]
    double sigma_0 = 1.0e5; // [Pa]
    double modulus = 2.0e8; // |E*| [Pa]
    double phase = 23.7;    // [deg]
    double eps_c = 3.0e-5;  // offset [-]
    double drift = 5.0e-4;  // [1/s]: 1e-4 per cycle, 40 % of the strain amplitude
    double omega() const { return 2.0 * pi * f; }
    double strain_amplitude() const { return 0.5 * sigma_0 / modulus; }
    double stress(double tau) const {
        return sigma_c + 0.5 * sigma_0 * (1.0 - std::cos(omega() * tau));
    }
    double strain(double tau) const {
        return eps_c + drift * tau +
               strain_amplitude() * (1.0 - std::cos(omega() * tau - phase * pi / 180.0));
    }
    Record record(std::size_t per_cycle, std::size_t cycles, double t0, double offset) const {
        return sample(
            f, per_cycle, cycles, t0, offset, [this](double t) { return stress(t); },
            [this](double t) { return strain(t); });
    }
};

/// Adds normal noise of `relative` times the stress and strain amplitudes of c to r.
void add_noise(Record& r, const LinearCase& c, double relative, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (std::size_t i = 0; i < r.t.size(); ++i) {
        r.stress[i] += relative * 0.5 * c.sigma_0 * noise(rng);
        r.strain[i] += relative * c.strain_amplitude() * noise(rng);
    }
}

} // namespace

TEST_CASE("linear viscoelastic haversine with drift: LSQ exact, peak method to 0.5 % / 0.2 deg") {
    const LinearCase c;
    const double t0 = 1.25; // the pulse train starts after consolidation
    const Record r = c.record(200, 8, t0, 0.0);
    const auto s = analyse(r, {.frequency = c.f, .start_time = t0, .skip = 2});
    REQUIRE(s.cycles.size() == 8);

    // The model is exact for this signal: only round-off remains.
    CHECK(s.lsq.modulus == rel_approx(c.modulus).epsilon(1e-9));
    CHECK(std::fabs(s.lsq.phase_deg - c.phase) < 1e-7);
    CHECK(s.lsq.strain.drift == rel_approx(c.drift).epsilon(1e-9));
    CHECK(std::fabs(s.lsq.stress.drift) < 1e-9 * c.sigma_0 * c.f);
    CHECK(s.lsq.strain.offset == rel_approx(c.eps_c + c.strain_amplitude()).epsilon(1e-9));
    CHECK(s.lsq.samples == 6 * 200);
    for (const auto& m : s.cycles) {
        CAPTURE(m.index);
        CHECK(m.samples == 200);
        CHECK(m.lsq.modulus == rel_approx(c.modulus).epsilon(1e-9));
        CHECK(std::fabs(m.lsq.phase_deg - c.phase) < 1e-7);
        CHECK(m.lsq.strain.drift == rel_approx(c.drift).epsilon(1e-9));
        // The drift moves the raw strain maximum by asin(drift / (w eps_a)) = 3.7 deg past the
        // true peak here (and to the cycle end once drift > w eps_a): the detrended peak is what
        // recovers phi.
        CHECK(m.peak.modulus_detrended == rel_approx(c.modulus).epsilon(5e-3));
        CHECK(std::fabs(m.peak.phase_deg - c.phase) < 0.2);
        CHECK(m.strain_increment == rel_approx(c.drift / c.f).epsilon(1e-9));
        // Trapezoid mean of a sampled full period of cos is exactly 0; of the drift, exact.
        const double tau_mid = 0.5 * (m.t_start + m.t_end) - t0;
        CHECK(m.mean_strain ==
              rel_approx(c.eps_c + c.drift * tau_mid + c.strain_amplitude()).epsilon(1e-9));
        CHECK(m.mean_stress == rel_approx(c.sigma_c + 0.5 * c.sigma_0).epsilon(1e-9));
    }
    CHECK(s.peak_modulus_detrended.mean == rel_approx(c.modulus).epsilon(5e-3));
    CHECK(std::fabs(s.peak_phase_deg.mean - c.phase) < 0.2);
    CHECK(s.cycle_lsq_modulus.mean == rel_approx(c.modulus).epsilon(1e-9));
    CHECK(s.strain_increment.mean == rel_approx(c.drift / c.f).epsilon(1e-9));
    // The paper's raw range: the sample extremes themselves, so the drift inside the cycle
    // widens the strain range, by at most drift / f: biased low, reported, not the one to trust.
    for (const auto& m : s.cycles) {
        double s_lo = 1e300, s_hi = -1e300, e_lo = 1e300, e_hi = -1e300;
        for (std::size_t i = 0; i < r.t.size(); ++i)
            if (r.t[i] >= m.t_start - 1e-12 && r.t[i] < m.t_end - 1e-12) {
                s_lo = std::min(s_lo, r.stress[i]);
                s_hi = std::max(s_hi, r.stress[i]);
                e_lo = std::min(e_lo, r.strain[i]);
                e_hi = std::max(e_hi, r.strain[i]);
            }
        CHECK(m.peak.modulus == rel_approx((s_hi - s_lo) / (e_hi - e_lo)).epsilon(1e-12));
    }
    CHECK(s.peak_modulus.mean < c.modulus);
    CHECK(s.peak_modulus.mean > c.sigma_0 / (2.0 * c.strain_amplitude() + c.drift / c.f));
}

TEST_CASE("peak method without drift: raw and detrended ranges agree to 0.5 %") {
    LinearCase c;
    c.drift = 0.0;
    const Record r = c.record(200, 5, 0.0, 0.0);
    const auto s = analyse(r, {.frequency = c.f, .skip = 1});
    CHECK(s.peak_modulus.mean == rel_approx(c.modulus).epsilon(5e-3));
    CHECK(s.peak_modulus_detrended.mean == rel_approx(c.modulus).epsilon(5e-3));
    CHECK(std::fabs(s.peak_phase_deg.mean - c.phase) < 0.2);
}

TEST_CASE("sub-sample peak: phi is not quantised at 100 samples per cycle on a shifted grid") {
    LinearCase c;
    c.phase = 17.3; // between the 3.6 deg steps of 100 samples per cycle
    // Samples fall between the cycle boundaries, so the chord uses interpolated end values.
    const Record r = c.record(100, 6, 0.0, -0.63);
    const auto s = analyse(r, {.frequency = c.f, .skip = 1});
    REQUIRE(s.cycles.size() == 6);
    MESSAGE("100 samples/cycle, shifted grid: peak phi err ", s.peak_phase_deg.mean - c.phase,
            " deg (spread ", s.peak_phase_deg.std_dev, "), |E*| rel err ",
            s.peak_modulus_detrended.mean / c.modulus - 1.0);
    for (std::size_t k = 1; k < s.cycles.size(); ++k) {
        const auto& m = s.cycles[k];
        CAPTURE(k);
        CHECK(std::fabs(m.peak.phase_deg - c.phase) < 0.2);
        CHECK(m.peak.modulus_detrended == rel_approx(c.modulus).epsilon(5e-3));
        // Without the parabola the lag is a whole number of samples.
        const double quantised =
            std::round((m.peak.strain_peak_time - m.peak.stress_peak_time) * c.f * 100.0) * 3.6;
        CHECK(std::fabs(m.peak.phase_deg - quantised) > 0.2);
    }
    CHECK(s.lsq.modulus == rel_approx(c.modulus).epsilon(1e-9));
    CHECK(std::fabs(s.lsq.phase_deg - c.phase) < 1e-7);
}

TEST_CASE("1 % noise: LSQ within 1 %") {
    const LinearCase c;
    Record r = c.record(200, 12, 0.0, 0.0);
    add_noise(r, c, 0.01, 20240607);
    const auto s = analyse(r, {.frequency = c.f, .skip = 2});
    MESSAGE("1 % noise: LSQ |E*| rel err ", s.lsq.modulus / c.modulus - 1.0, ", phi err ",
            s.lsq.phase_deg - c.phase, " deg; peak |E*| ",
            s.peak_modulus_detrended.mean / c.modulus - 1.0, ", phi ",
            s.peak_phase_deg.mean - c.phase, " deg");
    CHECK(s.lsq.modulus == rel_approx(c.modulus).epsilon(0.01));
    CHECK(s.lsq.phase_deg == rel_approx(c.phase).epsilon(0.01));
    CHECK(s.lsq.strain.drift == rel_approx(c.drift).epsilon(0.01));
    // The residual is the noise itself.
    CHECK(s.lsq.strain.rms_residual == rel_approx(0.01 * c.strain_amplitude()).epsilon(0.1));
    for (std::size_t k = 2; k < s.cycles.size(); ++k) {
        CAPTURE(k);
        CHECK(s.cycles[k].lsq.modulus == rel_approx(c.modulus).epsilon(0.01));
    }
}

TEST_CASE("distortion: the second and third harmonics of a strain, none in a sinusoid") {
    const LinearCase c;
    const double t0 = 0.4;
    // A clean sinusoid with drift: nothing but round-off.
    const auto clean = analyse(c.record(100, 5, t0, 0.0), {.frequency = c.f, .start_time = t0});
    CHECK(clean.strain_distortion.second < 1e-10);
    CHECK(clean.strain_distortion.third < 1e-10);
    CHECK(clean.stress_distortion.second < 1e-10);
    // Harmonics 2 and 3 at 4 % and 1.5 % of the fundamental, at phases of their own: the fit
    // holds every term of the signal, so it recovers them to round-off.
    const double e2 = 0.04, e3 = 0.015;
    const Record r = sample(
        c.f, 100, 5, t0, 0.0, [&](double t) { return c.stress(t); },
        [&](double t) {
            const double a = c.strain_amplitude(), w = c.omega();
            return c.strain(t) + e2 * a * std::cos(2.0 * w * t + 1.1) +
                   e3 * a * std::sin(3.0 * w * t - 0.4);
        });
    const auto s = analyse(r, {.frequency = c.f, .start_time = t0});
    CHECK(s.strain_distortion.second == rel_approx(e2).epsilon(1e-8));
    CHECK(s.strain_distortion.third == rel_approx(e3).epsilon(1e-8));
    CHECK(s.stress_distortion.second < 1e-10);
    // The one-harmonic fit moves a little: over whole cycles a sine correlates with the drift
    // column (t sin(k w t) does not average out), so the harmonics tilt the drift and the
    // fundamental with it (0.048 deg here).
    CHECK(std::fabs(s.lsq.phase_deg - c.phase) < 0.1);
}

TEST_CASE("window_vertex: sub-sample peak, record ends, few samples, no maximum") {
    using dynamic::detail::window_vertex;
    const double period = 1.0, h = period / 200.0, half = period / 12.0;
    std::vector<double> t;
    for (int i = 0; i <= 200; ++i) t.push_back(i * h);
    const std::span<const double> ts(t);
    const auto largest = [&](const auto& y) {
        std::size_t m = 0;
        for (std::size_t i = 1; i < t.size(); ++i)
            if (y(i) > y(m)) m = i;
        return m;
    };
    // A clean cosine peaking between samples: the window's vertex is off by about
    // 0.03 (w half)^2 of the offset from the centre sample (header of dynamic.hpp), here
    // 8e-3 of at most half a sample.
    for (const double frac : {0.1, 0.37, 0.5, 0.81}) {
        const double tp = 0.4 + frac * h;
        const auto y = [&](std::size_t i) { return std::cos(2.0 * pi * (t[i] - tp) / period); };
        CAPTURE(frac);
        CHECK(std::fabs(window_vertex(ts, y, largest(y), half) - tp) < 0.01 * h);
    }
    // A peak past the record's end: the vertex stays on the record.
    {
        const auto y = [&](std::size_t i) { return std::cos(2.0 * pi * (t[i] - 1.03) / period); };
        const double v = window_vertex(ts, y, largest(y), half);
        CHECK(v >= t.front());
        CHECK(v <= t.back());
    }
    // Fewer than 5 samples within the window (20 a cycle, +-1.7 samples): the three-point
    // parabola.
    {
        std::vector<double> c;
        for (int i = 0; i <= 20; ++i) c.push_back(i * period / 20.0);
        const auto y = [&](std::size_t i) { return std::cos(2.0 * pi * (c[i] - 0.513) / period); };
        const std::size_t m = 10;
        CHECK(window_vertex(std::span<const double>(c), y, m, half) ==
              dynamic::detail::parabola_vertex(c[m - 1], y(m - 1), c[m], y(m), c[m + 1], y(m + 1)));
    }
    // No maximum to refine (a ramp: the fit does not curve down): the three-point vertex,
    // which clamps to the last sample.
    {
        const auto y = [&](std::size_t i) { return t[i] * t[i]; };
        CHECK(window_vertex(ts, y, t.size() - 1, half) == t.back());
        const auto z = [&](std::size_t i) { return (t[i] - 0.5) * (t[i] - 0.5); };
        CHECK(window_vertex(ts, z, 100, half) ==
              dynamic::detail::parabola_vertex(t[99], z(99), t[100], z(100), t[101], z(101)));
    }
}

TEST_CASE("peak in noise: the windowed parabola holds phi where three samples do not") {
    // 0.5 % noise, as on a DEM strain: near the peak the cosine falls by only 5e-4 of its
    // amplitude from one of 200 samples a cycle to the next, so the largest sample wanders.
    const LinearCase c;
    Record r = c.record(200, 22, 0.0, 0.0);
    add_noise(r, c, 0.005, 7);
    const auto windowed = analyse(r, {.frequency = c.f, .skip = 2});
    const auto three = analyse(r, {.frequency = c.f, .skip = 2, .peak_half_window = 0.0});
    double worst_windowed = 0.0, worst_three = 0.0;
    for (std::size_t k = 2; k < windowed.cycles.size(); ++k) {
        worst_windowed =
            std::max(worst_windowed, std::fabs(windowed.cycles[k].peak.phase_deg - c.phase));
        worst_three = std::max(worst_three, std::fabs(three.cycles[k].peak.phase_deg - c.phase));
    }
    MESSAGE("0.5 % noise, 20 cycles: worst peak phi error ", worst_windowed,
            " deg windowed (+-30 deg), ", worst_three, " deg three-point; mean error ",
            windowed.peak_phase_deg.mean - c.phase, " / ", three.peak_phase_deg.mean - c.phase);
    // Least-squares vertex over ~33 samples: its scatter is about 0.3 deg here.
    CHECK(worst_windowed < 1.0);
    CHECK(std::fabs(windowed.peak_phase_deg.mean - c.phase) < 0.3);
    CHECK(worst_three > 2.0 * worst_windowed);
    CHECK(windowed.peak_modulus_detrended.mean == rel_approx(c.modulus).epsilon(0.02));
}

TEST_CASE("loop area of an ellipse is pi sigma_a eps_a sin phi, positive when strain lags") {
    const double f = 2.0, w = 2.0 * pi * f;
    const double sa = 4.0e4, sm = 6.0e4, ea = 1.5e-4;
    for (const double phase_deg : {35.0, -35.0, 80.0}) {
        CAPTURE(phase_deg);
        const double phi = phase_deg * pi / 180.0;
        const Record r = sample(
            f, 200, 4, 0.0, 0.0, [&](double t) { return sm - sa * std::cos(w * t); },
            [&](double t) { return 2e-4 - ea * std::cos(w * t - phi); });
        const auto s = analyse(r, {.frequency = f, .skip = 0});
        const double exact = pi * sa * ea * std::sin(phi);
        for (const auto& m : s.cycles) {
            CHECK(m.loop_area == rel_approx(exact).epsilon(1e-3));
            CHECK(m.work == rel_approx(exact).epsilon(1e-3)); // a closed loop: no creep work
            CHECK(m.loop_area_lve == rel_approx(exact).epsilon(1e-9));
        }
        // A strain that leads gives a negative phase and a negative (energy-producing) loop.
        CHECK((s.loop_area.mean > 0.0) == (phase_deg > 0.0));
        CHECK(s.lsq.phase_deg == doctest::Approx(phase_deg).epsilon(1e-9));
    }
}

namespace {

// Exact strain of a Burgers material (E1, eta1 in series with E2 || eta2) under
// sigma(t) = sigma_c H(t) + sigma_0 (1 - cos w t) / 2, by Boltzmann superposition:
//   eps(t) = sigma_c J(t) + int_0^t J(t - s) sigma_h'(s) ds,  sigma_h' = (sigma_0 w / 2) sin w s
// (sigma_h(0) = 0, so no step term), with J(u) = 1/E1 + u/eta1 + (1 - exp(-u/tau)) / E2. Term by
// term, with a = 1/tau:
//   int_0^t sin(w s) ds           = (1 - cos w t) / w
//   int_0^t (t - s) sin(w s) ds   = t / w - sin(w t) / w^2
//   int_0^t e^{-a (t-s)} sin(w s) ds = (a sin w t - w cos w t + w e^{-a t}) / (a^2 + w^2)
// so eps(t) = sigma_c J(t) + (sigma_0 / 2) [ (1 - cos w t) / E1 + (t - sin(w t) / w) / eta1
//           + ((1 - cos w t) - w (a sin w t - w cos w t + w e^{-a t}) / (a^2 + w^2)) / E2 ].
// The drift is (sigma_c + sigma_0 / 2) / eta1; the transient decays as e^{-t/tau}.
double burgers_haversine_strain(const BurgersElement& e, double sigma_c, double sigma_0,
                                double omega, double t) {
    const double a = 1.0 / burgers::retardation_time(e);
    const double c = std::cos(omega * t), s = std::sin(omega * t);
    const double kelvin = (1.0 - c) - omega * (a * s - omega * c + omega * std::exp(-a * t)) /
                                          (a * a + omega * omega);
    return sigma_c * burgers::creep_compliance(e, t) +
           0.5 * sigma_0 *
               ((1.0 - c) / e.maxwell_stiffness + (t - s / omega) / e.maxwell_viscosity +
                kelvin / e.kelvin_stiffness);
}

} // namespace

TEST_CASE("exact Burgers response to a haversine: |E*|, phi, drift and loop area") {
    // The earlier synthetic Burgers fits of the oil-sand parameters (docs/calibration.md, the
    // paper's sets) (shear values, used here as a uniaxial element): 10 C and -30 C. Synthetic, not
    // measured.
    struct Case {
        std::string name;
        BurgersElement e;
        double f;
    };
    const Case cases[] = {
        {"10 C, 10 Hz", {3.13e7, 7.00e5, 1.02e7, 2.93e5}, 10.0},
        {"10 C, 3 Hz", {3.13e7, 7.00e5, 1.02e7, 2.93e5}, 3.0},
        {"-30 C, 10 Hz", {6.31e8, 3.78e8, 1.79e9, 3.36e7}, 10.0},
    };
    const double sigma_c = 5.0e3, sigma_0 = 1.0e5;
    for (const auto& k : cases) {
        CAPTURE(k.name);
        const double w = 2.0 * pi * k.f;
        const Record r = sample(
            k.f, 200, 10, 0.0, 0.0,
            [&](double t) { return sigma_c + 0.5 * sigma_0 * (1.0 - std::cos(w * t)); },
            [&](double t) { return burgers_haversine_strain(k.e, sigma_c, sigma_0, w, t); });
        const auto s = analyse(r, {.frequency = k.f, .skip = 3});
        const double modulus = burgers::dynamic_modulus(k.e, w);
        const double phase = burgers::phase_angle(k.e, w) * 180.0 / pi;
        const double drift = (sigma_c + 0.5 * sigma_0) / k.e.maxwell_viscosity;
        // Steady state: the springs' energy is periodic, so a cycle's work is all dissipated:
        // the loop pi sigma_a^2 J'' plus the flow of eta1 under the mean stress.
        const double sa = 0.5 * sigma_0, sm = sigma_c + 0.5 * sigma_0;
        const double loop = pi * sa * sa * burgers::loss_compliance(k.e, w);
        const double flow = sm * sm / (k.e.maxwell_viscosity * k.f);
        MESSAGE(k.name, ": |E*| = ", modulus, " Pa, phi = ", phase, " deg; LSQ rel err ",
                s.lsq.modulus / modulus - 1.0, ", ", s.lsq.phase_deg - phase, " deg; peak ",
                s.peak_modulus_detrended.mean / modulus - 1.0, ", ", s.peak_phase_deg.mean - phase,
                " deg; raw peak ", s.peak_modulus.mean / modulus - 1.0, "; drift ",
                s.lsq.strain.drift / drift - 1.0, "; loop ", s.loop_area.mean / loop - 1.0,
                "; work ", s.work.mean / (loop + flow) - 1.0);
        CHECK(s.lsq.modulus == rel_approx(modulus).epsilon(5e-3));
        CHECK(std::fabs(s.lsq.phase_deg - phase) < 0.2);
        CHECK(s.lsq.strain.drift == rel_approx(drift).epsilon(1e-3));
        CHECK(s.cycle_lsq_modulus.mean == rel_approx(modulus).epsilon(5e-3));
        CHECK(std::fabs(s.cycle_lsq_phase_deg.mean - phase) < 0.2);
        CHECK(s.peak_modulus_detrended.mean == rel_approx(modulus).epsilon(5e-3));
        CHECK(std::fabs(s.peak_phase_deg.mean - phase) < 0.2);
        CHECK(s.strain_increment.mean == rel_approx(drift / k.f).epsilon(1e-3));
        CHECK(s.loop_area.mean == rel_approx(loop).epsilon(1e-3));
        CHECK(s.loop_area_lve.mean == rel_approx(loop).epsilon(1e-3));
        CHECK(s.work.mean == rel_approx(loop + flow).epsilon(1e-3));
    }
}

TEST_CASE("complete cycles: a cycle counts only when the record reaches its end") {
    const LinearCase c;
    const Record full = c.record(50, 4, 0.0, 0.0);
    CHECK(dynamic::complete_cycles(full.t, full.stress, full.strain, {.frequency = c.f}) == 4);
    Record short_by_one = full;
    short_by_one.t.pop_back();
    short_by_one.stress.pop_back();
    short_by_one.strain.pop_back();
    CHECK(dynamic::complete_cycles(short_by_one.t, short_by_one.stress, short_by_one.strain,
                                   {.frequency = c.f}) == 3);
    // Samples before t0 are ignored; cycles are counted from t0.
    CHECK(dynamic::complete_cycles(full.t, full.stress, full.strain,
                                   {.frequency = c.f, .start_time = 0.5 / c.f}) == 3);
}

TEST_CASE("fit_harmonic over an arbitrary window") {
    const LinearCase c;
    const Record r = c.record(100, 6, 0.0, 0.0);
    const auto h =
        dynamic::fit_harmonic(r.t, r.stress, r.strain, {.frequency = c.f}, 0.3 / c.f, 4.7 / c.f);
    CHECK(h.modulus == rel_approx(c.modulus).epsilon(1e-9));
    CHECK(std::fabs(h.phase_deg - c.phase) < 1e-7);
    CHECK_THROWS_WITH_AS(
        dynamic::fit_harmonic(r.t, r.stress, r.strain, {.frequency = c.f}, 0.2, 0.1),
        doctest::Contains("window"), input_error);
}

TEST_CASE("fit_sinusoids: offset, drift and fundamental of each signal, as fit_harmonic's") {
    // Three signals y_k = c_k + d_k t + a_k cos(w t - p_k) on one time base (a shifted grid),
    // fitted over a window of whole and part cycles: exact to round-off.
    const double f = 7.0, w = 2.0 * pi * f;
    const std::vector<double> c{1.0, -3e4, 0.0}, d{0.5, 2e3, -1e-3}, a{2.0, 5e4, 3e-5},
        p{0.3, -1.2, 2.5};
    std::vector<double> t;
    std::vector<std::vector<double>> y(3);
    for (std::size_t i = 0; i < 600; ++i) {
        t.push_back((double(i) + 0.37) / (100.0 * f));
        for (std::size_t k = 0; k < 3; ++k)
            y[k].push_back(c[k] + d[k] * t.back() + a[k] * std::cos(w * t.back() - p[k]));
    }
    const dynamic::Options o{.frequency = f};
    const double t_begin = 0.4 / f, t_end = 5.2 / f;
    const auto fits = dynamic::fit_sinusoids(t, y, o, t_begin, t_end);
    REQUIRE(fits.size() == 3);
    for (std::size_t k = 0; k < 3; ++k) {
        CAPTURE(k);
        CHECK(fits[k].offset == rel_approx(c[k]).scale(a[k]).epsilon(1e-9));
        CHECK(fits[k].drift == rel_approx(d[k]).scale(a[k] * f).epsilon(1e-9));
        CHECK(fits[k].amplitude() == rel_approx(a[k]).epsilon(1e-9));
        CHECK(fits[k].phase_rad() == rel_approx(p[k]).scale(1.0).epsilon(1e-9));
        CHECK(fits[k].rms_residual < 1e-9 * a[k]);
    }
    // The same numbers as fit_harmonic on a (stress, strain) pair of them.
    const auto h = dynamic::fit_harmonic(t, y[1], y[2], o, t_begin, t_end);
    CHECK(h.stress.cos_coef == rel_approx(fits[1].cos_coef).epsilon(1e-12));
    CHECK(h.strain.sin_coef == rel_approx(fits[2].sin_coef).epsilon(1e-12));

    std::vector<std::vector<double>> short_one = y;
    short_one[2].pop_back();
    CHECK_THROWS_WITH_AS(dynamic::fit_sinusoids(t, short_one, o, t_begin, t_end),
                         doctest::Contains("signal 2 has 599 samples but time has 600"),
                         input_error);
    std::vector<std::vector<double>> nan_one = y;
    nan_one[0][17] = std::nan("");
    CHECK_THROWS_WITH_AS(dynamic::fit_sinusoids(t, nan_one, o, t_begin, t_end),
                         doctest::Contains("signal 0[17] must be finite"), input_error);
    CHECK_THROWS_WITH_AS(dynamic::fit_sinusoids(t, y, o, t_end, t_begin),
                         doctest::Contains("is empty"), input_error);
}

TEST_CASE("bad input names the field and the value") {
    const LinearCase c;
    const Record r = c.record(50, 4, 0.0, 0.0);
    const dynamic::Options o{.frequency = c.f, .skip = 1};
    const auto run = [](const Record& x, const dynamic::Options& opt) {
        return dynamic::analyse(x.t, x.stress, x.strain, opt);
    };
    CHECK_NOTHROW(run(r, o));

    CHECK_THROWS_WITH_AS(run(r, {.frequency = 0.0}),
                         doctest::Contains("frequency [Hz] must be > 0, got 0"), input_error);
    CHECK_THROWS_WITH_AS(run(r, {.frequency = -3.0}), doctest::Contains("got -3"), input_error);
    CHECK_THROWS_WITH_AS(run(r, {.frequency = std::nan("")}), doctest::Contains("frequency"),
                         input_error);

    Record m = r;
    m.strain.pop_back();
    CHECK_THROWS_WITH_AS(run(m, o), doctest::Contains("strain has 200 samples but time has 201"),
                         input_error);
    m = r;
    m.stress.push_back(0.0);
    CHECK_THROWS_WITH_AS(run(m, o), doctest::Contains("stress has 202 samples"), input_error);

    m = r;
    m.t[7] = m.t[6];
    CHECK_THROWS_WITH_AS(run(m, o), doctest::Contains("time must increase strictly: time[7]"),
                         input_error);
    m = r;
    std::swap(m.t[10], m.t[11]);
    CHECK_THROWS_WITH_AS(run(m, o), doctest::Contains("time[11]"), input_error);

    m = r;
    m.strain[12] = std::nan("");
    CHECK_THROWS_WITH_AS(run(m, o), doctest::Contains("strain[12] must be finite"), input_error);

    const Record one = c.record(50, 1, 0.0, 0.0);
    CHECK_THROWS_WITH_AS(run(one, {.frequency = c.f, .skip = 0}),
                         doctest::Contains("holds 1 complete cycles; at least 2"), input_error);

    const Record sparse = c.record(19, 4, 0.0, 0.0);
    CHECK_THROWS_WITH_AS(run(sparse, {.frequency = c.f, .skip = 1}),
                         doctest::Contains("cycle 0 (from 0 s) has 19 samples; at least 20"),
                         input_error);
    CHECK_NOTHROW(run(c.record(20, 4, 0.0, 0.0), {.frequency = c.f, .skip = 1}));

    CHECK_THROWS_WITH_AS(run(r, {.frequency = c.f, .skip = 4}),
                         doctest::Contains("skip = 4 cycles leaves none of the 4"), input_error);
    CHECK_THROWS_WITH_AS(run(r, {.frequency = c.f, .skip = 1, .peak_half_window = 0.3}),
                         doctest::Contains("peak_half_window must be in [0, 0.25] of a period, "
                                           "got 0.3"),
                         input_error);
    CHECK_THROWS_WITH_AS(run(r, {.frequency = c.f, .start_time = -1.0}),
                         doctest::Contains("start_time [s] = -1 is before the first sample"),
                         input_error);
}

TEST_CASE("a record without response at the loading frequency is a failure, not |E*| = inf") {
    // A platen that does not move: a cycling stress and a strain that only creeps. Its modulus
    // would be inf and its phase 0 (atan2 of nothing), which read as a stiff elastic sample.
    const double f = 5.0;
    const auto stress = [&](double t) { return 1e5 * (1.0 - std::cos(2.0 * pi * f * t)); };
    const Record creep = sample(f, 100, 4, 0.0, 0.0, stress, [](double t) { return 1e-6 * t; });
    std::string what;
    try {
        analyse(creep, {.frequency = f, .skip = 1});
    } catch (const result_error& e) {
        what = e.what();
    }
    CAPTURE(what);
    CHECK(what.find("dynamic: the strain has amplitude") != std::string::npos);
    CHECK(what.find("no modulus or phase angle to report") != std::string::npos);
    // Nor a stress that does not cycle.
    const Record flat = sample(
        f, 100, 4, 0.0, 0.0, [](double) { return 1e5; },
        [&](double t) { return 1e-4 * std::sin(2.0 * pi * f * t); });
    CHECK_THROWS_AS(analyse(flat, {.frequency = f, .skip = 1}), result_error);
}
