#pragma once
// Dynamic modulus |E*| and phase angle phi of a sampled cyclic test (docs/numerics.md).
//
// Input: one loading case as time t_k [s], stress sigma_k [Pa] and strain eps_k [-], both
// compression positive, under a haversine sigma = sigma_c + sigma_0 (1 - cos 2 pi f (t - t0)) / 2.
// Cycle k is [t0 + k/f, t0 + (k+1)/f); it counts only when the record reaches its end (within
// 1e-6 of a sample spacing: record the end sample too). Samples before t0 are ignored.
//
// Three estimates per cycle, and their means over the cycles after `skip`:
//  * peak method (the paper's): |E*| = (sigma_max - sigma_min) / (eps_max - eps_min),
//    phi = 360 deg f (t_peak,eps - t_peak,sigma);
//  * least squares sinusoid with a linear drift, per cycle and over all cycles after `skip`;
//  * the second and third harmonics over the fundamental (Distortion), over the same cycles;
//  * the loop area, the integral of sigma d eps over the cycle.
// Phase convention: strain lagging stress gives phi > 0. A passive linear-viscoelastic material
// has phi in [0, 90 deg]; phi is wrapped to (-180, 180] deg and never clamped, so that a sign
// error or a non-passive response shows instead of hiding at 0 or 90.
//
// Drift: under a haversine the mean stress makes the strain creep (through eta_1 of a Burgers
// material), so a cycle's raw strain maximum can sit at its end. The peak times are therefore
// located on the detrended signals: the straight line through the value at the cycle's start and
// at its end (interpolated at exactly t0 + k/f and t0 + (k+1)/f) is subtracted. For a response
// "periodic + linear drift" that chord has exactly the drift's slope (the periodic part takes the
// same value at both ends), so the detrended signal is the periodic part plus a constant and its
// maximum is the true peak. A least-squares line over the cycle would not do: a sinusoid is
// correlated with t over one period and would tilt the line. The peak of the detrended samples is
// then refined by a least-squares parabola over +-peak_half_window of a period around it (+-30
// deg by default), so phi is neither quantised to 360 deg / (samples per cycle) nor set by the
// noise of three samples. Near a maximum a cosine falls by only (h w)^2 / 2 between samples h
// apart: at 200 samples a cycle that is 5e-4 of the amplitude, so a DEM strain with 0.5 %
// contact noise moved the three-point peak by several degrees from cycle to cycle. For a clean
// cosine the window's vertex is off by about 0.03 (w half_window)^2 of the centring error, which
// the re-centring keeps within half a sample.
// Both ranges are reported: `modulus` from the raw extremes (as the paper does; biased by the
// drift within the cycle, e1 / f, compared with the peak-to-peak strain: for the synthetic 10 C
// Burgers bitumen of an earlier parameter set it reads 34 % low at 10 Hz and 49 % low at 3 Hz),
// `modulus_detrended` from the extremes of the detrended signals (unbiased for "periodic + linear
// drift"; this is the one to compare with a closed form).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "viscodem/core/error.hpp"

