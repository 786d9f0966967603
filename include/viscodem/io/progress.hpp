#pragma once
// Progress: an observer that keeps one line on stderr up to date with percent done, steps per
// second, simulated time and ETA, for runs long enough to need it.
//
// Silent unless stderr is a terminal (or `force`), and unless the run is expected to last at
// least `min_duration_s`: that is decided once `decide_after_s` of wall time have passed, from the
// rate so far. The clock is read only every `stride` steps, a stride doubled until reads are
// a hundredth to a tenth of `update_period_s` apart, so the observer costs a counter increment per
// step.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <iostream>
#include <ostream>
#include <string>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

#include "viscodem/core/error.hpp"

namespace viscodem {

struct ProgressOptions {
    std::ostream* out = &std::cerr;
    /// Print even when stderr is not a terminal (logs, tests).
    bool force = false;
    double min_duration_s = 3.0;  ///< runs expected to be shorter stay silent [s]
    double decide_after_s = 1.0;  ///< wall time after which the expected duration is judged [s]
    double update_period_s = 0.2; ///< at most one update per period [s]
    /// Wall-clock seconds; empty: std::chrono::steady_clock. Injectable for tests.
    std::function<double()> clock{};
};

class Progress {
public:
    explicit Progress(ProgressOptions o = {}) : o_(std::move(o)) {
        if (!o_.out) throw input_error("progress output stream is null");
        require_non_negative("progress min_duration_s [s]", o_.min_duration_s);
        require_non_negative("progress decide_after_s [s]", o_.decide_after_s);
        require_non_negative("progress update_period_s [s]", o_.update_period_s);
        if (!o_.clock)
            o_.clock = [] {
                return std::chrono::duration<double>(
                           std::chrono::steady_clock::now().time_since_epoch())
                    .count();
            };
    }

    template <class Sim>
    void begin(const Sim&, std::size_t total_steps) {
        total_ = total_steps;
        done_ = 0;
        next_check_ = 1;
        stride_ = 1;
        start_ = last_check_ = o_.clock();
        last_print_ = -1.0;
        width_ = 0;
        decided_ = false;
        active_ = false;
        allowed_ = o_.force || stderr_is_terminal();
    }

    template <class Sim>
    void operator()(const Sim& sim) {
        if (++done_ < next_check_) return;
        const double now = o_.clock();
        const double gap = now - last_check_;
        if (gap < 0.01 * o_.update_period_s && stride_ < (std::size_t(1) << 20))
            stride_ *= 2;
        else if (gap > 0.1 * o_.update_period_s && stride_ > 1)
            stride_ /= 2;
        last_check_ = now;
        next_check_ = done_ + stride_;
        const double elapsed = now - start_;
        if (!decided_ && elapsed >= o_.decide_after_s) {
            decided_ = true;
            const double expected = elapsed * double(total_) / double(done_);
            active_ = allowed_ && expected >= o_.min_duration_s;
        }
        if (active_ && (last_print_ < 0.0 || now - last_print_ >= o_.update_period_s)) {
            print(sim, now, false);
            last_print_ = now;
        }
    }

    /// The final line (the rate over the whole run) and a newline, if the line was shown.
    template <class Sim>
    void end(const Sim& sim) {
        if (active_) print(sim, o_.clock(), true);
    }

    bool active() const { return active_; }

private:
    static bool stderr_is_terminal() {
#if __has_include(<unistd.h>)
        return ::isatty(2) == 1;
#else
        return false;
#endif
    }

    static std::string clock_text(double s) {
        if (!std::isfinite(s)) return "?";
        const long t = std::lround(std::max(0.0, s));
        char buf[32];
        if (t >= 3600)
            std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
        else
            std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
        return buf;
    }

    template <class Sim>
    void print(const Sim& sim, double now, bool last) {
        const double elapsed = now - start_;
        const double rate = elapsed > 0.0 ? double(done_) / elapsed : 0.0;
        const double percent = total_ ? 100.0 * double(done_) / double(total_) : 100.0;
        const double eta = rate > 0.0 ? double(total_ - std::min(done_, total_)) / rate : NAN;
        char buf[160];
        if (last)
            std::snprintf(buf, sizeof buf, "%5.1f %%  %.4g steps/s  t = %.6g s  done in %s",
                          percent, rate, sim.time(), clock_text(elapsed).c_str());
        else
            std::snprintf(buf, sizeof buf, "%5.1f %%  %.4g steps/s  t = %.6g s  ETA %s", percent,
                          rate, sim.time(), clock_text(eta).c_str());
        std::string line(buf);
        const std::size_t w = line.size();
        // Pad over the tail of a longer previous line.
        if (w < width_) line.append(width_ - w, ' ');
        width_ = std::max(width_, w);
        *o_.out << '\r' << line;
        if (last) *o_.out << '\n';
        o_.out->flush();
    }

    ProgressOptions o_;
    std::size_t total_ = 0, done_ = 0, next_check_ = 1, stride_ = 1, width_ = 0;
    double start_ = 0.0, last_check_ = 0.0, last_print_ = -1.0;
    bool decided_ = false, active_ = false, allowed_ = false;
};

} // namespace viscodem
