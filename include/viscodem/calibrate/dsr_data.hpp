#pragma once
// Dynamic shear rheometer (DSR) data: storage and loss moduli vs angular frequency, one isotherm
// per temperature, and steady-shear viscosities. io/dsr_csv.hpp reads both from CSV.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "viscodem/core/error.hpp"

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
            throw input_error(viscodem::detail::concat("frequency window: upper end ", hi_rad_s,
                                                       " rad/s must exceed lower end ", lo_rad_s,
                                                       " rad/s"));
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

/// A steady-shear viscosity measurement (read_viscosity_csv, io/dsr_csv.hpp). Used to check a
/// shift law against measured numbers, not to fit it.
struct ViscosityPoint {
    double sample = 0.0; ///< value of the sample column (0 without one)
    double temperature_C = 0.0;
    double viscosity_Pa_s = 0.0;
};

} // namespace viscodem::calibrate