namespace viscodem::dynamic {

struct Options {
    double frequency = 0.0;  ///< f [Hz] of the haversine, > 0
    double start_time = 0.0; ///< t0 [s]: cycle 0 starts here (HaversineSettings::start_time)
    std::size_t skip = 2;    ///< leading cycles (transient) left out of the means and whole fit
    /// Peak refinement: a least-squares parabola through the samples within this fraction of
    /// the period each side of the largest one (re-centred until the vertex stays at the same
    /// sample). 0: the parabola through the largest sample and its two neighbours.
    double peak_half_window = 1.0 / 12.0;
};

/// y(t) ~ offset + drift (t - t0) + cos_coef cos(w (t - t0)) + sin_coef sin(w (t - t0)),
/// w = 2 pi f, fitted by least squares; the periodic part is amplitude() cos(w (t - t0) - phase).
struct SinusoidFit {
    double offset = 0.0;       ///< value of the non-periodic part at t = t0
    double drift = 0.0;        ///< slope [unit of y / s]
    double cos_coef = 0.0;     ///< a
    double sin_coef = 0.0;     ///< b
    double rms_residual = 0.0; ///< root mean square of the fit residual [unit of y]
    double amplitude() const { return std::hypot(cos_coef, sin_coef); }
    double phase_rad() const { return std::atan2(sin_coef, cos_coef); }
};

/// Least squares estimate of |E*| and phi over a time window.
struct HarmonicEstimate {
    SinusoidFit stress;     ///< [Pa], drift [Pa/s]
    SinusoidFit strain;     ///< [-], drift [1/s]
    double modulus = 0.0;   ///< |E*| = stress amplitude / strain amplitude [Pa]
    double phase_deg = 0.0; ///< phase(strain) - phase(stress), wrapped to (-180, 180] [deg]
    double t_begin = 0.0, t_end = 0.0; ///< window [t_begin, t_end) [s]
    std::size_t samples = 0;
};

/// Peak method on one cycle.
struct PeakEstimate {
    double stress_max = 0.0, stress_min = 0.0; ///< raw sample extremes [Pa]
    double strain_max = 0.0, strain_min = 0.0; ///< raw sample extremes [-]
    double stress_range_detrended = 0.0;       ///< max - min of the detrended stress [Pa]
    double strain_range_detrended = 0.0;       ///< max - min of the detrended strain [-]
    double stress_peak_time = 0.0;             ///< sub-sample peak of the detrended stress [s]
    double strain_peak_time = 0.0;             ///< sub-sample peak of the detrended strain [s]
    double modulus = 0.0;           ///< (stress_max - stress_min) / (strain_max - strain_min) [Pa]
    double modulus_detrended = 0.0; ///< stress_range_detrended / strain_range_detrended [Pa]
    double phase_deg = 0.0;         ///< 360 f (strain_peak_time - stress_peak_time), (-180, 180]
};

struct CycleMeasures {
    std::size_t index = 0;
    double t_start = 0.0, t_end = 0.0; ///< [s]
    std::size_t samples = 0;           ///< samples with t_start <= t < t_end
    PeakEstimate peak;
    HarmonicEstimate lsq; ///< fit with drift over this cycle alone
    /// Integral of sigma d eps over [t_start, t_end] by the trapezoid rule on the raw samples
    /// [J/m^3]: the work per unit volume done on the sample in the cycle, including the creep
    /// step (mean stress times strain increment).
    double work = 0.0;
    /// The same integral on the detrended strain (the chord removed closes the loop) [J/m^3]:
    /// the hysteresis loop area, positive for a dissipative loop, i.e. one run clockwise in the
    /// plane of strain (x) and stress (y), where the loading branch lies above the unloading one.
    double loop_area = 0.0;
    /// pi sigma_a eps_a sin(phi) with the amplitudes and phase of `lsq`: the loop area of a
    /// linear-viscoelastic ellipse [J/m^3].
    double loop_area_lve = 0.0;
    double strain_increment = 0.0; ///< eps(t_end) - eps(t_start) [-]
    double mean_strain = 0.0;      ///< time average over the cycle [-]
    double mean_stress = 0.0;      ///< time average over the cycle [Pa]
};

/// How far a response is from a sinusoid: the amplitudes of its second and third harmonics
/// over the fundamental's, from one least-squares fit (offset, drift, harmonics 1 to 3) over
/// whole cycles. 0 for a linear response to a sinusoidal load. The peak method is sensitive to
/// them: a harmonic n of relative amplitude e moves the peak lag by up to n e rad (to first
/// order), while the fitted phase is the fundamental's alone.
struct Distortion {
    double second = 0.0; ///< |c_2| / |c_1|
    double third = 0.0;  ///< |c_3| / |c_1|
};

/// Mean and sample standard deviation over the cycles after `skip`.
struct Spread {
    double mean = 0.0;
    double std_dev = 0.0; ///< 0 for a single cycle
};

struct Summary {
    double frequency = 0.0;  ///< [Hz]
    double start_time = 0.0; ///< [s]
    std::size_t skip = 0;
    std::vector<CycleMeasures> cycles; ///< every complete cycle, the skipped ones included
    Spread peak_modulus;               ///< PeakEstimate::modulus [Pa]
    Spread peak_modulus_detrended;     ///< PeakEstimate::modulus_detrended [Pa]
    Spread peak_phase_deg;             ///< [deg]
    Spread cycle_lsq_modulus;          ///< per-cycle fits [Pa]
    Spread cycle_lsq_phase_deg;        ///< [deg]
    Spread work;                       ///< [J/m^3]
    Spread loop_area;                  ///< [J/m^3]
    Spread loop_area_lve;              ///< [J/m^3]
    Spread strain_increment;           ///< per cycle [-]
    HarmonicEstimate lsq;              ///< one fit over all cycles after `skip`
    Distortion stress_distortion;      ///< over the same cycles
    Distortion strain_distortion;      ///< over the same cycles
};

namespace detail {

inline double wrap_deg(double d) {
    d = std::fmod(d, 360.0);
    if (d > 180.0) d -= 360.0;
    if (d <= -180.0) d += 360.0;
    return d;
}

/// Checks the record's signals (named for the messages): sizes, finiteness, strictly increasing
/// time and the frequency.
inline void validate_signals(std::span<const double> time,
                             std::span<const std::span<const double>> signals,
                             std::span<const std::string> names, double frequency,
                             double start_time) {
    require_positive("dynamic frequency [Hz]", frequency);
    require_finite("dynamic start_time [s]", start_time);
    for (std::size_t k = 0; k < signals.size(); ++k)
        if (signals[k].size() != time.size())
            throw input_error(viscodem::detail::concat("dynamic ", names[k], " has ",
                                                       signals[k].size(), " samples but time has ",
                                                       time.size()));
    if (time.size() < 2)
        throw input_error(viscodem::detail::concat("dynamic time has ", time.size(),
                                                   " samples; at least two cycles are needed"));
    const auto finite = [](std::string_view name, std::span<const double> v) {
        for (std::size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i]))
                throw input_error(viscodem::detail::concat("dynamic ", name, "[", i,
                                                           "] must be finite, got ", v[i]));
    };
    finite("time", time);
    for (std::size_t k = 0; k < signals.size(); ++k) finite(names[k], signals[k]);
    for (std::size_t i = 1; i < time.size(); ++i)
        if (!(time[i] > time[i - 1]))
            throw input_error(viscodem::detail::concat("dynamic time must increase strictly: time[",
                                                       i, "] = ", time[i], " <= time[", i - 1,
                                                       "] = ", time[i - 1]));
}

