// Writes the fuzzers' seed corpora into fuzz/corpus/<harness>/: copies of the shipped inputs
// (configs, CSVs, the micrograph's JSON), small crops of the shipped micrograph as PNGs, and a
// small sample file saved by the engine. Small seeds on purpose: libFuzzer mutates faster on
// short inputs, and the corpora stay far below 1 MB.
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
namespace fs = std::filesystem;

namespace {

const fs::path root = VISCODEM_SOURCE_DIR;
const fs::path corpus = root / "fuzz" / "corpus";

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}
void put(const std::string& harness, const std::string& name, const std::string& bytes) {
    fs::create_directories(corpus / harness);
    std::ofstream(corpus / harness / name, std::ios::binary) << bytes;
}
void copy(const std::string& harness, const fs::path& from) {
    put(harness, from.parent_path().filename().string() + "_" + from.filename().string(),
        slurp(root / from));
}

RgbImage crop(const RgbImage& img, int x0, int y0, int w, int h) {
    RgbImage out{w, h, {}};
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x)
            for (int c = 0; c < 3; ++c) out.rgb.push_back(img.channel(x, y, c));
    return out;
}
GreyImage16 crop(const GreyImage16& img, int x0, int y0, int w, int h) {
    GreyImage16 out{w, h, {}};
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) out.value.push_back(img.at(x, y));
    return out;
}
template <class Image, class Write>
std::string png_bytes(const Image& img, Write write) {
    const fs::path tmp = fs::temp_directory_path() / "viscodem_make_corpus.png";
    write(tmp.string(), img);
    std::string bytes = slurp(tmp);
    fs::remove(tmp);
    return bytes;
}

// A few discs and a two-pebble clump in a walled box, stepped until contacts have history.
std::string sample_text() {
    Assembly a;
    const double r = 1e-3, rho = 2650.0;
    for (int k = 0; k < 5; ++k)
        a.add_disc({.center = {(2 * k + 1) * 0.98 * r, r}, .radius = r, .density = rho});
    const PebbleSpec p[2] = {{{2.0 * r, 2.9 * r}, r}, {{3.9 * r, 2.9 * r}, r}};
    const double m1 = rho * 3.141592653589793 * r * r;
    a.add_rigid_body(p, {2.0 * m1, {2.95 * r, 2.9 * r}, 2.0 * (0.5 * m1 * r * r + m1 * r * r)});
    a.add_box_walls({-0.01 * r, -0.01 * r}, {10 * r, 5 * r});
    using Laws =
        ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;
    const Laws::params_type params{Linear::Params{.normal_stiffness = 1e7,
                                                  .tangential_stiffness = 5e6,
                                                  .friction = 0.5,
                                                  .normal_damping_ratio = 0.1},
                                   Linear::Params{.normal_stiffness = 1e7}};
    Simulation<Laws> sim(a, params, {.time_step = 1e-6, .gravity = {0.0, -9.81}, .log = nullptr});
    for (int k = 0; k < 20; ++k) sim.step();
    const fs::path tmp = fs::temp_directory_path() / "viscodem_make_corpus.vds";
    save_sample(sim, tmp.string());
    std::string text = slurp(tmp);
    fs::remove(tmp);
    return text;
}

} // namespace

int main() try {
    for (const char* f :
         {"examples/burgers_verification/default.toml", "examples/calibrate_bitumen/config.toml",
          "examples/capillary_curve/capillary_curve.toml", "examples/oil_sand_sample/quick.toml",
          "examples/oil_sand_cyclic/quick.toml"})
        copy("fuzz_config", f);
    for (const char* f :
         {"examples/burgers_verification/default.toml", "examples/calibrate_bitumen/config.toml",
          "examples/capillary_curve/capillary_curve.toml"})
        copy("fuzz_example_configs", f);
    for (const char* f : {"examples/scene/pour_servo.toml", "examples/scene/burgers_haversine.toml",
                          "examples/scene/periodic_pairs.toml"})
        copy("fuzz_scene_config", f);
    for (const char* f :
         {"examples/oil_sand_sample/oil_sand_sample.toml", "examples/oil_sand_sample/quick.toml",
          "examples/oil_sand_cyclic/quick.toml", "examples/oil_sand_cyclic/psd.toml",
          "examples/oil_sand_cyclic/temperature_sweep.toml", "examples/oil_sand_cyclic/sweep.toml",
          "tests/sweep_cyclic.toml"})
        copy("fuzz_oilsand_config", f);
    for (const char* f : {"data/bitumen_dsr.csv", "data/athabasca_bitumen_viscosity.csv",
                          "tests/data/dsr_three_isotherms.csv"})
        copy("fuzz_dsr_csv", f);
    copy("fuzz_psd_csv", "data/athabasca_psd.csv");
    copy("fuzz_micrograph_json", "data/oil_sand_micrograph.json");

    // A corner of the map with all four phases and several grains.
    const RgbImage map = read_png_rgb((root / "data/oil_sand_micrograph.png").string());
    const GreyImage16 grains =
        read_png_grey16((root / "data/oil_sand_micrograph_grains.png").string());
    const int x0 = 420, y0 = 300, w = 48, h = 40;
    const std::string map_png = png_bytes(crop(map, x0, y0, w, h), write_png_rgb);
    const std::string grains_png = png_bytes(crop(grains, x0, y0, w, h), write_png_grey16);
    put("fuzz_png", "phases.png", map_png);
    put("fuzz_png", "labels.png", grains_png);
    put("fuzz_png", "tiny.png", png_bytes(crop(map, x0, y0, 4, 3), write_png_rgb));

    const std::string marker = "\n--viscodem-fuzz-part--\n";
    const std::string json = detail::concat(
        "{\"image\": \"phases.png\", \"grain_labels\": \"labels.png\", \"pixel_size_m\": 4e-06,\n"
        " \"width_px\": ",
        w, ", \"height_px\": ", h,
        ", \"synthetic\": true,\n \"phases\": {\"quartz\": [205, 200, 190], \"bitumen\": [25, 22, "
        "20],\n  \"water\": [40, 110, 230], \"air\": [255, 255, 255]}}\n");
    put("fuzz_micrograph", "labelled", json + marker + map_png + marker + grains_png);
    std::string unlabelled = json;
    unlabelled.replace(unlabelled.find("\"labels.png\""), 12, "null");
    put("fuzz_micrograph", "unlabelled", unlabelled + marker + map_png);

    // The harness appends the checksum line itself, except to inputs that start with '!'. The
    // corpus keeps older format versions beside these (legacy_v1, legacy_v2: the same sample
    // saved by earlier builds), since the loader still reads them.
    const std::string text = sample_text();
    const std::string body = text.substr(0, text.rfind("checksum "));
    put("fuzz_sample_file", "sample", body);
    put("fuzz_sample_file", "raw", "!" + text);
    std::cout << "wrote " << corpus.string() << "\n";
    return 0;
} catch (const std::exception& e) {
    std::cerr << "fuzz_make_corpus: " << e.what() << "\n";
    return 1;
}
