#pragma once
// The oil-sand model: one law set, every parameter with its source, and the function that turns
// parameters and a temperature into the law set's parameter tuple.
//
// Phases and the three contact types of the paper:
//   quartz   clump pebbles (dry);
//   water    clump pebbles (quartz) wetted by a water region: they keep the quartz density. Only
//            quartz pebbles are ever marked water, never bitumen discs, so that
//              quartz-quartz, water-quartz, water-water   linear + squeeze film (+ bridge where
//              wet), bitumen-bitumen, bitumen-quartz           Burgers + bulk (excluded volume),
//              bitumen-water (= wet quartz)              Burgers + bulk + bridge
//            hold exactly: a wet bitumen disc would meet quartz through the water-quartz rule
//            (linear) and bitumen through the bitumen-water rule (a bridge inside bitumen);
//   bitumen  bitumen discs;
//   wall     walls (linear, frictionless).
//
// Warm bitumen is a fluid in shear and nearly incompressible: each disc resists losing area past
// what it shared with its partners as built, with the bitumen's bulk modulus
// (contact/excluded_volume.hpp), and grains that approach through bitumen meet a squeeze film of
// the calibrated bitumen (contact/squeeze_film.hpp). Grain pairs that touch dry as built carry no
// film (linear only).
//
//   auto cal = oilsand::calibrate_bitumen(p);            // SYNTHETIC DSR data (data/README.md)
//   auto laws = oilsand::law_parameters(p, cal, bridge_volume);
//   Simulation<oilsand::OilSandLaws, ...> sim(assembly, laws, settings, ...);
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>

#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/calibrate/micro_macro.hpp"
#include "viscodem/calibrate/tts.hpp"
#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/capillary.hpp"
#include "viscodem/contact/excluded_volume.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/contact/squeeze_film.hpp"
#include "viscodem/contact/sum.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/phase.hpp"
#include "viscodem/io/dsr_csv.hpp"

namespace viscodem::oilsand {

using WetLinear = Sum<Linear, Capillary<>>;
/// Bitumen contacts: Burgers in shear and in normal flow; each bitumen disc resists losing volume
/// (the lens area it shares with its partners growing past its as-built one) with the bitumen's
/// bulk modulus.
using BitumenBurgers = ExcludedVolume<Burgers>;
using WetBurgers = Sum<BitumenBurgers, Capillary<>>;
/// Grain contacts: the linear spring where the surfaces touch, and a bitumen squeeze film where
/// they approach through bitumen (not on pairs that touch dry as built).
using FilmLinear = Sum<Linear, SqueezeFilm>;
using WetFilmLinear = Sum<WetLinear, SqueezeFilm>;

using OilSandLaws =
    ByPhase<Rule<phase::quartz, phase::quartz, FilmLinear>,
            Rule<phase::water, phase::water, WetFilmLinear>,
            Rule<phase::water, phase::quartz, WetFilmLinear>,
            Rule<phase::bitumen, phase::bitumen, BitumenBurgers>,
            Rule<phase::bitumen, phase::quartz, BitumenBurgers>,
            Rule<phase::bitumen, phase::water, WetBurgers>, Rule<phase::any, phase::wall, Linear>>;
using LawParameters = OilSandLaws::params_type;

/// Rule indices of OilSandLaws (the order of the rules above).
namespace rule {
inline constexpr std::size_t quartz_quartz = 0, water_water = 1, water_quartz = 2,
                             bitumen_bitumen = 3, bitumen_quartz = 4, bitumen_water = 5, wall = 6;
inline constexpr std::size_t count = OilSandLaws::size;
inline constexpr std::array<const char*, count> names{"quartz-quartz linear+film",
                                                      "water-water linear+bridge+film",
                                                      "water-quartz linear+bridge+film",
                                                      "bitumen-bitumen burgers+bulk",
                                                      "bitumen-quartz burgers+bulk",
                                                      "bitumen-water burgers+bulk+bridge",
                                                      "wall linear"};
/// The same as identifiers (CSV column prefixes).
inline constexpr std::array<const char*, count> keys{
    "quartz_quartz",  "water_water",   "water_quartz", "bitumen_bitumen",
    "bitumen_quartz", "bitumen_water", "wall"};
/// The rules between grains (quartz pebbles, dry or wet: linear) and those of the bitumen
/// (Burgers, with bitumen, quartz or wet quartz): the skeleton and the binder.
inline constexpr std::array<std::size_t, 3> grains{quartz_quartz, water_water, water_quartz};
inline constexpr std::array<std::size_t, 3> binder{bitumen_bitumen, bitumen_quartz, bitumen_water};
/// The rules that hold a water bridge.
inline constexpr std::array<std::size_t, 3> wet{water_water, water_quartz, bitumen_water};
} // namespace rule
static_assert(rule::count == 7);

/// Every parameter of the model. Sources: measured (none: there are no measured inputs yet),
/// fitted (to the SYNTHETIC DSR data), ASSUMED (a choice), UNCONFIRMED (from a source we could
/// not confirm). docs/parameters.md has the table these come from.
struct OilSandParameters {
    double temperature_C = 10.0; ///< input; must lie inside the DSR data's range