/// validate_signals for a stress and a strain.
inline void validate_record(std::span<const double> time, std::span<const double> stress,
                            std::span<const double> strain, double frequency, double start_time) {
    const std::span<const double> signals[2] = {stress, strain};
    const std::string names[2] = {"stress", "strain"};
    validate_signals(time, signals, names, frequency, start_time);
}

/// Linear interpolation of y at t, time[0] <= t <= time.back() (clamped: callers stay within
/// round-off of the record).
inline double interpolate(std::span<const double> time, std::span<const double> y, double t) {
    if (t <= time.front()) return y.front();
    if (t >= time.back()) return y.back();
    const auto it = std::upper_bound(time.begin(), time.end(), t);
    const std::size_t j = std::size_t(it - time.begin());
    const double w = (t - time[j - 1]) / (time[j] - time[j - 1]);
    return y[j - 1] + w * (y[j] - y[j - 1]);
}

/// Samples [begin, end) with t_start - tol <= t < t_end - tol.
struct Window {
    std::size_t begin = 0, end = 0;
    double t_start = 0.0, t_end = 0.0;
};

inline Window window(std::span<const double> time, double t_start, double t_end, double tol) {
    const auto b = std::lower_bound(time.begin(), time.end(), t_start - tol);
    const auto e = std::lower_bound(time.begin(), time.end(), t_end - tol);
    return {std::size_t(b - time.begin()), std::size_t(e - time.begin()), t_start, t_end};
}

/// Vertex time of the parabola through three points around a maximum at (t1, y1), clamped to
/// [t0, t2]; t1 when the three are collinear.
inline double parabola_vertex(double t0, double y0, double t1, double y1, double t2, double y2) {
    const double d0 = t1 - t0, d2 = t1 - t2;
    const double den = d0 * (y1 - y2) - d2 * (y1 - y0);
    if (den == 0.0) return t1;
    const double v = t1 - 0.5 * (d0 * d0 * (y1 - y2) - d2 * d2 * (y1 - y0)) / den;
    return std::clamp(v, t0, t2);
}

struct DetrendedPeak {
    double raw_max = -std::numeric_limits<double>::infinity();
    double raw_min = std::numeric_limits<double>::infinity();
    double range = 0.0; ///< of the detrended samples
    double peak_time = 0.0;
};

