#pragma once
// Errors name the quantity and the value, so a bad input reads as a sentence, never as a crash
// or a NaN run.
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace viscodem {

/// Bad input: a parameter, config key, file or time step the library refuses.
class input_error : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// A run that became unstable (non-finite or runaway state); what was written so far is kept.
class instability_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {
template <class... T>
std::string concat(const T&... parts) {
    std::ostringstream os;
    os.precision(10);
    (os << ... << parts);
    return os.str();
}
} // namespace detail

/// A run stopped by one of the checks of simulation/run_guard.hpp. what() is one sentence naming
/// the step, the time, the body or contact, the quantity and its value; the parts are kept for
/// programs that act on them. An instability_error, so that code catching that catches this.
class run_stopped_error : public instability_error {
public:
    run_stopped_error(std::size_t step, double time, std::string subject, std::string quantity,
                      double value, std::string_view explanation)
        : instability_error(detail::concat("run stopped at step ", step, " (t = ", time,
                                           " s): ", subject, ": ", quantity, " = ", value,
                                           explanation.empty() ? "" : "; ", explanation)),
          step_(step), time_(time), subject_(std::move(subject)), quantity_(std::move(quantity)),
          value_(value) {}
    std::size_t step() const { return step_; }
    double time() const { return time_; } ///< [s]
    /// "body 12", "contact of rule 0 (...) between pebbles 3 and 7 (bodies 3 and 7)", "energy".
    const std::string& subject() const { return subject_; }
    const std::string& quantity() const { return quantity_; }
    double value() const { return value_; }

private:
    std::size_t step_;
    double time_;
    std::string subject_, quantity_;
    double value_;
};

/// A computed result (a fit, an error figure, a modulus) that came out undefined: reported as a
/// failure, never written as 0 or NaN.
class result_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// v when it is finite; otherwise result_error naming `what`.
inline double require_finite_result(std::string_view what, double v) {
    if (!std::isfinite(v))
        throw result_error(
            detail::concat(what, " is ", v, ", not a finite number: the computation failed"));
    return v;
}

inline void require(bool ok, std::string_view what) {
    if (!ok) throw input_error(std::string(what));
}
inline void require_finite(std::string_view name, double v) {
    if (!std::isfinite(v)) throw input_error(detail::concat(name, " must be finite, got ", v));
}
inline void require_positive(std::string_view name, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
        throw input_error(detail::concat(name, " must be > 0, got ", v));
}
inline void require_non_negative(std::string_view name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
        throw input_error(detail::concat(name, " must be >= 0, got ", v));
}
/// lo <= v < hi
inline void require_in_range(std::string_view name, double v, double lo, double hi) {
    if (!(v >= lo && v < hi))
        throw input_error(detail::concat(name, " must be in [", lo, ", ", hi, "), got ", v));
}

} // namespace viscodem
