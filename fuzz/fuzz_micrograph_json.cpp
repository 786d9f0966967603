// The micrograph's JSON (io/micrograph.hpp, read_micrograph_json) and the JSON reader under it
// (io/json.hpp, nlohmann-json): every value of any document is visited with each accessor.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/sample/image.hpp"

using namespace viscodem;

namespace {

void visit(const Json& v, int depth) {
    const auto guarded = [](auto&& f) { fuzz::expect_success_or_input_error(f); };
    guarded([&] { (void)v.number(); });
    guarded([&] { (void)v.string(); });
    guarded([&] { (void)v.boolean(); });
    guarded([&] { (void)v.size(); });
    guarded([&] { (void)v.at("image"); });
    guarded([&] { (void)v[0]; });
    if (v.is_number()) fuzz::check_finite("JSON number", v.number());
    if (depth > 64) return;
    if (v.kind() == Json::Kind::array)
        for (std::size_t k = 0; k < v.size(); ++k) visit(v[k], depth + 1);
    if (v.is_object())
        for (const auto& [key, member] : v.members()) visit(member, depth + 1);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    fuzz::expect_success_or_input_error([&] { visit(Json::parse(text, "fuzz.json"), 0); });
    const std::string path = fuzz::write_file("micrograph.json", text);
    fuzz::expect_success_or_input_error([&] {
        const MicrographInfo m = read_micrograph_json(path);
        fuzz::check_finite("pixel_size_m", m.pixel_size);
        if (!(m.pixel_size > 0.0)) fuzz::finding("pixel size not > 0 accepted");
        if (m.width < 0 || m.height < 0) fuzz::finding("negative image size accepted");
    });
    return 0;
}
