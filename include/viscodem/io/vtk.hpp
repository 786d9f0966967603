#pragma once
// VtkWriter: an observer that writes VTK XML PolyData snapshots for ParaView / VTK.
//
// Every `interval` steps it writes three ASCII .vtp files into `dir` and rewrites three .pvd
// series that list every snapshot so far (each series is replaced atomically, after its .vtp
// files are complete, so a run that stops leaves valid series):
//   <prefix>_<NNNNNN>.vtp           pebbles as points (vertex cells); point data radius [m],
//                                   velocity [m/s] (3 components, of the pebble centre),
//                                   angular_velocity [rad/s], angle [rad], phase, body
//   <prefix>_contacts_<NNNNNN>.vtp  contacts within reach as lines from the centre of i to the
//                                   centre of j (or to the contact point on a wall); cell data
//                                   normal_force [N] (> 0 repulsive), tangential_force [N] (on i
//                                   along perp(normal)), force [N] (3 components, on i),
//                                   overlap [m], rule, is_wall, i, j (the wall index for walls)
//   <prefix>_walls_<NNNNNN>.vtp     walls as lines; cell data force [N] (3 components, exerted
//                                   by the particles), normal_stress [Pa] (compression > 0),
//                                   velocity [m/s], contact_count, phase
//   <prefix>.pvd, <prefix>_contacts.pvd, <prefix>_walls.pvd   the series, timestep = time [s]
// NNNNNN counts snapshots from 0. Each .vtp also carries field data TimeValue [s] and step.
// Only the state after steps that are multiples of `interval` is written; call write(sim) for
// another moment, e.g. the initial state (its contact forces are zero until the first step).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"

namespace viscodem {

namespace detail {

/// Writes one ASCII <DataArray> of `count` tuples; get(k, c) gives component c of tuple k.
template <class Get>
void vtk_array(std::ostream& os, const char* type, const char* name, int components,
               std::size_t count, Get&& get) {
    os << "<DataArray type=\"" << type << "\"";
    if (name) os << " Name=\"" << name << "\"";
    if (components > 1) os << " NumberOfComponents=\"" << components << "\"";
    os << " format=\"ascii\">\n";
    std::size_t on_line = 0;
    for (std::size_t k = 0; k < count; ++k)
        for (int c = 0; c < components; ++c) {
            os << get(k, c);
            os << (++on_line % 9 == 0 ? '\n' : ' ');
        }
    os << "\n</DataArray>\n";
}

inline double vtk_component(Vec2 v, int c) {
    return c == 0 ? v.x : (c == 1 ? v.y : 0.0);
}

/// Cells of `count` points each, numbered consecutively: vertices (1) or line segments (2).
inline void vtk_cells(std::ostream& os, const char* section, std::size_t cells, int count) {
    if (cells == 0) return;
    os << "<" << section << ">\n";
    vtk_array(os, "Int64", "connectivity", 1, cells * std::size_t(count),
              [](std::size_t k, int) { return k; });
    vtk_array(os, "Int64", "offsets", 1, cells,
              [count](std::size_t k, int) { return (k + 1) * std::size_t(count); });
    os << "</" << section << ">\n";
}

} // namespace detail

class VtkWriter {
public:
    VtkWriter(std::filesystem::path dir, std::string prefix, std::size_t interval)
        : dir_(std::move(dir)), prefix_(std::move(prefix)), interval_(interval) {
        if (interval_ == 0) throw input_error("vtk interval [steps] must be >= 1, got 0");
        if (prefix_.empty() || prefix_.find_first_of("/\\\"<>&") != std::string::npos)
            throw input_error(detail::concat(
                "vtk prefix '", prefix_, "' must be a non-empty file name without / \\ \" < > &"));
        std::error_code ec;
        std::filesystem::create_directories(dir_, ec);
        if (ec || !std::filesystem::is_directory(dir_))
            throw input_error(detail::concat("cannot create the vtk output directory '",
                                             dir_.string(), "': ", ec.message()));
    }

    template <class Sim>
    void operator()(const Sim& sim) {
        if (sim.step_count() % interval_ == 0) write(sim);
    }

    /// Writes a snapshot of the current state now (at most one per step).
    template <class Sim>
    void write(const Sim& sim) {
        if (sim.step_count() == last_step_) return;
        const std::size_t n = snapshots_.size();
        const Snapshot s{sim.time(), file_name("", n), file_name("_contacts", n),
                         file_name("_walls", n)};
        write_discs(sim, dir_ / s.discs);
        write_contacts(sim, dir_ / s.contacts);
        write_walls(sim, dir_ / s.walls);
        snapshots_.push_back(s);
        last_step_ = sim.step_count();
        write_series("", &Snapshot::discs);
        write_series("_contacts", &Snapshot::contacts);
        write_series("_walls", &Snapshot::walls);
    }