/// Vertex time of the least-squares parabola through (time[i], y(i)) for the samples within
/// `half` [s] of a centre sample, starting at the largest sample `peak` and re-centred on the
/// sample nearest the vertex (4 passes at most; a vertex that falls between the same two samples
/// from either side is kept). The vertex is clamped to the window's samples. The three-point
/// vertex at `peak` where a window holds fewer than 5 samples, the fit curves up, or the centre
/// wanders more than `half` from `peak` (no single maximum there to refine).
template <class Y>
double window_vertex(std::span<const double> time, Y&& y, std::size_t peak, double half) {
    const auto three_point = [&] {
        if (peak == 0 || peak + 1 >= time.size()) return time[peak];
        return parabola_vertex(time[peak - 1], y(peak - 1), time[peak], y(peak), time[peak + 1],
                               y(peak + 1));
    };
    std::size_t centre = peak, previous = time.size();
    double v = time[peak];
    for (int pass = 0; pass < 4; ++pass) {
        const double tc = time[centre];
        const auto lo =
            std::size_t(std::lower_bound(time.begin(), time.end(), tc - half) - time.begin());
        const auto hi =
            std::size_t(std::upper_bound(time.begin(), time.end(), tc + half) - time.begin());
        if (hi - lo < 5) return three_point();
        // Columns 1, u, u^2 with u = (t - tc) / half in [-1, 1].
        Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
        Eigen::Vector3d aty = Eigen::Vector3d::Zero();
        for (std::size_t i = lo; i < hi; ++i) {
            const double u = (time[i] - tc) / half;
            const Eigen::Vector3d row(1.0, u, u * u);
            ata += row * row.transpose();
            aty += row * y(i);
        }
        const Eigen::Vector3d c = ata.ldlt().solve(aty);
        if (!(c[2] < 0.0)) return three_point();
        v = std::clamp(tc - c[1] / (2.0 * c[2]) * half, time[lo], time[hi - 1]);
        const auto next = std::size_t(std::lower_bound(time.begin(), time.end(), v) - time.begin());
        std::size_t nearest = std::min(next, time.size() - 1);
        if (next > 0 && (next == time.size() || v - time[next - 1] < time[next] - v))
            nearest = next - 1;
        if (nearest == centre || nearest == previous) return v;
        if (std::fabs(time[nearest] - time[peak]) > half) return three_point();
        previous = centre;
        centre = nearest;
    }
    return v;
}

/// Extremes of y over the window's samples, and the sub-sample peak of y minus the chord from
/// (t_start, y(t_start)) to (t_end, y(t_end)), refined over +-half_window [s] (0: the three-point
/// parabola). Samples outside the window (but inside the record) are used for the refinement
/// when the maximum sits near the window's edge.
inline DetrendedPeak detrended_peak(std::span<const double> time, std::span<const double> y,
                                    const Window& w, double half_window = 0.0) {
    const double y_start = interpolate(time, y, w.t_start);
    const double slope = (interpolate(time, y, w.t_end) - y_start) / (w.t_end - w.t_start);
    const auto detrended = [&](std::size_t i) { return y[i] - slope * (time[i] - w.t_start); };
    DetrendedPeak p;
    double d_max = -std::numeric_limits<double>::infinity();
    double d_min = std::numeric_limits<double>::infinity();
    std::size_t i_max = w.begin;
    for (std::size_t i = w.begin; i < w.end; ++i) {
        p.raw_max = std::max(p.raw_max, y[i]);
        p.raw_min = std::min(p.raw_min, y[i]);
        const double d = detrended(i);
        if (d > d_max) {
            d_max = d;
            i_max = i;
        }
        d_min = std::min(d_min, d);
    }
    p.range = d_max - d_min;
    p.peak_time = time[i_max];
    if (half_window > 0.0)
        p.peak_time = window_vertex(time, detrended, i_max, half_window);
    else if (i_max > 0 && i_max + 1 < time.size())
        p.peak_time = parabola_vertex(time[i_max - 1], detrended(i_max - 1), time[i_max], d_max,
                                      time[i_max + 1], detrended(i_max + 1));
    return p;
}

