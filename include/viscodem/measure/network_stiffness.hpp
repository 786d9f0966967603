#pragma once
// Static stiffness of a sample's contact network against one wall: the force per unit
// displacement the wall meets when it moves into the sample along its normal, every other wall
// held, every free body in equilibrium (x, y and rotation), each contact a pair of linear
// springs (normal and tangential) that the caller chooses.
//
//   double k = wall_network_stiffness(sim, BoxWalls{}.top, [&](const ContactView& c) {
//       return ContactSprings{k_n[c.rule], k_t[c.rule]};
//   });
//
// Why a solve and not the Voigt sum  sum k (l_y n_y)^2 / H^2: the Voigt bound takes every
// contact strained as the whole sample is, which a granular sample is not. Where stiff grain
// contacts sit in series with soft binder (bitumen films between quartz, cold), the network is
// several times softer than the bound; a quasi-static load period set from the bound then lets
// the inertia grow by as much (oilsand/cyclic.hpp). The solve sees the chains as they are.
//
// The assembled system is K u = f over 3 degrees of freedom per free body, K = sum_c k g g^T
// with g the contact's relative displacement per body motion. The stiffness is 2 E for a unit
// wall displacement (E the elastic energy at equilibrium), which needs no reaction bookkeeping.
// Rattlers and loose clusters make K singular: every diagonal gets 1e-10 of its kind's mean
// (translations, rotations), springs to ground far too weak to carry load.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "viscodem/contact/contact_view.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/vec2.hpp"

namespace viscodem {

/// The two springs of one contact in the network solve [N/m]; both 0 leave the contact out.
struct ContactSprings {
    double normal = 0.0;
    double tangential = 0.0;
};

/// Stiffness [N/m] of the contact network against wall `moving` displaced along its inward
/// normal (see the header comment). springs(const ContactView&) -> ContactSprings.
template <class Sim, class Springs>
double wall_network_stiffness(const Sim& sim, std::size_t moving, Springs&& springs) {
    const auto& a = sim.assembly();
    require(moving < a.walls.size(),
            detail::concat("network stiffness: wall ", moving, " is not below the wall count ",
                           a.walls.size()));
    const Vec2 wall_shift = a.walls[moving].normal(); // unit displacement into the sample
    const std::size_t bodies = a.body_count();
    // Free bodies carry 3 unknowns; kinematic ones (and walls) are held.
    std::vector<std::int64_t> first(bodies, -1);
    std::int64_t n = 0;
    for (std::size_t b = 0; b < bodies; ++b)
        if (!a.is_kinematic(b)) {
            first[b] = n;
            n += 3;
        }

    // One spring: its stretch is g . u + shift over the (at most 6) unknowns of its two bodies.
    struct Spring {
        double k;
        std::int64_t dof[6];
        double g[6];
        double shift;
    };
    std::vector<Spring> list;
    const auto add_side = [&](Spring& s, int slot, std::uint32_t pebble, Vec2 lever, Vec2 dir,
                              double sign) {
        const std::int64_t f = first[a.pebble_body[pebble]];
        for (int d = 0; d < 3; ++d) s.dof[slot + d] = f < 0 ? -1 : f + d;
        s.g[slot + 0] = sign * dir.x;
        s.g[slot + 1] = sign * dir.y;
        s.g[slot + 2] = sign * cross(lever, dir);
    };
    sim.for_each_contact([&](const ContactView& c) {
        const ContactSprings k = springs(c);
        require(k.normal >= 0.0 && k.tangential >= 0.0 && std::isfinite(k.normal) &&
                    std::isfinite(k.tangential),
                detail::concat("network stiffness: contact springs must be finite and >= 0, got "
                               "normal ",
                               k.normal, " N/m, tangential ", k.tangential, " N/m (rule ", c.rule,
                               ")"));
        // Lever arms from the body centroids to the contact point.
        const Vec2 r_i = c.point - a.pebble_position[c.i] + a.pebble_offset[c.i];
        const Vec2 dirs[2] = {c.normal, perp(c.normal)};
        const double ks[2] = {k.normal, k.tangential};
        for (int m = 0; m < 2; ++m) {
            if (ks[m] == 0.0) continue;
            Spring s{ks[m], {-1, -1, -1, -1, -1, -1}, {}, 0.0};
            add_side(s, 0, c.i, r_i, dirs[m], -1.0); // i moving along +dir closes the gap
            if (c.is_wall) {
                if (c.j == moving) s.shift = dot(wall_shift, dirs[m]);
            } else {
                add_side(s, 3, c.j, r_i - c.body_branch, dirs[m], 1.0);
            }
            list.push_back(s);
        }
    });

    Eigen::VectorXd u; // the free bodies' displacements; none when every body is held
    if (n > 0) {
        std::vector<Eigen::Triplet<double>> triplets;
        triplets.reserve(list.size() * 36 + std::size_t(n));
        Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
        double diag_sum[2] = {0.0, 0.0}; // translations, rotations
        for (const Spring& s : list)
            for (int p = 0; p < 6; ++p) {
                if (s.dof[p] < 0) continue;
                f[s.dof[p]] -= s.k * s.g[p] * s.shift;
                for (int q = 0; q < 6; ++q)
                    if (s.dof[q] >= 0)
                        triplets.emplace_back(s.dof[p], s.dof[q], s.k * s.g[p] * s.g[q]);
                diag_sum[s.dof[p] % 3 == 2] += s.k * s.g[p] * s.g[p];
            }
        // Two translations and one rotation per free body.
        const double diag_count[2] = {2.0 * double(n / 3), double(n / 3)};
        double ridge[2];
        for (int kind = 0; kind < 2; ++kind) {
            const double mean = diag_sum[kind] / diag_count[kind];
            ridge[kind] = mean > 0.0 ? 1e-10 * mean : 1.0;
        }
        for (std::int64_t d = 0; d < n; ++d) triplets.emplace_back(d, d, ridge[d % 3 == 2]);
        Eigen::SparseMatrix<double> K(n, n);
        K.setFromTriplets(triplets.begin(), triplets.end());
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K);
        require(solver.info() == Eigen::Success,
                "network stiffness: the contact network's stiffness matrix could not be factored");
        u = solver.solve(f);
        require(solver.info() == Eigen::Success && u.allFinite(),
                "network stiffness: the solve failed (a non-finite displacement)");
    }

    double e2 = 0.0; // 2 x the elastic energy = the stiffness for a unit displacement
    for (const Spring& s : list) {
        double stretch = s.shift;
        for (int p = 0; p < 6; ++p)
            if (s.dof[p] >= 0) stretch += s.g[p] * u[s.dof[p]];
        e2 += s.k * stretch * stretch;
    }
    return e2;
}

} // namespace viscodem