    // Quartz-quartz (linear).
    /// k_n [N/m]: one value at every temperature, ASSUMED 1e10 N/m, a tenth of the quartz rod
    /// E t (9.5e10 N/m with the UNCONFIRMED E = 95 GPa; 0 selects E t): 12-6000 x the
    /// bitumen's contact springs from -30 to 10 degC, so the grains are rigid against the
    /// binder at every temperature, at a third of the steps E t costs (docs/oil-sand.md,
    /// "Quartz is quartz", measures what E t changes).
    double quartz_normal_stiffness = 1e10;
    double quartz_stiffness_ratio = 1.5; ///< kappa = k_n / k_t [-]: ASSUMED (1.5-2.5)
    double quartz_friction = 0.5;        ///< mu [-]: ASSUMED
    double quartz_damping_ratio = 0.1;   ///< normal dashpot beta_n [-]: ASSUMED (0.05-0.2)
    /// Walls: linear, frictionless, k_n [N/m]; 0 takes the quartz k_n (ASSUMED).
    double wall_normal_stiffness = 0.0;
    double wall_damping_ratio = 0.1; ///< ASSUMED, as quartz

    // Bitumen (Burgers, fitted to SYNTHETIC DSR data: an isotherm's own fit at its temperature,
    // the master curve between isotherms).
    std::string dsr_csv; ///< G', G'' isotherms (data/bitumen_dsr.csv: SYNTHETIC)
    /// Master-curve reference (an isotherm of the data); empty: the isotherm nearest the middle
    /// of the data's range.
    std::optional<double> reference_temperature_C;
    /// Shift form; empty: the closed form with the smallest master-curve residual.
    std::optional<calibrate::ShiftForm> shift;
    calibrate::FrequencyWindow window{10.0, 100.0}; ///< fit window [rad/s]: ASSUMED
    double bitumen_poisson_ratio = 0.35;            ///< ASSUMED
    double quartz_young_modulus = 95e9;             ///< bitumen-quartz series spring: UNCONFIRMED
    double quartz_poisson_ratio = 0.08;             ///< UNCONFIRMED
    double bitumen_friction = 0.3;                  ///< mu_b [-]: ASSUMED
    /// Tension while the gap is below bond_gap_ratio R (R: bitumen_disc_radius): ASSUMED 0.1.
    double bond_gap_ratio = 0.1;
    double bitumen_disc_radius = 28e-6; ///< largest bitumen disc [m] (7 px of the micrograph)
    BurgersScheme burgers_scheme = BurgersScheme::central;
    /// K_b [Pa]: the bulk modulus the bitumen discs keep their volume with, 0.2 GPa: a tenth
    /// of bitumen's own (about 2 GPa, ASSUMED / UNCONFIRMED: the 1-3 GPa of heavy hydrocarbon
    /// liquids and asphalt binders), a numerical choice. It holds the volume within 0.05 % at
    /// 100 kPa and is still 200-2000 x the warm bitumen's shear modulus; the real 2 GPa makes
    /// the discs so heavy under the per-body mass scaling that the 10 degC cases ring
    /// (inertia ratio 0.2-0.3, docs/oil-sand.md, "Bitumen keeps its volume"). Each disc keeps
    /// the area it shares with its partners as built, at the pressure K_b times its area
    /// strain beyond (contact/excluded_volume.hpp).
    double bitumen_bulk_modulus = 2e8;
    /// Squeeze films between grains that meet through bitumen (contact/squeeze_film.hpp).
    bool films = true;
    /// h_min [m]: the film's smallest thickness, the roughness of quartz grain surfaces:
    /// ASSUMED 0.5 um (of order 0.1-1 um).
    double film_min_gap = 0.5e-6;
    /// The film acts for gaps below this x R* [-]: ASSUMED 0.25 (where the thin-film force has
    /// fallen to 1/8 of its value at 0.1 R*).
    double film_cutoff_ratio = 0.25;