/// Design matrix on the samples of w: columns 1, f (t - t_mid), then cos and sin of k w (t - t0)
/// for k = 1 .. harmonics (centring and scaling time keeps the columns of order one, so the QR
/// is well conditioned whatever t0 and the window length).
inline Eigen::MatrixXd design_matrix(std::span<const double> time, double frequency,
                                     double start_time, const Window& w, int harmonics) {
    const std::size_t n = w.end - w.begin;
    const double omega = 2.0 * std::numbers::pi * frequency;
    const double t_mid = 0.5 * (w.t_start + w.t_end);
    Eigen::MatrixXd a(n, 2 + 2 * harmonics);
    for (std::size_t r = 0; r < n; ++r) {
        const std::size_t i = w.begin + r;
        const double tau = time[i] - start_time;
        const auto row = Eigen::Index(r);
        a(row, 0) = 1.0;
        a(row, 1) = frequency * (time[i] - t_mid);
        for (int k = 1; k <= harmonics; ++k) {
            a(row, 2 * k) = std::cos(k * omega * tau);
            a(row, 2 * k + 1) = std::sin(k * omega * tau);
        }
    }
    return a;
}

/// The signals on the samples of w, one column each: the right hand sides.
inline Eigen::MatrixXd signal_columns(std::span<const std::span<const double>> signals,
                                      const Window& w) {
    Eigen::MatrixXd rhs(Eigen::Index(w.end - w.begin), Eigen::Index(signals.size()));
    for (std::size_t c = 0; c < signals.size(); ++c)
        for (std::size_t r = 0; r < w.end - w.begin; ++r)
            rhs(Eigen::Index(r), Eigen::Index(c)) = signals[c][w.begin + r];
    return rhs;
}

/// design_matrix and the stress and strain on the same rows, the two right hand sides.
inline std::pair<Eigen::MatrixXd, Eigen::MatrixXd>
design(std::span<const double> time, std::span<const double> stress, std::span<const double> strain,
       double frequency, double start_time, const Window& w, int harmonics) {
    const std::span<const double> signals[2] = {stress, strain};
    return {design_matrix(time, frequency, start_time, w, harmonics), signal_columns(signals, w)};
}

/// Offset, drift and fundamental of every signal on the samples of w: one QR for them all.
inline std::vector<SinusoidFit> fit_columns(std::span<const double> time,
                                            std::span<const std::span<const double>> signals,
                                            double frequency, double start_time, const Window& w) {
    const std::size_t n = w.end - w.begin;
    const double t_mid = 0.5 * (w.t_start + w.t_end);
    const Eigen::MatrixXd a = design_matrix(time, frequency, start_time, w, 1);
    const Eigen::MatrixXd rhs = signal_columns(signals, w);
    const Eigen::MatrixXd x = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(a).solve(rhs);
    const Eigen::MatrixXd res = a * x - rhs;
    std::vector<SinusoidFit> fits(signals.size());
    for (std::size_t k = 0; k < signals.size(); ++k) {
        const auto c = Eigen::Index(k);
        SinusoidFit& s = fits[k];
        s.drift = x(1, c) * frequency;
        s.offset = x(0, c) + s.drift * (start_time - t_mid);
        s.cos_coef = x(2, c);
        s.sin_coef = x(3, c);
        s.rms_residual = std::sqrt(res.col(c).squaredNorm() / double(n));
    }
    return fits;
}

/// Least squares fit of stress and strain on the samples of w: offset, drift and the
/// fundamental.
inline HarmonicEstimate fit_window(std::span<const double> time, std::span<const double> stress,
                                   std::span<const double> strain, double frequency,
                                   double start_time, const Window& w) {
    const std::size_t n = w.end - w.begin;
    const std::span<const double> signals[2] = {stress, strain};
    const auto fits = fit_columns(time, signals, frequency, start_time, w);
    HarmonicEstimate h;
    h.stress = fits[0];
    h.strain = fits[1];
    h.modulus = h.stress.amplitude() / h.strain.amplitude();
    h.phase_deg =
        wrap_deg((h.strain.phase_rad() - h.stress.phase_rad()) * 180.0 / std::numbers::pi);
    h.t_begin = w.t_start;
    h.t_end = w.t_end;
    h.samples = n;
    return h;
}

