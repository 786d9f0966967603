#pragma once
// Errors name the quantity and the value, so a bad input reads as a sentence, never as a crash
// or a NaN run.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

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
