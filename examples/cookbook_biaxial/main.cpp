// Cookbook: biaxial (2D triaxial) compression. Side walls are platens held at a constant
// confining stress sigma_3 (StressPlatens), the top platen moves down at a constant strain rate
// through the peak to the residual state; the mobilised friction angle is
// sin phi = (sigma_1 - sigma_3) / (sigma_1 + sigma_3).
//   cookbook_biaxial [--out DIR]   (default out/cookbook_biaxial)
// Writes DIR/biaxial.csv (strains and stresses) and DIR/summary.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "viscodem/boundary/platen.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/exit_status.hpp"
#include "viscodem/measure/stress.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/simulation.hpp"

using namespace viscodem;
// Smooth (frictionless) platens and side walls, as in a lubricated test: no end restraint.
using Laws =
    ByPhase<Rule<phase::quartz, phase::quartz, Linear>, Rule<phase::any, phase::wall, Linear>>;

int main(int argc, char** argv) try {
    const std::filesystem::path out =
        argc > 2 && std::string(argv[1]) == "--out" ? argv[2] : "out/cookbook_biaxial";
    std::filesystem::create_directories(out);

    // 600 discs, diameters 1.6-2.4 mm, in a box twice as high as wide, consolidated at sigma_3
    // without friction: a dense sample, which dilates and softens past its peak.
    std::vector<double> sizes;
    for (int g = 0; g < 600; ++g) sizes.push_back(1.6e-3 + 0.8e-3 * ((g * 37) % 600) / 600.0);
    const double dt = 3e-6, sigma3 = 1e4; // [s], [Pa]: k_n / (sigma_3 t) = 1000, stiff grains
    Linear::Params grains{
        .normal_stiffness = 1e7, .tangential_stiffness = 5e6, .normal_damping_ratio = 0.3};
    const Linear::Params walls{.normal_stiffness = 1e7, .normal_damping_ratio = 0.3};
    const PlatenSettings platens{.damping = 0.7, .contact_stiffness = 1e7, .max_velocity = 0.2};
    Simulation<Laws, Leapfrog, StressPlatens, LocalDamping> prep(
        pack_grains(sizes, nullptr, {.porosity = 0.2, .aspect = 2.0, .seed = 5}).assembly,
        {grains, walls}, {.time_step = dt, .log = nullptr}, {}, isotropic_platens(sigma3, platens),
        LocalDamping{0.7});
    prep.run_until(ConsolidationStop({.target_stress = sigma3}), 200000);

    // Compression: the sides stay platens at sigma_3, the top is driven at 0.5 /s (inertial
    // number I = rate d sqrt(rho / sigma_3) = 5e-4: quasi-static), reached over the first 10 ms
    // so that starting it does not hit the sample; the bottom is held.
    grains.friction = 0.5;
    Assembly a = prep.assembly();
    for (auto& w : a.walls) w.velocity = {};
    const BoxGeometry g0 = box_geometry(a.walls);
    const double rate = 0.5; // [1/s]
    PlatenSettings side = platens;
    side.walls = {BoxWalls{}.right, BoxWalls{}.left};
    auto control = [sides = StressPlatens(sigma3, side),
                    v = rate * g0.height()](std::vector<Wall>& w, const StepInfo& info) mutable {
        sides(w, info); // holds every other wall; the sides' upper ends lag the top by v dt
        w[BoxWalls{}.top].velocity = {0.0, -v * std::min(1.0, info.time / 0.01)};
    };
    Simulation<Laws, Leapfrog, decltype(control), LocalDamping> sim(
        a, {grains, walls}, {.time_step = dt}, {}, control, LocalDamping{0.7});

    CsvWriter csv((out / "biaxial.csv").string(),
                  {"axial_strain", "volumetric_strain", "sigma_1_Pa", "sigma_3_Pa",
                   "deviatoric_stress_Pa", "sin_phi"});
    std::vector<double> axial, deviator, sin_phi;
    BoxStress mean{}; // over each 1000 steps: one 0.15 % strain row, its noise averaged out
    sim.run(100000, [&](const auto& s) { // to 15 % axial strain
        const BoxStress w = wall_stresses(s.assembly().walls, s.assembly().thickness);
        mean.top += w.top / 1000.0;
        mean.left += (w.left + w.right) / 2000.0;
        if (s.step_count() % 1000 != 0) return;
        const BoxStrain e = box_strain(g0, box_geometry(s.assembly().walls));
        const double q = mean.top - mean.left, sp = q / (mean.top + mean.left);
        csv.row({e.vertical, e.volumetric, mean.top, mean.left, q, sp});
        axial.push_back(e.vertical), deviator.push_back(q), sin_phi.push_back(sp);
        if (s.step_count() % 10000 == 0)
            std::printf("axial strain %.3f: volumetric %+.4f, sigma_1 %.4g Pa, sigma_3 %.4g Pa, "
                        "sin phi %.3f\n",
                        e.vertical, e.volumetric, mean.top, mean.left, sp);
        mean = {};
    });

    const auto peak = std::max_element(deviator.begin(), deviator.end()) - deviator.begin();
    double residual = 0.0, sin_residual = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < axial.size(); ++k)
        if (axial[k] >= 0.10) residual += deviator[k], sin_residual += sin_phi[k], ++n;
    // The friction angles are the results: a run that never reached the residual state, or a
    // stress ratio that is not one (sin phi outside [-1, 1]), is a failure, not an angle of 0.
    if (n == 0)
        throw result_error(detail::concat("no row reached 10 % axial strain (the last at ",
                                          axial.empty() ? 0.0 : axial.back(),
                                          "): no residual friction angle"));
    residual /= n, sin_residual /= n;
    for (const double s : {sin_phi[peak], sin_residual})
        if (!(std::fabs(s) <= 1.0))
            throw result_error(detail::concat("sin phi = ", s, " is not the sine of an angle"));
    const auto degrees = [](double s) { return std::asin(s) * 180.0 / std::numbers::pi; };
    std::printf("peak: q = %.4g Pa at axial strain %.3f, sin phi = %.3f (phi = %.1f deg)\n",
                deviator[peak], axial[peak], sin_phi[peak], degrees(sin_phi[peak]));
    std::printf("residual (axial strain 0.10-0.15): q = %.4g Pa, sin phi = %.3f (phi = %.1f deg)\n",
                residual, sin_residual, degrees(sin_residual));
    CsvWriter summary((out / "summary.csv").string(),
                      {"confining_stress_Pa", "peak_deviatoric_stress_Pa", "peak_axial_strain",
                       "peak_sin_phi", "residual_deviatoric_stress_Pa", "residual_sin_phi",
                       "contact_friction"});
    summary.row({sigma3, deviator[peak], axial[peak], sin_phi[peak], residual, sin_residual,
                 grains.friction});
    return 0;
} catch (...) {
    return failure_exit("cookbook_biaxial");
}