/// Distortion of the stress and of the strain over the samples of w (whole cycles: the
/// harmonics are then orthogonal to each other and to the offset, not quite to the drift).
inline std::pair<Distortion, Distortion> fit_distortion(std::span<const double> time,
                                                        std::span<const double> stress,
                                                        std::span<const double> strain,
                                                        double frequency, double start_time,
                                                        const Window& w) {
    const auto [a, rhs] = design(time, stress, strain, frequency, start_time, w, 3);
    const Eigen::MatrixXd x = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(a).solve(rhs);
    const auto of = [&](Eigen::Index c) {
        const double first = std::hypot(x(2, c), x(3, c));
        // Harmonics of a signal without a fundamental are no fraction of it: undefined, not 0
        // (0 would read as a clean sinusoid).
        if (!(first > 0.0))
            return Distortion{std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::quiet_NaN()};
        return Distortion{std::hypot(x(4, c), x(5, c)) / first,
                          std::hypot(x(6, c), x(7, c)) / first};
    };
    return {of(0), of(1)};
}

inline Spread spread(const std::vector<CycleMeasures>& c, std::size_t skip,
                     double (*get)(const CycleMeasures&)) {
    Spread s;
    const std::size_t n = c.size() - skip;
    for (std::size_t k = skip; k < c.size(); ++k) s.mean += get(c[k]);
    s.mean /= double(n);
    if (n > 1) {
        double ss = 0.0;
        for (std::size_t k = skip; k < c.size(); ++k) ss += std::pow(get(c[k]) - s.mean, 2);
        s.std_dev = std::sqrt(ss / double(n - 1));
    }
    return s;
}

} // namespace detail

/// Round-off tolerance on times: 1e-6 of the mean sample spacing.
inline double time_tolerance(std::span<const double> time) {
    if (time.size() < 2) return 0.0;
    return 1e-6 * (time.back() - time.front()) / double(time.size() - 1);
}

/// Number of complete cycles in the record: cycle k counts when t0 + (k+1)/f <= time.back()
/// (within time_tolerance). Validates the record (input_error otherwise), and start_time against
/// its first sample.
inline std::size_t complete_cycles(std::span<const double> time, std::span<const double> stress,
                                   std::span<const double> strain, const Options& o) {
    detail::validate_record(time, stress, strain, o.frequency, o.start_time);
    const double tol = time_tolerance(time);
    if (o.start_time < time.front() - tol)
        throw input_error(viscodem::detail::concat("dynamic start_time [s] = ", o.start_time,
                                                   " is before the first sample at ", time.front(),
                                                   " s"));
    const double span_cycles = (time.back() + tol - o.start_time) * o.frequency;
    auto n = std::size_t(std::max(0.0, std::floor(span_cycles)));
    // floor of a product can be one off either way; settle it on the times themselves.
    while (n > 0 && o.start_time + double(n) / o.frequency > time.back() + tol) --n;
    while (o.start_time + double(n + 1) / o.frequency <= time.back() + tol) ++n;
    return n;
}

namespace detail {
/// The samples of [t_begin, t_end) for a fit: a window that is not empty and holds at least 4.
inline Window fit_samples(std::span<const double> time, double t_begin, double t_end) {
    if (!(t_end > t_begin))
        throw input_error(viscodem::detail::concat("dynamic fit window [", t_begin, ", ", t_end,
                                                   ") s is empty: t_end must exceed t_begin"));
    const auto w = window(time, t_begin, t_end, time_tolerance(time));
    if (w.end - w.begin < 4)
        throw input_error(viscodem::detail::concat("dynamic fit window [", t_begin, ", ", t_end,
                                                   ") s holds ", w.end - w.begin,
                                                   " samples; at least 4 are needed"));
    return w;
}
} // namespace detail

/// Least squares sinusoid with drift, fitted to stress and strain on [t_begin, t_end) (samples
/// with t_begin <= t < t_end); the phase reference is t0 = o.start_time. Whole cycles make the
/// constant and the harmonic orthogonal; any window of at least 4 samples works.
inline HarmonicEstimate fit_harmonic(std::span<const double> time, std::span<const double> stress,
                                     std::span<const double> strain, const Options& o,
                                     double t_begin, double t_end) {
    detail::validate_record(time, stress, strain, o.frequency, o.start_time);
    return detail::fit_window(time, stress, strain, o.frequency, o.start_time,
                              detail::fit_samples(time, t_begin, t_end));
}

