#pragma once
// doctest::Approx(x).epsilon(e) tolerates e * (1 + |x|): for the small SI values of DEM (seconds
// of contact, joules of a few grains) that is an absolute tolerance that cannot fail. Tests use
// this one, which is relative: |a - x| <= e * max(|a|, |x|), unless a scale is given explicitly.
#include <doctest/doctest.h>

inline doctest::Approx rel_approx(double x) {
    return doctest::Approx(x).scale(0.0);
}
