#pragma once
// BoxHistory: the box walls' stresses, the box size, strains and the kinetic energy of a run, to
// CSV (the box: core/box.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "viscodem/core/box.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/io/csv.hpp"

namespace viscodem {

/// Observer writing the box walls' stresses, the box size, strains and the kinetic energy to CSV
/// every `every` steps, at the start of its first run and at the end of each run. Stresses and
/// strains are compression positive; strains are against the box at the first row this observer
/// wrote.
class BoxHistory {
public:
    BoxHistory(const std::string& path, std::size_t every = 1, BoxWalls box = {})
        : csv_(path, columns()), every_(every), box_(box) {
        require(every > 0, "BoxHistory: every must be > 0 steps");
    }
    /// Continues the file of a checkpointed run: `at` is bytes() then; read the rest of the
    /// state back with the serialize hook.
    BoxHistory(const std::string& path, std::size_t every, BoxWalls box, CsvResume at)
        : csv_(path, columns(), at), every_(every), box_(box) {
        require(every > 0, "BoxHistory: every must be > 0 steps");
    }

    /// The file's length now (CsvWriter::bytes).
    std::uint64_t bytes() { return csv_.bytes(); }
    /// The box the strains are measured against, and where the rows stand.
    template <class Archive>
    void serialize(Archive& ar) {
        ar("initial_x_left", initial_.x_left);
        ar("initial_x_right", initial_.x_right);
        ar("initial_y_bottom", initial_.y_bottom);
        ar("initial_y_top", initial_.y_top);
        ar("started", started_);
        ar("rows", rows_);
        ar("last_step", last_step_);
    }

    template <class Sim>
    void begin(const Sim& sim, std::size_t) {
        box_.validate(sim.assembly().walls);
        if (!started_) write(sim);
    }
    template <class Sim>
    void operator()(const Sim& sim) {
        if (sim.step_count() % every_ == 0) write(sim);
    }
    /// The last state of a run is always a row, whatever `every`.
    template <class Sim>
    void end(const Sim& sim) {
        if (sim.step_count() != last_step_) write(sim);
    }
    std::size_t rows() const { return rows_; }

private:
    static std::vector<std::string> columns() {
        return {"time_s",           "step",
                "sigma_bottom_Pa",  "sigma_right_Pa",
                "sigma_top_Pa",     "sigma_left_Pa",
                "width_m",          "height_m",
                "strain_vertical",  "strain_horizontal",
                "kinetic_energy_J", "contacts"};
    }
    template <class Sim>
    void write(const Sim& sim) {
        const auto& a = sim.assembly();
        const BoxGeometry g = box_geometry(a.walls, box_);
        if (!started_) {
            initial_ = g;
            started_ = true;
        }
        const BoxStress s = wall_stresses(a.walls, a.thickness, box_);
        const BoxStrain e = box_strain(initial_, g);
        csv_.row({sim.time(), double(sim.step_count()), s.bottom, s.right, s.top, s.left, g.width(),
                  g.height(), e.vertical, e.horizontal, a.kinetic_energy(),
                  double(sim.active_contacts())});
        ++rows_;
        last_step_ = sim.step_count();
    }

    CsvWriter csv_;
    std::size_t every_;
    BoxWalls box_;
    BoxGeometry initial_{};
    bool started_ = false;
    std::size_t rows_ = 0;
    std::size_t last_step_ = std::size_t(-1);
};

} // namespace viscodem
