// A micrograph sample end to end (io/micrograph.hpp, sample/image.hpp): the JSON, the phase-map PNG
// and the optional label PNG, then the sample built from them. The input holds the three files one
// after the other, split at the marker line below; the JSON names them phases.png and
// labels.png (other names are simply missing files).
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_assembly_check.hpp"
#include "fuzz_common.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/sample/image.hpp"

using namespace viscodem;
using fuzz::check_finite;

namespace {

constexpr std::string_view marker = "\n--viscodem-fuzz-part--\n";

// Building is linear in the pixels and slow only because a large map is a large sample: every
// branch shows on a small map, and a large one would spend the fuzzer's time on one input.
constexpr std::size_t max_pixels = 96 * 96;

void check_sample(const MicrographSample& s) {
    fuzz::check_assembly(s.assembly);
    for (const PhaseFractions& f : {s.image_fractions, s.drawn_fractions, s.sample_fractions})
        for (double v : {f.quartz, f.bitumen, f.water, f.air}) check_finite("phase fraction", v);
    check_finite("water area", s.water_area);
    for (const WaterRegion& w : s.water) {
        check_finite("water region area", w.area);
        check_finite("water region centroid x", w.centroid.x);
        check_finite("water region centroid y", w.centroid.y);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    std::vector<std::string_view> part;
    for (std::size_t at = 0;;) {
        const std::size_t next = all.find(marker, at);
        part.push_back(all.substr(at, next == all.npos ? all.npos : next - at));
        if (next == all.npos || part.size() == 3) break;
        at = next + marker.size();
    }
    const std::string json = fuzz::write_file("micrograph.json", part[0]);
    fuzz::write_file("phases.png", part.size() > 1 ? part[1] : std::string_view());
    fuzz::write_file("labels.png", part.size() > 2 ? part[2] : std::string_view());

    // sample_from_micrograph(json, options) in its steps, to skip large maps before building.
    fuzz::expect_success_or_input_error([&] {
        const MicrographInfo info = read_micrograph_json(json);
        const RgbImage img = read_png_rgb(info.image);
        if (std::size_t(img.width) * std::size_t(img.height) > max_pixels) return;
        GreyImage16 labels;
        if (!info.grain_labels.empty()) labels = read_png_grey16(info.grain_labels);
        const GreyImage16* l = info.grain_labels.empty() ? nullptr : &labels;
        MicrographOptions opt;
        check_sample(sample_from_micrograph(img, l, info, opt));
        // Water films: the other path through the map.
        opt.water_mass_fraction = 0.03;
        check_sample(sample_from_micrograph(img, l, info, opt));
    });
    return 0;
}
