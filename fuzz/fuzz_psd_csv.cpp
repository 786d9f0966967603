// The sieve curve (sample/psd.hpp, read_sieve_csv) and what the PSD sample does with it first:
// the fines cut and the curve's sizes (D10, D50).
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/sample/psd.hpp"

using namespace viscodem;
using fuzz::check_finite;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = fuzz::write_file("psd.csv", data, size);
    fuzz::expect_success_or_input_error([&] {
        const SieveCurve c = read_sieve_csv(path);
        for (std::size_t k = 0; k < c.opening.size(); ++k) {
            check_finite("sieve opening", c.opening[k]);
            check_finite("percent passing", c.passing[k]);
        }
        for (double pct : {c.passing.front(), 50.0, 100.0})
            if (pct >= c.passing.front()) check_finite("size_at", c.size_at(pct));
        const SieveCurve f = without_fines(c);
        for (std::size_t k = 0; k < f.opening.size(); ++k) {
            check_finite("opening without fines", f.opening[k]);
            check_finite("passing without fines", f.passing[k]);
        }
        // A curve the reader accepted gives a valid curve without fines, or a refusal from
        // without_fines itself (everything passes the cut); never an invalid curve.
        try {
            f.validate("curve without fines");
        } catch (const input_error& e) {
            fuzz::finding(std::string("without_fines made an invalid curve: ") + e.what());
        }
    });
    return 0;
}