    std::size_t snapshots() const { return snapshots_.size(); }
    std::filesystem::path series_path() const { return dir_ / (prefix_ + ".pvd"); }
    const std::filesystem::path& directory() const { return dir_; }

private:
    struct Snapshot {
        double time;
        std::string discs, contacts, walls;
    };

    std::string file_name(const char* kind, std::size_t n) const {
        std::ostringstream os;
        os << prefix_ << kind << '_' << std::setw(6) << std::setfill('0') << n << ".vtp";
        return os.str();
    }

    static std::ofstream open(const std::filesystem::path& p) {
        std::ofstream os(p);
        if (!os) throw input_error(detail::concat("cannot write '", p.string(), "'"));
        os.precision(12);
        return os;
    }

    template <class Sim>
    static void header(std::ostream& os, const Sim& sim) {
        os << "<?xml version=\"1.0\"?>\n"
              "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
              "header_type=\"UInt64\">\n<PolyData>\n<FieldData>\n";
        os << "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
              "format=\"ascii\">"
           << sim.time() << "</DataArray>\n";
        os << "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">"
           << sim.step_count() << "</DataArray>\n</FieldData>\n";
    }
    static void piece(std::ostream& os, std::size_t points, std::size_t verts, std::size_t lines) {
        os << "<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << verts
           << "\" NumberOfLines=\"" << lines << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    }
    template <class Get>
    static void points(std::ostream& os, std::size_t count, Get&& position) {
        os << "<Points>\n";
        detail::vtk_array(os, "Float64", nullptr, 3, count, [&](std::size_t k, int c) {
            return detail::vtk_component(position(k), c);
        });
        os << "</Points>\n";
    }
    static void footer(std::ostream& os, const std::filesystem::path& p) {
        os << "</Piece>\n</PolyData>\n</VTKFile>\n";
        os.flush();
        if (!os) throw input_error(detail::concat("error writing '", p.string(), "'"));
    }

    template <class Sim>
    static void write_discs(const Sim& sim, const std::filesystem::path& p) {
        const auto& a = sim.assembly();
        const std::size_t n = a.pebble_count();
        std::ofstream os = open(p);
        header(os, sim);
        piece(os, n, n, 0);
        os << "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
        detail::vtk_array(os, "Float64", "radius", 1, n,
                          [&](std::size_t k, int) { return a.pebble_radius[k]; });
        detail::vtk_array(os, "Float64", "velocity", 3, n, [&](std::size_t k, int c) {
            const auto b = a.pebble_body[k];
            return detail::vtk_component(
                a.body_velocity[b] + cross(a.body_angular_velocity[b], a.pebble_offset[k]), c);
        });
        detail::vtk_array(os, "Float64", "angular_velocity", 1, n, [&](std::size_t k, int) {
            return a.body_angular_velocity[a.pebble_body[k]];
        });
        detail::vtk_array(os, "Float64", "angle", 1, n,
                          [&](std::size_t k, int) { return a.body_angle[a.pebble_body[k]]; });
        detail::vtk_array(os, "UInt8", "phase", 1, n,
                          [&](std::size_t k, int) { return unsigned(a.pebble_phase[k]); });
        detail::vtk_array(os, "UInt32", "body", 1, n,
                          [&](std::size_t k, int) { return a.pebble_body[k]; });
        os << "</PointData>\n";
        points(os, n, [&](std::size_t k) { return a.pebble_position[k]; });
        detail::vtk_cells(os, "Verts", n, 1);
        footer(os, p);
    }

    struct ContactRecord {
        Vec2 from, to, force;
        double normal_force, tangential_force, overlap;
        std::uint32_t rule, i, j;
        bool is_wall;
    };

