#pragma once
/// \file
/// Whether a cloud was seen from all sides. A camera sees one surface along each of its rays,
/// the nearest; a cloud fused from views around the fruit (a turntable, a multi-camera rig,
/// photogrammetry) has a second surface, the far side, behind the first along most rays
/// through it. That is the test: the rays from one viewpoint through the cloud, binned on a
/// grid across the cloud's angular extent, and the share of them whose depths split into two
/// surfaces, apart by more than a quarter of the cloud's thickness (its extent along its
/// smallest principal axis: a fruit's front and back lie about that far apart along most rays
/// whichever way it is seen, one surface's noise and relief well under it).

#include <cstddef>
#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

struct CoverageParams {
  int grid = 32;                   ///< rays binned on grid x grid cells across the angular extent
  double gap_of_thickness = 0.25;  ///< two surfaces: a gap between consecutive depths in a
                                   ///< cell above this share of the cloud's thickness
  double min_share = 0.5;          ///< seen from all sides: at least this share of the cells
                                   ///< holding two points or more show two surfaces
  std::size_t min_points = 100;    ///< fewer points are never called seen from all sides
};

struct Coverage {
  std::size_t rays = 0;          ///< cells with two points or more
  std::size_t two_surfaces = 0;  ///< of them, cells showing two surfaces
  double share = 0.0;            ///< two_surfaces / rays (0 without rays)
  bool all_sides = false;        ///< share >= min_share, with min_points points at least
};

/// The coverage of `points` seen from `viewpoint` (the camera, in the points' frame). The
/// angular extent and the thickness are taken between the 1st and 99th percentiles, so a
/// few outliers do not stretch them. Never throws: empty or degenerate input is not
/// seen from all sides.
Coverage view_coverage(const std::vector<Vec3>& points, const Vec3& viewpoint,
                       const CoverageParams& params = {});

}  // namespace fruitmesh
