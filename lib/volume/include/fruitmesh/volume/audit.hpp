#pragma once
/// \file
/// The volume audit: a mesh's topology, whether it self-intersects, and its volume three
/// independent ways (exact signed tetrahedra, TetGen tetrahedra, Embree rays) with their
/// largest disagreement.

#include <optional>
#include <string>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/volume/ray_volume.hpp"
#include "fruitmesh/volume/tetgen_volume.hpp"

namespace fruitmesh {

struct AuditParams {
  TetgenParams tetgen;  ///< set tetgen.keep_tets to get the tetrahedra back
  RayVolumeParams rays;
};

/// One volume figure, or why there is none.
struct VolumeFigure {
  std::optional<double> volume_m3;  ///< empty when the method cannot apply to this mesh
  std::string reason;               ///< why volume_m3 is empty; empty otherwise
  double ms = 0;                    ///< wall time of the method
};

struct AuditResult {
  MeshTopology topology;
  bool self_intersecting = false;  ///< see self_intersects()
  VolumeFigure exact;              ///< exact_volume_m3; needs a closed mesh
  VolumeFigure tetgen;             ///< tetgen_volume; needs a closed mesh TetGen accepts
  VolumeFigure rays;               ///< RayCaster::volume; any mesh, see rays_result.odd_rays
  RayVolumeResult rays_result;     ///< the ray integral's diagnostics
  TetgenResult tetgen_result;      ///< TetGen's counts (and tetrahedra when asked)
  /// max |a - b| / |exact| over the pairs of available figures (the largest one when there is
  /// no exact figure); empty with fewer than two figures.
  std::optional<double> max_rel_disagreement;
};

/// Runs every check and volume method on the mesh as it is (no welding or repair). Error only
/// for a mesh with no faces or a face index out of range; a method that cannot apply leaves
/// its figure empty with a reason.
AuditResult audit_mesh(const Mesh& mesh, const AuditParams& params = {});

}  // namespace fruitmesh
