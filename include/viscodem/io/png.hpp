#pragma once
// PNG in and out through stb (Debian libstb-dev). stb is a single-file library: its
// implementation must be compiled in exactly one translation unit of each program. Do that by
// writing, in one .cpp only, before any viscodem include:
//
//   #define VISCODEM_PNG_IMPLEMENTATION
//   #include "viscodem/io/png.hpp"
//
// (equivalently define STB_IMAGE_IMPLEMENTATION and STB_IMAGE_WRITE_IMPLEMENTATION there, or
// link Debian's compiled libstb with -lstb and define neither).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#ifdef VISCODEM_PNG_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_ONLY_PNG
#endif
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "viscodem/core/error.hpp"
#include "viscodem/core/raster.hpp"

namespace viscodem {

namespace detail {
/// A PNG file's bytes for stb, less its empty IDAT chunks, after checking that every chunk up to
/// IEND fits in the file. Inputs found by fuzz/fuzz_png: stb 2.27 copies each IDAT into a buffer
/// it allocates at the first non-empty one, so an empty first IDAT (whole, or cut off after its
/// header) made it call memcpy with a null destination (undefined behaviour, and a licence for
/// the compiler to drop stb's later "no IDAT" check); and it grows that buffer to the length a
/// chunk claims before reading it, so 359 bytes claiming a 1.4 GB IDAT made it allocate 2 GB.
/// An empty IDAT holds no image data; all else goes to stb as it is.
inline std::vector<unsigned char> png_file_for_stb(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw input_error(concat("cannot read PNG '", path, "': can't fopen"));
    const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), {});
    if (b.size() > std::size_t(std::numeric_limits<int>::max()))
        throw input_error(concat("cannot read PNG '", path, "': larger than 2 GB"));
    constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    constexpr std::size_t head = 8, crc = 4; // chunk: length, type, data, CRC
    if (b.size() < sizeof signature || std::memcmp(b.data(), signature, sizeof signature) != 0)
        return b; // not a PNG: stb says so
    std::size_t at = sizeof signature;
    std::vector<unsigned char> out(b.begin(), b.begin() + std::ptrdiff_t(at));
    while (at + head <= b.size()) {
        const std::size_t length = std::size_t(b[at]) << 24 | std::size_t(b[at + 1]) << 16 |
                                   std::size_t(b[at + 2]) << 8 | std::size_t(b[at + 3]);
        std::string type(b.begin() + std::ptrdiff_t(at + 4), b.begin() + std::ptrdiff_t(at + 8));
        for (char& c : type)
            if (c < 0x20 || c > 0x7e) c = '?';
        if (type == "IEND") break; // stb reads no further
        if (length + crc > b.size() - at - head)
            throw input_error(concat("cannot read PNG '", path, "': its '", type,
                                     "' chunk at byte ", at, " claims ", length,
                                     " bytes of data, but the file ends ", b.size() - at - head,
                                     " bytes after the chunk's header: truncated or corrupt"));
        if (length != 0 || type != "IDAT")
            out.insert(out.end(), b.begin() + std::ptrdiff_t(at),
                       b.begin() + std::ptrdiff_t(at + head + length + crc));
        at += head + length + crc;
    }
    out.insert(out.end(), b.begin() + std::ptrdiff_t(at), b.end());
    return out;
}

/// Why stb refused the last image, printable. An unknown chunk's reason quotes the chunk type's
/// raw bytes (control characters and NULs in the fuzzer's files, fuzz/fuzz_png), and a few of
/// stb's refusals set no reason at all (then the pointer is null, or an earlier file's).
inline std::string stb_reason() {
    const char* why = stbi_failure_reason();
    std::string out = why ? why : "";
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
    return out.empty() || out.find_first_not_of('?') == std::string::npos ? "corrupt PNG" : out;
}
} // namespace detail

/// Any PNG as 8-bit RGB (grey and palette images are expanded, alpha dropped).
inline RgbImage read_png_rgb(const std::string& path) {
    int w = 0, h = 0, n = 0;
    const std::vector<unsigned char> file = detail::png_file_for_stb(path);
    unsigned char* p = stbi_load_from_memory(file.data(), int(file.size()), &w, &h, &n, 3);
    if (!p)
        throw input_error(detail::concat("cannot read PNG '", path, "': ", detail::stb_reason()));
    RgbImage img{w, h, std::vector<std::uint8_t>(p, p + std::size_t(w) * std::size_t(h) * 3)};
    stbi_image_free(p);
    return img;
}

