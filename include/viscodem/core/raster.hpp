#pragma once
// Raster images in memory: what io/png.hpp reads and writes and what the micrograph sampler
// (sample/image.hpp) reads pixels from.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace viscodem {

/// 8-bit RGB pixels, row-major from the top-left corner: pixel (x, y) at 3 (y width + x).
struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;

    std::uint8_t channel(int x, int y, int c) const {
        return rgb[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x)) + std::size_t(c)];
    }
};

/// 16-bit grey pixels (a label map), row-major from the top-left corner.
struct GreyImage16 {
    int width = 0;
    int height = 0;
    std::vector<std::uint16_t> value;

    std::uint16_t at(int x, int y) const {
        return value[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
};

} // namespace viscodem
