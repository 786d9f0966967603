#pragma once
// Dynamic shear rheometer (DSR) data from CSV (calibrate/dsr_data.hpp holds what is read), columns
//   temperature_C, angular_frequency_rad_s, storage_modulus_Pa, loss_modulus_Pa
// (extra columns are ignored), one block of rows per temperature, frequencies monotone within a
// block (rising or falling). Every bad value is reported with the file, the line and the column,
// because a silently dropped point would bias the fit without anyone noticing; a temperature whose
// rows come back after another temperature's is refused as a duplicate, since two measurement runs
// at one temperature are not one isotherm.
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/io/csv.hpp"

namespace viscodem::calibrate {

/// Reads a DSR CSV; a temperature with fewer than 3 points (too few for the 4-parameter Burgers
/// fit, which needs 2N >= 4 residuals and some redundancy) is an error naming its lines.
inline DsrData read_dsr_csv(const std::string& path) {
    const CsvTable t = CsvTable::read(path);
    const std::size_t cT = t.column("temperature_C");
    const std::size_t cw = t.column("angular_frequency_rad_s");
    const std::size_t cs = t.column("storage_modulus_Pa");
    const std::size_t cl = t.column("loss_modulus_Pa");
    if (t.rows() == 0) throw input_error(viscodem::detail::concat(path, ": no data rows"));
    auto where = [&](std::size_t r, std::size_t c) {
        return viscodem::detail::concat(path, ": line ", t.line_of(r), ", column '", t.names()[c],
                                        "'");
    };

    struct Block {
        double T;
        std::vector<std::size_t> rows;
    };
    std::vector<Block> blocks;
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double T = t.at(r, cT);
        if (T <= -273.15)
            throw input_error(viscodem::detail::concat(where(r, cT), ": temperature ", T,
                                                       " degC is not above 0 K"));
        for (std::size_t c : {cw, cs, cl})
            if (!(t.at(r, c) > 0.0))
                throw input_error(
                    viscodem::detail::concat(where(r, c), ": must be > 0, got ", t.at(r, c)));
        if (blocks.empty() || blocks.back().T != T) {
            for (const Block& b : blocks)
                if (b.T == T)
                    throw input_error(viscodem::detail::concat(
                        where(r, cT), ": temperature ", T, " degC appears again (its rows were at ",
                        "lines ", t.line_of(b.rows.front()), "-", t.line_of(b.rows.back()),
                        "); duplicate isotherms are not merged"));
            blocks.push_back({T, {}});
        }
        Block& b = blocks.back();
        if (b.rows.size() >= 1) {
            const double prev = t.at(b.rows.back(), cw), w = t.at(r, cw);
            if (w == prev)
                throw input_error(viscodem::detail::concat(where(r, cw), ": frequency ", w,
                                                           " rad/s repeats at ", T, " degC"));
            if (b.rows.size() >= 2) {
                const bool rising = t.at(b.rows[1], cw) > t.at(b.rows[0], cw);
                if ((w > prev) != rising)
                    throw input_error(viscodem::detail::concat(
                        where(r, cw), ": frequency ", w, " rad/s after ", prev, " rad/s at ", T,
                        " degC: the column must be monotone within an isotherm (it was ",
                        rising ? "rising" : "falling", ")"));
            }
        }
        b.rows.push_back(r);
    }

    DsrData d;
    d.source = path;
    for (auto& b : blocks) {
        if (b.rows.size() < 3) {
            std::string lines;
            for (std::size_t r : b.rows)
                lines += (lines.empty() ? "" : ", ") + std::to_string(t.line_of(r));
            throw input_error(viscodem::detail::concat(
                path, ": temperature ", b.T, " degC has ", b.rows.size(), " point(s) (line ", lines,
                "), at least 3 are needed for a Burgers fit"));
        }
        if (t.at(b.rows[1], cw) < t.at(b.rows[0], cw)) std::reverse(b.rows.begin(), b.rows.end());
        Isotherm iso;
        iso.temperature_C = b.T;
        for (std::size_t r : b.rows) {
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

/// Steady-shear viscosity measurements: columns temperature_C, viscosity_Pa_s (a sample column,
/// e.g. sample_initial_boiling_point_C, is kept when named).
inline std::vector<ViscosityPoint> read_viscosity_csv(const std::string& path,
                                                      const std::string& sample_column = "") {
    const CsvTable t = CsvTable::read(path);
    const std::size_t cT = t.column("temperature_C"), cv = t.column("viscosity_Pa_s");
    const bool has_sample = !sample_column.empty();
    const std::size_t cs = has_sample ? t.column(sample_column) : 0;
    if (t.rows() == 0) throw input_error(viscodem::detail::concat(path, ": no data rows"));
    std::vector<ViscosityPoint> out;
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double T = t.at(r, cT), eta = t.at(r, cv);
        if (T <= -273.15)
            throw input_error(viscodem::detail::concat(path, ": line ", t.line_of(r),
                                                       ", column 'temperature_C': temperature ", T,
                                                       " degC is not above 0 K"));
        if (!(eta > 0.0))
            throw input_error(
                viscodem::detail::concat(path, ": line ", t.line_of(r),
                                         ", column 'viscosity_Pa_s': must be > 0, got ", eta));
        out.push_back({has_sample ? t.at(r, cs) : 0.0, T, eta});
    }
    return out;
}

} // namespace viscodem::calibrate