    template <class Sim>
    void write_contacts(const Sim& sim, const std::filesystem::path& p) {
        const auto& a = sim.assembly();
        contacts_.clear();
        sim.for_each_contact([&](const auto& c) {
            const Vec2 from = a.pebble_position[c.i];
            contacts_.push_back({from, c.is_wall ? c.point : from + c.branch, c.force_on_i,
                                 -dot(c.force_on_i, c.normal), dot(c.force_on_i, perp(c.normal)),
                                 c.overlap, std::uint32_t(c.rule), c.i, c.j, c.is_wall});
        });
        const auto& cs = contacts_;
        const std::size_t n = cs.size();
        std::ofstream os = open(p);
        header(os, sim);
        piece(os, 2 * n, 0, n);
        os << "<CellData Scalars=\"normal_force\" Vectors=\"force\">\n";
        detail::vtk_array(os, "Float64", "normal_force", 1, n,
                          [&](std::size_t k, int) { return cs[k].normal_force; });
        detail::vtk_array(os, "Float64", "tangential_force", 1, n,
                          [&](std::size_t k, int) { return cs[k].tangential_force; });
        detail::vtk_array(os, "Float64", "force", 3, n, [&](std::size_t k, int c) {
            return detail::vtk_component(cs[k].force, c);
        });
        detail::vtk_array(os, "Float64", "overlap", 1, n,
                          [&](std::size_t k, int) { return cs[k].overlap; });
        detail::vtk_array(os, "UInt32", "rule", 1, n,
                          [&](std::size_t k, int) { return cs[k].rule; });
        detail::vtk_array(os, "UInt8", "is_wall", 1, n,
                          [&](std::size_t k, int) { return unsigned(cs[k].is_wall); });
        detail::vtk_array(os, "UInt32", "i", 1, n, [&](std::size_t k, int) { return cs[k].i; });
        detail::vtk_array(os, "UInt32", "j", 1, n, [&](std::size_t k, int) { return cs[k].j; });
        os << "</CellData>\n";
        points(os, 2 * n,
               [&](std::size_t k) { return k % 2 == 0 ? cs[k / 2].from : cs[k / 2].to; });
        detail::vtk_cells(os, "Lines", n, 2);
        footer(os, p);
    }

    template <class Sim>
    static void write_walls(const Sim& sim, const std::filesystem::path& p) {
        const auto& a = sim.assembly();
        const auto& ws = a.walls;
        const std::size_t n = ws.size();
        std::ofstream os = open(p);
        header(os, sim);
        piece(os, 2 * n, 0, n);
        os << "<CellData Scalars=\"normal_stress\" Vectors=\"force\">\n";
        detail::vtk_array(os, "Float64", "force", 3, n, [&](std::size_t k, int c) {
            return detail::vtk_component(ws[k].force, c);
        });
        detail::vtk_array(os, "Float64", "normal_stress", 1, n,
                          [&](std::size_t k, int) { return ws[k].normal_stress(a.thickness); });
        detail::vtk_array(os, "Float64", "velocity", 3, n, [&](std::size_t k, int c) {
            return detail::vtk_component(ws[k].velocity, c);
        });
        detail::vtk_array(os, "Int32", "contact_count", 1, n,
                          [&](std::size_t k, int) { return ws[k].contact_count; });
        detail::vtk_array(os, "UInt8", "phase", 1, n,
                          [&](std::size_t k, int) { return unsigned(ws[k].phase); });
        os << "</CellData>\n";
        points(os, 2 * n, [&](std::size_t k) { return k % 2 == 0 ? ws[k / 2].a : ws[k / 2].b; });
        detail::vtk_cells(os, "Lines", n, 2);
        footer(os, p);
    }

    void write_series(const char* kind, std::string Snapshot::*file) const {
        const std::filesystem::path target = dir_ / (prefix_ + kind + ".pvd");
        std::filesystem::path tmp = target;
        tmp += ".tmp";
        {
            std::ofstream os = open(tmp);
            os.precision(17);
            os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                  "byte_order=\"LittleEndian\">\n<Collection>\n";
            for (const auto& s : snapshots_)
                os << "<DataSet timestep=\"" << s.time << "\" part=\"0\" file=\"" << s.*file
                   << "\"/>\n";
            os << "</Collection>\n</VTKFile>\n";
            os.flush();
            if (!os) throw input_error(detail::concat("error writing '", tmp.string(), "'"));
        }
        // rename() replaces the old series in one step: a reader never sees half a file.
        std::error_code ec;
        std::filesystem::rename(tmp, target, ec);
        if (ec)
            throw input_error(
                detail::concat("cannot replace '", target.string(), "': ", ec.message()));
    }

    std::filesystem::path dir_;
    std::string prefix_;
    std::size_t interval_;
    std::vector<Snapshot> snapshots_;
    std::vector<ContactRecord> contacts_;
    std::size_t last_step_ = std::numeric_limits<std::size_t>::max();
};

} // namespace viscodem