    // Water bridges (Willett; docs/contact-laws.md).
    double surface_tension = 0.0728; ///< gamma [N/m] at 20 degC: standard
    double contact_angle_deg = 10.0; ///< theta: ASSUMED (0-20 deg)
    /// Out-of-plane depth [m] over which a water region's area makes bridges: V_b = water area x
    /// bridge_depth / bridges. ASSUMED 1e-4 m (one grain layer of the slab). The thickness t
    /// (1 m) gives V_b^(1/3) ~ 0.5 mm, a rupture distance of many grains: every pebble within
    /// 0.5 mm of a wet one becomes a candidate contact and a quick sample runs ~100x slower.
    double bridge_depth = 1e-4;

    // Materials.
    double quartz_density = 2650.0;  ///< [kg/m^3]: standard
    double bitumen_density = 1010.0; ///< [kg/m^3]: AGS Rep. 57 (1002-1027)
    double thickness = 1.0;          ///< t [m]: ASSUMED (PFC2D unit thickness)

    double wall_stiffness() const {
        return wall_normal_stiffness > 0.0 ? wall_normal_stiffness : quartz_normal_stiffness;
    }

    void validate() const {
        require_finite("temperature_C [degC]", temperature_C);
        require_non_negative("quartz normal_stiffness [N/m] (0: E t)", quartz_normal_stiffness);
        require_positive("quartz stiffness_ratio k_n/k_t", quartz_stiffness_ratio);
        require_non_negative("quartz friction", quartz_friction);
        require_in_range("quartz damping_ratio", quartz_damping_ratio, 0.0, 1.0);
        require_non_negative("wall normal_stiffness [N/m]", wall_normal_stiffness);
        require_in_range("wall damping_ratio", wall_damping_ratio, 0.0, 1.0);
        require(!dsr_csv.empty(), "bitumen dsr_csv: a DSR data file is required");
        if (reference_temperature_C)
            require_finite("bitumen reference_temperature_C [degC]", *reference_temperature_C);
        window.validate();
        require_in_range("bitumen poisson_ratio", bitumen_poisson_ratio, -1.0, 0.5 + 1e-12);
        require_positive("quartz young_modulus [Pa]", quartz_young_modulus);
        require_in_range("quartz poisson_ratio", quartz_poisson_ratio, -1.0, 0.5 + 1e-12);
        require_non_negative("bitumen friction", bitumen_friction);
        require_non_negative("bitumen bond_gap_ratio", bond_gap_ratio);
        require_positive("bitumen_disc_radius [m]", bitumen_disc_radius);
        require_positive("bitumen bulk_modulus_Pa", bitumen_bulk_modulus);
        require_positive("films min_gap_m", film_min_gap);
        require_positive("films cutoff_ratio", film_cutoff_ratio);
        require_positive("water surface_tension [N/m]", surface_tension);
        require_in_range("water contact_angle_deg", contact_angle_deg, 0.0, 90.0);
        require_positive("water bridge_depth [m]", bridge_depth);
        require_positive("quartz density [kg/m^3]", quartz_density);
        require_positive("bitumen density [kg/m^3]", bitumen_density);
        require_positive("thickness [m]", thickness);
    }
};

/// The bitumen calibration at the model temperature.
struct BitumenCalibration {
    calibrate::MasterCurveSet masters;            ///< every shift form, for the report
    calibrate::MasterCurve master;                ///< the one used between isotherms
    calibrate::BurgersSource source{};            ///< where `fit` comes from
    calibrate::BurgersFit fit;                    ///< shear G1, eta1, G2, eta2 at temperature_C
    calibrate::BitumenContactParameters contacts; ///< bitumen-bitumen and bitumen-quartz
};

/// fit_master_curves(read_dsr_csv(data), T_ref), the chosen (or best) shift,
/// burgers_for_temperature(T, window), contact_parameters(nu, t). A temperature outside the
/// data's range is an input_error.
inline BitumenCalibration calibrate_bitumen(const OilSandParameters& p) {
    p.validate();
    BitumenCalibration c;
    const calibrate::DsrData data = calibrate::read_dsr_csv(p.dsr_csv);
    if (!(p.temperature_C >= data.min_temperature_C() &&
          p.temperature_C <= data.max_temperature_C()))
        throw input_error(viscodem::detail::concat(
            "temperature_C = ", p.temperature_C, " degC is outside the range of the DSR data '",
            p.dsr_csv, "' [", data.min_temperature_C(), ", ", data.max_temperature_C(), "] degC"));
    c.masters = calibrate::fit_master_curves(data, p.reference_temperature_C);
    c.master = c.masters.chosen(p.shift);
    const auto at_T = calibrate::burgers_for_temperature(data, c.master, p.temperature_C, p.window);
    c.source = at_T.source;
    c.fit = at_T.fit;
    c.contacts = calibrate::contact_parameters(c.fit.shear,
                                               {.bitumen_poisson_ratio = p.bitumen_poisson_ratio,
                                                .thickness_m = p.thickness,
                                                .quartz_young_modulus_Pa = p.quartz_young_modulus,
                                                .quartz_poisson_ratio = p.quartz_poisson_ratio});
    return c;
}

/// The parameters with quartz_normal_stiffness = 0 resolved to the quartz rod E t. The
/// calibration is not needed for it (the quartz no longer follows the bitumen); the argument
/// stays so that every caller resolves the parameters the same way.
inline OilSandParameters resolved(OilSandParameters p, const BitumenCalibration&) {
    if (p.quartz_normal_stiffness == 0.0)
        p.quartz_normal_stiffness = p.quartz_young_modulus * p.thickness;
    return p;
}

/// The parameter tuple of OilSandLaws; bridge_volume [m^3] per bridge (> 0).
inline LawParameters law_parameters(const OilSandParameters& given, const BitumenCalibration& c,
                                    double bridge_volume) {
    const OilSandParameters p = resolved(given, c);
    p.validate();
    require_positive("capillary bridge_volume [m^3]", bridge_volume);
    const Linear::Params quartz{.normal_stiffness = p.quartz_normal_stiffness,
                                .tangential_stiffness =
                                    p.quartz_normal_stiffness / p.quartz_stiffness_ratio,
                                .friction = p.quartz_friction,
                                .normal_damping_ratio = p.quartz_damping_ratio};
    const Linear::Params wall{.normal_stiffness = p.wall_stiffness(),
                              .normal_damping_ratio = p.wall_damping_ratio};
    const capillary::Params bridge{.bridge_volume = bridge_volume,
                                   .surface_tension = p.surface_tension,
                                   .contact_angle_deg = p.contact_angle_deg};
    const auto burgers = [&](const calibrate::ContactBurgers& e) {
        Burgers::Params b;
        b.normal = e.normal;
        b.shear = e.shear;
        b.friction = p.bitumen_friction;
        b.tension = p.bond_gap_ratio > 0.0;
        b.bond_gap = p.bond_gap_ratio * p.bitumen_disc_radius;
        b.scheme = p.burgers_scheme;
        return b;
    };
    const double bulk = BitumenBurgers::bulk_stiffness_for(p.bitumen_bulk_modulus, p.thickness);
    // Two discs share a lens the bitumen loses once: half of it booked to each (share).
    const BitumenBurgers::Params bb{burgers(c.contacts.bitumen_bitumen), bulk, 0.02, 0.5};
    const BitumenBurgers::Params bq{burgers(c.contacts.bitumen_quartz), bulk};
    // The film: the bitumen's own shear Burgers fit, scaled by the gap (squeeze_film.hpp), in
    // series with the quartz contact spring; films = false leaves the grain contacts linear.
    const SqueezeFilm::Params film{.material = c.fit.shear,
                                   .min_gap = p.film_min_gap,
                                   .cutoff_ratio = p.film_cutoff_ratio,
                                   .series_stiffness = p.quartz_normal_stiffness,
                                   .enabled = p.films};
    return {FilmLinear::Params{quartz, film},
            WetFilmLinear::Params{WetLinear::Params{quartz, bridge}, film},
            WetFilmLinear::Params{WetLinear::Params{quartz, bridge}, film}, bb, bq,
            // A wet pebble is quartz: bitumen meets it through the bitumen-quartz element.
            WetBurgers::Params{bq, bridge}, wall};
}

/// Sets the bridge volume of every wet rule.
inline void set_bridge_volume(LawParameters& laws, double volume) {
    require_positive("capillary bridge_volume [m^3]", volume);
    std::get<rule::water_water>(laws).first.second.bridge_volume = volume;
    std::get<rule::water_quartz>(laws).first.second.bridge_volume = volume;
    std::get<rule::bitumen_water>(laws).second.bridge_volume = volume;
}

/// The rule the model gives a pebble pair by their phases, written out independently of
/// ByPhase (tests compare the two); -1 for a pair the model does not produce.
constexpr int expected_rule(PhaseId a, PhaseId b) {
    using namespace phase;
    if (a == wall || b == wall) return int(rule::wall);
    if (a > b) {
        const PhaseId t = a;
        a = b;
        b = t;
    } // quartz 0 < bitumen 1 < water 2
    if (a == quartz && b == quartz) return int(rule::quartz_quartz);
    if (a == water && b == water) return int(rule::water_water);
    if (a == quartz && b == water) return int(rule::water_quartz);
    if (a == bitumen && b == bitumen) return int(rule::bitumen_bitumen);
    if (a == quartz && b == bitumen) return int(rule::bitumen_quartz);
    if (a == bitumen && b == water) return int(rule::bitumen_water);
    return -1;
}

} // namespace viscodem::oilsand