/// The same sinusoid with drift fitted to each of several signals recorded at the same times
/// (e.g. the stress each contact law carries), on [t_begin, t_end): one design matrix and one QR
/// for all of them. Phases are referred to t0 = o.start_time, as fit_harmonic's.
inline std::vector<SinusoidFit> fit_sinusoids(std::span<const double> time,
                                              std::span<const std::vector<double>> signals,
                                              const Options& o, double t_begin, double t_end) {
    std::vector<std::span<const double>> views(signals.begin(), signals.end());
    std::vector<std::string> names;
    for (std::size_t k = 0; k < signals.size(); ++k)
        names.push_back(viscodem::detail::concat("signal ", k));
    detail::validate_signals(time, views, names, o.frequency, o.start_time);
    return detail::fit_columns(time, views, o.frequency, o.start_time,
                               detail::fit_samples(time, t_begin, t_end));
}

namespace detail {

/// Peak method, per-cycle fit, loop area and strain increment of cycle k (complete, record
/// validated: analyse calls it).
inline CycleMeasures measure_cycle(std::span<const double> time, std::span<const double> stress,
                                   std::span<const double> strain, const Options& o,
                                   std::size_t k) {
    const double period = 1.0 / o.frequency;
    const double t_start = o.start_time + double(k) * period;
    const double t_end = o.start_time + double(k + 1) * period;
    const auto w = window(time, t_start, t_end, time_tolerance(time));

    CycleMeasures c;
    c.index = k;
    c.t_start = t_start;
    c.t_end = t_end;
    c.samples = w.end - w.begin;

    const double half = o.peak_half_window * period;
    const auto ps = detrended_peak(time, stress, w, half);
    const auto pe = detrended_peak(time, strain, w, half);
    auto& p = c.peak;
    p.stress_max = ps.raw_max;
    p.stress_min = ps.raw_min;
    p.strain_max = pe.raw_max;
    p.strain_min = pe.raw_min;
    p.stress_range_detrended = ps.range;
    p.strain_range_detrended = pe.range;
    p.stress_peak_time = ps.peak_time;
    p.strain_peak_time = pe.peak_time;
    p.modulus = (p.stress_max - p.stress_min) / (p.strain_max - p.strain_min);
    p.modulus_detrended = ps.range / pe.range;
    p.phase_deg = wrap_deg(360.0 * o.frequency * (pe.peak_time - ps.peak_time));

    c.lsq = fit_window(time, stress, strain, o.frequency, o.start_time, w);

    // Trapezoids from (t_start, interpolated) through the interior samples to (t_end,
    // interpolated). The detrended strain differs from the raw one by slope * t, so its loop is
    // work - slope * integral(sigma dt).
    const double tol = time_tolerance(time);
    const double s0 = interpolate(time, stress, t_start);
    const double e0 = interpolate(time, strain, t_start);
    const double s1 = interpolate(time, stress, t_end);
    const double e1 = interpolate(time, strain, t_end);
    double t_prev = t_start, s_prev = s0, e_prev = e0;
    double work = 0.0, stress_dt = 0.0, strain_dt = 0.0;
    const auto segment = [&](double t, double s, double e) {
        const double dt = t - t_prev;
        work += 0.5 * (s + s_prev) * (e - e_prev);
        stress_dt += 0.5 * (s + s_prev) * dt;
        strain_dt += 0.5 * (e + e_prev) * dt;
        t_prev = t;
        s_prev = s;
        e_prev = e;
    };
    for (std::size_t i = w.begin; i < w.end; ++i)
        if (time[i] > t_start + tol) segment(time[i], stress[i], strain[i]);
    segment(t_end, s1, e1);
    const double slope = (e1 - e0) / period;
    c.work = work;
    c.loop_area = work - slope * stress_dt;
    c.loop_area_lve = std::numbers::pi * c.lsq.stress.amplitude() * c.lsq.strain.amplitude() *
                      std::sin(c.lsq.phase_deg * std::numbers::pi / 180.0);
    c.strain_increment = e1 - e0;
    c.mean_strain = strain_dt / period;
    c.mean_stress = stress_dt / period;
    return c;
}

} // namespace detail