/// A one-channel PNG as 16-bit values (8-bit files are widened by stb: v * 257).
inline GreyImage16 read_png_grey16(const std::string& path) {
    int w = 0, h = 0, n = 0;
    const std::vector<unsigned char> file = detail::png_file_for_stb(path);
    stbi_us* p = stbi_load_16_from_memory(file.data(), int(file.size()), &w, &h, &n, 1);
    if (!p)
        throw input_error(detail::concat("cannot read PNG '", path, "': ", detail::stb_reason()));
    if (n != 1) {
        stbi_image_free(p);
        throw input_error(
            detail::concat("label PNG '", path, "' has ", n, " channels; a grey label map has 1"));
    }
    GreyImage16 img{w, h, std::vector<std::uint16_t>(p, p + std::size_t(w) * std::size_t(h))};
    stbi_image_free(p);
    return img;
}

inline void write_png_rgb(const std::string& path, const RgbImage& img) {
    require(img.rgb.size() == std::size_t(img.width) * std::size_t(img.height) * 3,
            "write_png_rgb: pixel buffer size differs from width * height * 3");
    if (!stbi_write_png(path.c_str(), img.width, img.height, 3, img.rgb.data(), img.width * 3))
        throw input_error(detail::concat("cannot write PNG '", path, "'"));
}

/// 16-bit grey PNG. stb writes 8 bits only, so this writes the PNG itself (stored deflate
/// blocks, no compression): adequate for test fixtures and label maps of modest size.
inline void write_png_grey16(const std::string& path, const GreyImage16& img);

namespace detail {
inline std::uint32_t png_crc(const std::uint8_t* data, std::size_t n, std::uint32_t crc) {
    static const auto table = [] {
        std::vector<std::uint32_t> t(256);
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
    return crc;
}
inline void put_u32(std::vector<std::uint8_t>& v, std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(std::uint8_t(x >> s));
}
inline void png_chunk(std::vector<std::uint8_t>& out, const char* type,
                      const std::vector<std::uint8_t>& data) {
    put_u32(out, std::uint32_t(data.size()));
    std::vector<std::uint8_t> body(type, type + 4);
    body.insert(body.end(), data.begin(), data.end());
    out.insert(out.end(), body.begin(), body.end());
    put_u32(out, png_crc(body.data(), body.size(), 0xFFFFFFFFu) ^ 0xFFFFFFFFu);
}
} // namespace detail

inline void write_png_grey16(const std::string& path, const GreyImage16& img) {
    require(img.value.size() == std::size_t(img.width) * std::size_t(img.height),
            "write_png_grey16: pixel buffer size differs from width * height");
    std::vector<std::uint8_t> raw; // filter byte 0 + big-endian samples, per row
    for (int y = 0; y < img.height; ++y) {
        raw.push_back(0);
        for (int x = 0; x < img.width; ++x) {
            raw.push_back(std::uint8_t(img.at(x, y) >> 8));
            raw.push_back(std::uint8_t(img.at(x, y) & 0xFFu));
        }
    }
    std::vector<std::uint8_t> z{0x78, 0x01}; // zlib header, stored blocks
    std::uint32_t a = 1, b = 0;
    for (std::uint8_t c : raw) {
        a = (a + c) % 65521u;
        b = (b + a) % 65521u;
    }
    for (std::size_t pos = 0; pos < raw.size() || pos == 0;) {
        const std::size_t len = std::min<std::size_t>(65535, raw.size() - pos);
        const bool last = pos + len >= raw.size();
        z.push_back(last ? 1 : 0);
        z.push_back(std::uint8_t(len & 0xFFu));
        z.push_back(std::uint8_t(len >> 8));
        z.push_back(std::uint8_t(~len & 0xFFu));
        z.push_back(std::uint8_t((~len >> 8) & 0xFFu));
        z.insert(z.end(), raw.begin() + std::ptrdiff_t(pos),
                 raw.begin() + std::ptrdiff_t(pos + len));
        pos += len;
        if (last) break;
    }
    detail::put_u32(z, (b << 16) | a);
    std::vector<std::uint8_t> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    std::vector<std::uint8_t> ihdr;
    detail::put_u32(ihdr, std::uint32_t(img.width));
    detail::put_u32(ihdr, std::uint32_t(img.height));
    ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0}); // 16-bit grey, deflate, no filter, no interlace
    detail::png_chunk(out, "IHDR", ihdr);
    detail::png_chunk(out, "IDAT", z);
    detail::png_chunk(out, "IEND", {});
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw input_error(detail::concat("cannot write PNG '", path, "'"));
    const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
    std::fclose(f);
    if (!ok) throw input_error(detail::concat("cannot write PNG '", path, "'"));
}

} // namespace viscodem
