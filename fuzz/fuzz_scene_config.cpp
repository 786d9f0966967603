// The scene runner's TOML reader (scene/read.hpp, examples/scene), then, for scenes small
// enough to be quick, the assembly it builds (sieve-curve sizes on a lattice, listed discs) and
// the laws' own checks: what the reader accepts must build or be refused, with finite values.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string_view>

#include "fuzz_common.hpp"
#include "viscodem/io/config.hpp"
#include "viscodem/scene/read.hpp"
#include "viscodem/scene/run.hpp"

using namespace viscodem;
using fuzz::check_finite;

namespace {
void scene_config(std::string_view text) {
    Config cfg = Config::parse(text, "scene.toml");
    const scene::Spec s = scene::read_scene(cfg);
    for (double v : {s.width, s.height, s.thickness, s.time_step, s.gravity.x, s.gravity.y})
        check_finite("scene value", v);
    for (const auto& law : s.laws) scene::Law::validate(law);
    for (const scene::Stage& st : s.stages)
        for (double v : {st.duration, st.local_damping, st.csv_interval, st.vtk_interval, st.stress,
                         st.amplitude, st.frequency, st.cycles})
            check_finite("stage value", v);
    // Building is as slow as the scene is large: only small ones (an upper bound on the count).
    double most = 0.0;
    for (const scene::DiscGroup& g : s.discs) {
        most += double(g.listed.size());
        if (g.sieve)
            most += g.area_fraction * s.width * s.height /
                    (std::numbers::pi / 4.0 * g.sieve->opening.front() * g.sieve->opening.front());
    }
    if (most > 2000.0) return;
    const Assembly a = scene::build_assembly(s);
    for (std::size_t b = 0; b < a.body_count(); ++b) {
        check_finite("disc x", a.body_position[b].x);
        check_finite("disc y", a.body_position[b].y);
        check_finite("disc mass", a.body_mass[b]);
    }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    fuzz::expect_success_or_input_error([&] { scene_config(text); });
    return 0;
}