/// All of it for one loading case. input_error for: sizes that differ, a non-finite value, time
/// not strictly increasing, f <= 0, start_time before the record, fewer than 2 complete cycles,
/// skip not below the number of cycles, a cycle with fewer than 20 samples, or
/// peak_half_window outside [0, 0.25].
inline Summary analyse(std::span<const double> time, std::span<const double> stress,
                       std::span<const double> strain, const Options& o) {
    require(
        o.peak_half_window >= 0.0 && o.peak_half_window <= 0.25,
        viscodem::detail::concat("dynamic peak_half_window must be in [0, 0.25] of a period, got ",
                                 o.peak_half_window));
    const std::size_t n = complete_cycles(time, stress, strain, o);
    if (n < 2)
        throw input_error(viscodem::detail::concat(
            "dynamic record holds ", n, " complete cycles; at least 2 are needed (time from ",
            time.front(), " to ", time.back(), " s, start_time ", o.start_time, " s, frequency ",
            o.frequency, " Hz)"));
    if (o.skip >= n)
        throw input_error(viscodem::detail::concat(
            "dynamic skip = ", o.skip, " cycles leaves none of the ", n, " complete cycles"));
    Summary s;
    s.frequency = o.frequency;
    s.start_time = o.start_time;
    s.skip = o.skip;
    s.cycles.reserve(n);
    const double tol = time_tolerance(time);
    for (std::size_t k = 0; k < n; ++k) {
        const double t_start = o.start_time + double(k) / o.frequency;
        const auto w =
            detail::window(time, t_start, o.start_time + double(k + 1) / o.frequency, tol);
        // Fewer samples and the three-point peak, the trapezoids and the per-cycle fit lose
        // their meaning; docs/numerics.md asks for >= 100.
        if (w.end - w.begin < 20)
            throw input_error(viscodem::detail::concat(
                "dynamic cycle ", k, " (from ", t_start, " s) has ", w.end - w.begin,
                " samples; at least 20 per cycle are needed"));
        s.cycles.push_back(detail::measure_cycle(time, stress, strain, o, k));
    }
    const auto& c = s.cycles;
    const std::size_t sk = o.skip;
    s.peak_modulus = detail::spread(c, sk, [](const CycleMeasures& m) { return m.peak.modulus; });
    s.peak_modulus_detrended =
        detail::spread(c, sk, [](const CycleMeasures& m) { return m.peak.modulus_detrended; });
    s.peak_phase_deg =
        detail::spread(c, sk, [](const CycleMeasures& m) { return m.peak.phase_deg; });
    s.cycle_lsq_modulus =
        detail::spread(c, sk, [](const CycleMeasures& m) { return m.lsq.modulus; });
    s.cycle_lsq_phase_deg =
        detail::spread(c, sk, [](const CycleMeasures& m) { return m.lsq.phase_deg; });
    s.work = detail::spread(c, sk, [](const CycleMeasures& m) { return m.work; });
    s.loop_area = detail::spread(c, sk, [](const CycleMeasures& m) { return m.loop_area; });
    s.loop_area_lve = detail::spread(c, sk, [](const CycleMeasures& m) { return m.loop_area_lve; });
    s.strain_increment =
        detail::spread(c, sk, [](const CycleMeasures& m) { return m.strain_increment; });
    const auto w = detail::window(time, c[sk].t_start, c.back().t_end, tol);
    s.lsq = detail::fit_window(time, stress, strain, o.frequency, o.start_time, w);
    std::tie(s.stress_distortion, s.strain_distortion) =
        detail::fit_distortion(time, stress, strain, o.frequency, o.start_time, w);
    // Without a response at the loading frequency there is no |E*| and no phase: a failure, not
    // a modulus of inf or a phase of 0.
    // A fundamental at round-off level of the signal itself is none either (a strain that only
    // creeps fits one of 1e-20 of its range: |E*| 1e25 Pa).
    const auto responds = [&](const char* signal, const SinusoidFit& fit,
                              std::span<const double> y) {
        double size = 0.0;
        for (std::size_t i = w.begin; i < w.end; ++i) size = std::fmax(size, std::fabs(y[i]));
        if (!(fit.amplitude() > 1e-9 * size) || !std::isfinite(fit.amplitude()))
            throw result_error(viscodem::detail::concat(
                "dynamic: the ", signal, " has amplitude ", fit.amplitude(), " at ", o.frequency,
                " Hz over the measured cycles (its largest value there ", size,
                "): no response at the loading frequency, no modulus or phase angle to report"));
    };
    responds("stress", s.lsq.stress, stress);
    responds("strain", s.lsq.strain, strain);
    require_finite_result("dynamic: |E*| of the fit [Pa]", s.lsq.modulus);
    require_finite_result("dynamic: phase angle of the fit [deg]", s.lsq.phase_deg);
    return s;
}

} // namespace viscodem::dynamic
