#pragma once
// A sieve curve (sample/psd.hpp) from CSV.
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "viscodem/io/csv.hpp"
#include "viscodem/sample/psd.hpp"

namespace viscodem {

/// Reads `sieve_opening_mm,percent_passing` (any row order; '#' comments allowed).
inline SieveCurve read_sieve_csv(const std::string& path) {
    const CsvTable t = CsvTable::read(path);
    const auto d = t.values("sieve_opening_mm");
    const auto p = t.values("percent_passing");
    std::vector<std::size_t> order(d.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return d[a] < d[b]; });
    SieveCurve c;
    for (auto k : order) {
        c.opening.push_back(d[k] * 1e-3);
        c.passing.push_back(p[k]);
    }
    c.validate(path);
    return c;
}

} // namespace viscodem
