#pragma once
// Dynamic shear rheometer (DSR) data: storage and loss moduli vs angular frequency, one isotherm
// per temperature. Read from CSV with columns
//   temperature_C, angular_frequency_rad_s, storage_modulus_Pa, loss_modulus_Pa
// (extra columns are ignored). Every bad value is reported with the file, the line and the column,
// because a silently dropped point would bias the fit without anyone noticing.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "viscodem/core/error.hpp"
#include "viscodem/io/csv.hpp"

namespace viscodem::calibrate {

/// One temperature: points sorted by increasing frequency.
struct Isotherm {
    double temperature_C = 0.0;
    std::vector<double> omega;   ///< angular frequency [rad/s]
    std::vector<double> storage; ///< G' [Pa]
    std::vector<double> loss;    ///< G'' [Pa]
    std::size_t size() const { return omega.size(); }
};

/// Angular-frequency window [lo, hi] in rad/s, both ends included (to a relative 1e-9, so a
/// window written as 0.5 keeps a point stored as 0.4999999999).
struct FrequencyWindow {
    double lo_rad_s = 0.5;
    double hi_rad_s = 500.0;
    bool contains(double omega) const {
        return omega >= lo_rad_s * (1.0 - 1e-9) && omega <= hi_rad_s * (1.0 + 1e-9);
    }
    void validate() const {
        require_positive("frequency window lower end [rad/s]", lo_rad_s);
        require_positive("frequency window upper end [rad/s]", hi_rad_s);
        if (!(hi_rad_s > lo_rad_s))
            throw input_error(detail::concat("frequency window: upper end ", hi_rad_s,
                                             " rad/s must exceed lower end ", lo_rad_s, " rad/s"));
    }
};

/// The points of an isotherm inside a window.
inline Isotherm select(const Isotherm& iso, const FrequencyWindow& w) {
    Isotherm out;
    out.temperature_C = iso.temperature_C;
    for (std::size_t i = 0; i < iso.size(); ++i) {
        if (!w.contains(iso.omega[i])) continue;
        out.omega.push_back(iso.omega[i]);
        out.storage.push_back(iso.storage[i]);
        out.loss.push_back(iso.loss[i]);
    }
    return out;
}

struct DsrData {
    std::string source;              ///< file it was read from
    std::vector<Isotherm> isotherms; ///< sorted by increasing temperature

    /// The isotherm whose temperature is nearest to T (ties: the colder one).
    const Isotherm& nearest(double temperature_C) const {
        require(!isotherms.empty(), "DsrData: no isotherms");
        const Isotherm* best = &isotherms.front();
        for (const auto& iso : isotherms)
            if (std::abs(iso.temperature_C - temperature_C) <
                std::abs(best->temperature_C - temperature_C))
                best = &iso;
        return *best;
    }
    double min_temperature_C() const { return isotherms.front().temperature_C; }
    double max_temperature_C() const { return isotherms.back().temperature_C; }
};

/// Reads a DSR CSV. Rows of one temperature need not be contiguous; a temperature with fewer than
/// 3 points (too few for the 4-parameter Burgers fit, which needs 2N >= 4 residuals and some
/// redundancy) is an error naming its lines.
inline DsrData read_dsr_csv(const std::string& path) {
    const CsvTable t = CsvTable::read(path);
    const std::size_t cT = t.column("temperature_C");
    const std::size_t cw = t.column("angular_frequency_rad_s");
    const std::size_t cs = t.column("storage_modulus_Pa");
    const std::size_t cl = t.column("loss_modulus_Pa");
    if (t.rows() == 0) throw input_error(detail::concat(path, ": no data rows"));

    struct Group {
        double T;
        std::vector<std::size_t> rows;
    };
    std::vector<Group> groups;
    for (std::size_t r = 0; r < t.rows(); ++r) {
        auto where = [&](std::size_t c) {
            return detail::concat(path, ": line ", t.line_of(r), ", column '", t.names()[c], "'");
        };
        const double T = t.at(r, cT);
        if (!std::isfinite(T) || T <= -273.15)
            throw input_error(
                detail::concat(where(cT), ": temperature ", T, " degC is not above 0 K"));
        for (std::size_t c : {cw, cs, cl}) {
            const double v = t.at(r, c);
            if (!(v > 0.0) || !std::isfinite(v))
                throw input_error(detail::concat(where(c), ": must be > 0, got ", v));
        }
        auto g =
            std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.T == T; });
        if (g == groups.end()) {
            groups.push_back({T, {}});
            g = groups.end() - 1;
        }
        g->rows.push_back(r);
    }

    DsrData d;
    d.source = path;
    for (auto& g : groups) {
        if (g.rows.size() < 3) {
            std::string lines;
            for (std::size_t r : g.rows)
                lines += (lines.empty() ? "" : ", ") + std::to_string(t.line_of(r));
            throw input_error(detail::concat(path, ": temperature ", g.T, " degC has ",
                                             g.rows.size(), " point(s) (line ", lines,
                                             "), at least 3 are needed for a Burgers fit"));
        }
        std::sort(g.rows.begin(), g.rows.end(),
                  [&](std::size_t a, std::size_t b) { return t.at(a, cw) < t.at(b, cw); });
        Isotherm iso;
        iso.temperature_C = g.T;
        for (std::size_t r : g.rows) {
            if (!iso.omega.empty() && t.at(r, cw) == iso.omega.back())
                throw input_error(detail::concat(path, ": line ", t.line_of(r), ", column '",
                                                 t.names()[cw], "': frequency ", t.at(r, cw),
                                                 " rad/s repeats at ", g.T, " degC"));
            iso.omega.push_back(t.at(r, cw));
            iso.storage.push_back(t.at(r, cs));
            iso.loss.push_back(t.at(r, cl));
        }
        d.isotherms.push_back(std::move(iso));
    }
    std::sort(d.isotherms.begin(), d.isotherms.end(), [](const Isotherm& a, const Isotherm& b) {
        return a.temperature_C < b.temperature_C;
    });
    return d;
}

} // namespace viscodem::calibrate
