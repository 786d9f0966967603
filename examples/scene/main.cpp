// A scene without C++: a box or a periodic cell of discs, a contact law per phase pair and
// stages (pour, servo, hold, haversine), all from one TOML file (docs/user-guide.md, "Scenes
// without C++", lists every key).
//
//   scene --config examples/scene/pour_servo.toml --out DIR
//   -> DIR/<stage>.csv, DIR/summary.csv, DIR/discs_initial.csv, DIR/discs_final.csv,
//      DIR/vtk/scene.pvd
//
// Exit status: 0 done; 2 the config or the scene was refused (the message names the file, the
// key, its value and line); 1 a stage failed (a servo that did not reach its stress) or the run
// became unstable.
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "viscodem/scene/read.hpp"
#include "viscodem/scene/run.hpp"

using namespace viscodem;

int main(int argc, char** argv) try {
    CLI::App app{"Runs a scene of discs from a TOML file"};
    std::string config, out;
    app.add_option("--config", config, "the scene (TOML)")->required();
    app.add_option("--out", out, "output folder")->required();
    CLI11_PARSE(app, argc, argv);
    scene::run_scene(scene::read_scene(config), out, &std::cout);
    return 0;
} catch (const input_error& e) {
    std::cerr << "scene: " << e.what() << "\n";
    return 2;
} catch (const std::exception& e) {
    std::cerr << "scene: " << e.what() << "\n";
    return 1;
}
