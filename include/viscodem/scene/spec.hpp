#pragma once
// A scene: a box or a periodic cell of discs, a contact law per phase pair, and stages (pour,
// servo to a stress, hold, haversine load) run one after the other. The plain description;
// scene/read.hpp fills it from a TOML file, scene/run.hpp builds and runs it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/core/assembly.hpp"
#include "viscodem/core/auto_time_step.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/io/vtk.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/scene/laws.hpp"

namespace viscodem::scene {

/// Discs of one phase and density: listed one by one, or drawn by mass from a sieve curve.
struct DiscGroup {
    PhaseId phase = phase::quartz;
    double density = 0.0;            ///< [kg/m^3]
    std::vector<DiscSpec> listed;    ///< centre, radius, velocity (phase and density: the group's)
    std::optional<SieveCurve> sieve; ///< or sizes by mass from this curve (openings in m) ...
    double area_fraction = 0.0;      ///< ... filling this fraction of the domain's area [-]
    std::string where;               ///< where it was given ("discs[1], line 12"), for messages
};

enum class StageType { pour, servo, hold, haversine };
inline constexpr std::array<std::string_view, 4> stage_type_names = {"pour", "servo", "hold",
                                                                     "haversine"};

/// The box walls by name, in the order Assembly::add_box_walls creates them.
inline constexpr std::array<std::string_view, 4> wall_names = {"bottom", "right", "top", "left"};

struct Stage {
    StageType type = StageType::hold;
    std::string name;          ///< the stem of its CSV file
    double duration = 0.0;     ///< [s]: the longest a pour or servo may take; a hold's length
    double local_damping = 0.; ///< PFC local damping alpha of the bodies in [0, 1)
    double csv_interval = 0.0; ///< [s] between CSV rows; 0: every 100 steps
    double vtk_interval = 0.0; ///< [s] between VTK snapshots; 0: the stage's end only
    // pour: done when the kinetic energy is below this fraction of the potential energy the
    // stage has released (or at `duration`).
    double kinetic_energy_ratio = 1e-6;
    // servo: the walls of `walls` are platens pushed to `stress` until each is within
    // `tolerance` of it and the kinetic energy is below `settle_ratio` of the stored elastic
    // energy, for five checks 10 steps apart in a row; not reached within `duration` is a
    // failure.
    double stress = 0.0;              ///< [Pa], compression positive
    double tolerance = 0.005;         ///< relative [-]
    double settle_ratio = 1e-4;       ///< kinetic / stored energy [-]
    std::vector<std::size_t> walls{}; ///< box wall indices (wall_names)
    double max_wall_velocity = 0.1;   ///< [m/s], cap on a platen's speed
    double platen_damping = 0.7;      ///< local damping of the platens' motion in [0, 1)
    // haversine: the top platen under seating + amplitude (1 - cos 2 pi f t) / 2 for `cycles`
    // periods; the side walls fixed, or platens at `confining_stress` where that is > 0.
    double seating_stress = 0.0;   ///< [Pa] >= 0
    double amplitude = 0.0;        ///< [Pa] > 0
    double frequency = 0.0;        ///< [Hz] > 0
    double cycles = 0.0;           ///< [-] > 0
    double confining_stress = 0.0; ///< [Pa]; 0: side walls fixed
    double platen_mass = 0.0;      ///< [kg] per platen; 0: automatic (boundary/platen.hpp)
    std::string where;             ///< "stages[2], line 30", for messages
};

struct Output {
    double csv_interval = 0.0; ///< [s]; 0: every 100 steps (a stage may set its own)
    double vtk_interval = 0.0; ///< [s]; 0: at the start and at each stage's end only
    bool vtk = true;
    VtkFormat vtk_format = VtkFormat::binary;
    /// Where the packing fraction is measured: x0, y0, x1, y1 as fractions of the box as it is
    /// at each row (a periodic cell: the whole cell only).
    std::array<double, 4> packing_window{0.0, 0.0, 1.0, 1.0};
};

struct Spec {
    std::string source = "scene"; ///< the config's name, for messages
    bool periodic = false;        ///< a periodic cell (no walls) rather than a box
    double width = 0.0;           ///< [m], of the box's inside or the cell
    double height = 0.0;          ///< [m]
    double thickness = 1.0;       ///< out-of-plane t [m]
    double time_step = 0.0;       ///< [s], fixed; 0 with auto_time_step
    /// dt kept at a fraction of dt_crit (time_step_fraction, max_time_step_s, min_time_step_s);
    /// empty: time_step is fixed.
    std::optional<AutoTimeStep> auto_time_step;
    /// Where time_step_s or time_step_fraction was given, for the messages about the step.
    std::optional<std::size_t> time_step_line;
    Vec2 gravity{}; ///< [m/s^2]
    int threads = 1;
    std::uint64_t seed = 1;    ///< sieve-curve draws and lattice places
    double lattice_gap = 0.05; ///< sample/lattice.hpp
    std::string domain_where;  ///< where the box or cell was given
    std::vector<DiscGroup> discs;
    LawParams laws{};                                ///< per rule of Laws; unset: none given
    std::array<std::string, Laws::size> law_where{}; ///< where each was given
    std::vector<Stage> stages;
    Output output;
};

/// A phase pair that occurs in the scene (two disc phases present, or a disc phase and the walls
/// of a box) and has no law, if there is one.
inline std::optional<std::pair<PhaseId, PhaseId>> uncovered_pair(const Spec& s) {
    std::array<bool, phase::max_phases> present{};
    for (const DiscGroup& g : s.discs)
        if (!g.listed.empty() || g.sieve) present[g.phase] = true;
    if (!s.periodic) present[phase::wall] = true;
    for (PhaseId a : disc_phases)
        for (PhaseId b : {phase::quartz, phase::bitumen, phase::water, phase::wall})
            if (present[a] && present[b] && !Law::is_set(s.laws[rule_of(a, b)]))
                return std::pair{a, b};
    return std::nullopt;
}

/// The groups that bring a phase, for a message ("discs[1], line 12").
inline std::string where_phase(const Spec& s, PhaseId p) {
    if (p == phase::wall) return s.domain_where;
    std::string out;
    for (const DiscGroup& g : s.discs)
        if (g.phase == p) out += (out.empty() ? "" : "; ") + g.where;
    return out;
}

} // namespace viscodem::scene
