#pragma once
/// \file
/// Piles: fruits dropped one after another onto the table so that each comes to rest on the
/// table or on fruits already placed. Each fruit falls straight down in its lying pose (with a
/// seeded yaw) from a seeded spot near the pile's centre; contact is found by ray casting
/// (every vertex of the falling fruit down into the placed fruits, every vertex of the placed
/// fruits up into the falling one, and the table), and an edge-crossing check (every edge of
/// one mesh against the other's triangles) lifts the fruit until no surfaces cross. Of a few
/// candidate spots the one where the fruit ends lowest is kept: a crude stand-in for settling.
/// With a row gap, the fruits lie on the table in a row along x instead, each with a seeded yaw,
/// slid against the one before until that gap is left between them (a grading line's lane).

#include <cstdint>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/rig/scene.hpp"

namespace fruitmesh::rig {

struct PileParams {
  std::uint64_t seed = 1;           ///< seeds the drop spots and yaws
  int candidates = 3;               ///< drop spots tried per fruit; the lowest rest is kept
  double drop_radius_factor = 0.3;  ///< drop spots lie in a disc of radius factor * largest
                                    ///< fruit extent * sqrt(fruit count) about the origin. With
                                    ///< 3 candidates, about half of 6 strawberries end up on
                                    ///< other fruit (0.15: a tower; 0.4 and 6: mostly one layer)
  double clearance_m = 1e-6;        ///< gap left at a fruit-fruit contact: Embree meshes are
                                    ///< float (about 4e-9 m at 5 cm), so touching exactly
                                    ///< would read as crossing
  double row_gap_m = 0.0;           ///< 0: a pile; > 0: a row along x with this gap (along x)
                                    ///< between neighbours
  LyingPoseParams lying;            ///< each fruit falls (or lies) in its lying pose, settled
  int threads = 1;                  ///< Embree build threads
};

struct PileResult {
  std::vector<Mat4> T_world_model;  ///< one per fruit, in drop order
  std::vector<int> rests_on;        ///< -1 = the table, else the index of a fruit it touches
  std::vector<double> gap_m;        ///< distance left at that contact (0 on the table)
  std::size_t lifts = 0;            ///< times an edge crossing made a fruit rise a little
};

/// Drops the fruits in order. Error for an empty list, a null or open mesh, bad parameters.
PileResult build_pile(const std::vector<const Mesh*>& fruits, const PileParams& params = {});

}  // namespace fruitmesh::rig
