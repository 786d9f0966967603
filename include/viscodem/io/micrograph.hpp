#pragma once
// A segmented micrograph from files: the JSON beside it (pixel size, phase colours, the image
// files; io/json.hpp), the phase-map PNG and the optional 16-bit grain-label PNG (io/png.hpp),
// and the phase map of an assembly written back as a PNG. The sampling itself is
// sample/image.hpp.
//
// Uses io/png.hpp: define VISCODEM_PNG_IMPLEMENTATION in exactly one .cpp (see png.hpp).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/io/json.hpp"
#include "viscodem/io/png.hpp"
#include "viscodem/sample/image.hpp"

namespace viscodem {

/// Reads the JSON beside a micrograph: image (phase map PNG), grain_labels (label PNG, optional),
/// pixel_size_m, width_px and height_px (optional), synthetic (optional), phases (the RGB colour
/// of quartz, bitumen, water and air). Unknown phases are refused.
inline MicrographInfo read_micrograph_json(const std::string& path) {
    const Json j = Json::read(path);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    MicrographInfo m;
    m.image = (dir / j.at("image").string()).string();
    if (j.has("grain_labels") && j.at("grain_labels").kind() != Json::Kind::null)
        m.grain_labels = (dir / j.at("grain_labels").string()).string();
    m.pixel_size = j.at("pixel_size_m").number();
    require_positive(j.at("pixel_size_m").where() + " [m]", m.pixel_size);
    // Checked before the conversion: a double beyond int's range does not convert (found by
    // fuzz/fuzz_micrograph_json: "height_px": 75044...4 with 94 digits).
    const auto pixels = [&](const char* key) {
        const Json& v = j.at(key);
        const double n = v.number();
        if (!(n >= 1.0 && n <= double(std::numeric_limits<int>::max()) && n == std::floor(n)))
            throw input_error(
                detail::concat(v.where(), " must be a whole number of pixels >= 1, got ", n));
        return int(n);
    };
    if (j.has("width_px")) m.width = pixels("width_px");
    if (j.has("height_px")) m.height = pixels("height_px");
    if (j.has("synthetic")) m.synthetic = j.at("synthetic").boolean();
    const Json& ph = j.at("phases");
    const auto colour = [&](const char* name) {
        const Json& c = ph.at(name);
        require(c.kind() == Json::Kind::array && c.size() == 3,
                c.where() + " must be an array of 3 values [R, G, B]");
        Rgb rgb{};
        for (std::size_t k = 0; k < 3; ++k) {
            const double v = c[k].number();
            if (!(v >= 0 && v <= 255 && v == std::floor(v)))
                throw input_error(
                    detail::concat(c[k].where(), " must be an integer in [0, 255], got ", v));
            rgb[k] = std::uint8_t(v);
        }
        return rgb;
    };
    m.colours = {colour("quartz"), colour("bitumen"), colour("water"), colour("air")};
    for (const auto& [key, value] : ph.members())
        if (key != "quartz" && key != "bitumen" && key != "water" && key != "air")
            throw input_error(detail::concat(value.where(), ": unknown phase '", key,
                                             "' (known: quartz, bitumen, water, air)"));
    return m;
}

/// Reads the JSON, the phase map and (when the JSON names one) the label map, and builds the
/// sample.
inline MicrographSample sample_from_micrograph(const std::string& json_path,
                                               const MicrographOptions& opt) {
    const MicrographInfo info = read_micrograph_json(json_path);
    const RgbImage img = read_png_rgb(info.image);
    if (info.grain_labels.empty()) return sample_from_micrograph(img, nullptr, info, opt);
    const GreyImage16 labels = read_png_grey16(info.grain_labels);
    return sample_from_micrograph(img, &labels, info, opt);
}

/// Draws the assembly as a phase map (phase_image, sample/image.hpp) into the PNG `path` and
/// returns the fractions of its pixels.
inline PhaseFractions write_phase_png(const Assembly& a, const std::string& path, double pixel_size,
                                      std::span<const WaterRegion> water = {}, Vec2 lower = {},
                                      Vec2 upper = {}, const PhaseColours& colours = {}) {
    const PhaseImage drawn = phase_image(a, pixel_size, water, lower, upper, colours);
    write_png_rgb(path, drawn.image);
    return drawn.fractions;
}

} // namespace viscodem
