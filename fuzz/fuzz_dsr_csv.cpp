// The rheometer CSVs (calibrate/dsr_data.hpp: read_dsr_csv, read_viscosity_csv, with and without
// a sample column) and CsvTable (io/csv.hpp) underneath them, in both NonFinite modes.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/dsr_csv.hpp"

using namespace viscodem;
using fuzz::check_finite;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = fuzz::write_file("dsr.csv", data, size);
    fuzz::expect_success_or_input_error([&] {
        const CsvTable t = CsvTable::read(path);
        for (std::size_t r = 0; r < t.rows(); ++r)
            for (std::size_t c = 0; c < t.names().size(); ++c) check_finite("CSV cell", t.at(r, c));
    });
    fuzz::expect_success_or_input_error(
        [&] { (void)CsvTable::read(path, CsvTable::NonFinite::accept); });
    fuzz::expect_success_or_input_error([&] {
        const calibrate::DsrData d = calibrate::read_dsr_csv(path);
        if (d.isotherms.empty()) fuzz::finding("read_dsr_csv accepted a file without isotherms");
        for (std::size_t k = 0; k < d.isotherms.size(); ++k) {
            const calibrate::Isotherm& iso = d.isotherms[k];
            check_finite("isotherm temperature", iso.temperature_C);
            if (k > 0 && !(iso.temperature_C > d.isotherms[k - 1].temperature_C))
                fuzz::finding("isotherms not sorted by rising temperature");
            if (iso.size() < 3) fuzz::finding("isotherm with fewer than 3 points accepted");
            for (std::size_t i = 0; i < iso.size(); ++i) {
                check_finite("angular frequency", iso.omega[i]);
                check_finite("storage modulus", iso.storage[i]);
                check_finite("loss modulus", iso.loss[i]);
                if (!(iso.omega[i] > 0.0 && iso.storage[i] > 0.0 && iso.loss[i] > 0.0))
                    fuzz::finding("non-positive DSR value accepted");
                if (i > 0 && !(iso.omega[i] > iso.omega[i - 1]))
                    fuzz::finding("frequencies not rising within an isotherm");
            }
        }
    });
    for (const char* sample : {"", "sample_initial_boiling_point_C"})
        fuzz::expect_success_or_input_error([&] {
            for (const auto& p : calibrate::read_viscosity_csv(path, sample)) {
                check_finite("viscosity sample column", p.sample);
                check_finite("viscosity temperature", p.temperature_C);
                check_finite("viscosity", p.viscosity_Pa_s);
            }
        });
    return 0;
}
