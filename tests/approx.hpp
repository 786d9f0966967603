#pragma once
// What the test programs share.
//
// doctest::Approx(x).epsilon(e) tolerates e * (1 + |x|): for the small SI values of DEM (seconds
// of contact, joules of a few grains) that is an absolute tolerance that cannot fail. Tests use
// rel_approx, which is relative: |a - x| <= e * max(|a|, |x|), unless a scale is given explicitly.
#include <doctest/doctest.h>

#include <string>

#include "viscodem/core/error.hpp"

inline doctest::Approx rel_approx(double x) {
    return doctest::Approx(x).scale(0.0);
}

/// The message of the viscodem::input_error that f throws; "" when it throws none.
template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const viscodem::input_error& e) {
        return e.what();
    }
    return "";
}
