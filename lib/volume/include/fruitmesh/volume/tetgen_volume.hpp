#pragma once
/// \file
/// The volume of a closed surface mesh as the sum of the tetrahedra TetGen fills it with, and
/// the tetrahedra themselves for finite-element users (MEDIT .mesh or legacy VTK files).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh {

using Tetrahedron = std::array<std::uint32_t, 4>;  ///< node indices

/// A tetrahedral mesh: nodes in metres and tetrahedra as node-index quadruples.
struct TetMesh {
  std::vector<Vec3> nodes;        ///< N positions, metres
  std::vector<Tetrahedron> tets;  ///< T tetrahedra, each positively oriented
};

struct TetgenParams {
  /// TetGen quality switches appended to the fixed "pzQMAn" (tetrahedralise the surface, index
  /// from zero, print nothing, keep nearly coplanar facets, number the regions, give the
  /// neighbours), e.g. "q1.414a1e-8" for radius-edge ratio 1.414 and at most
  /// 1e-8 m^3 per tetrahedron. Empty by default: the constrained Delaunay tetrahedralisation
  /// of the surface, the fewest tetrahedra and no Steiner points on the surface unless TetGen
  /// needs them to recover it, so the sum equals the surface's volume up to rounding. Accepted:
  /// the mesh-shaping switches q, a, Y, O, S, T, M with their numbers (digits, '.', '/', 'e',
  /// '-'); switches that print, write files or change the output layout are refused.
  std::string quality_switches;
  bool keep_tets = false;  ///< return the tetrahedra; off: they cost 16 bytes each plus 24 per node
  /// [s] TetGen is stopped past this and the call fails: libtet 1.5.0 can loop on surfaces
  /// with many coplanar facets, where the meshes it takes need a fraction of a second to
  /// seconds (docs/audit.md gives both).
  /// At most 1e6.
  double time_limit_s = 60;
};

struct TetgenResult {
  double volume_m3 = 0;            ///< sum of the solid's tetrahedra (Neumaier compensated sum)
  std::size_t nodes = 0;           ///< TetGen's output nodes, input vertices included
  std::size_t tets = 0;            ///< tetrahedra of the solid (cavities' left out)
  std::size_t steiner_points = 0;  ///< nodes TetGen added beyond the input vertices
  TetMesh mesh;                    ///< the solid's tetrahedra when params.keep_tets, else empty
};

/// Tetrahedralises a closed surface with TetGen (libtet, built with TETLIBRARY so that its
/// failures are exceptions) and sums the tetrahedra of the solid it bounds. TetGen fills every
/// region the surface encloses; the solid is the regions a path to the outside leaves through
/// the surface an odd number of times (a shell inside a shell bounds a cavity, whichever way
/// its faces point), found from the regions' adjacency. Vertices at one position are passed as
/// one point, faces that then repeat a vertex (zero volume) are left out, and so are vertices
/// no face uses. TetGen runs in a child process (fork): libtet 1.5.0 ends the process on some
/// surfaces it should take (an assertion in its cavity filling, seen on convex hulls of fruit
/// scans), which is then this function's Error, not a crash. Error, in one line, for an open
/// mesh, bad switches, a self-intersecting surface (checked with self_intersects() before
/// TetGen runs: libtet 1.5.0 frees its memory twice when it gives up), a TetGen abort, a run
/// past params.time_limit_s (the child is killed), or any other TetGen refusal. Calls from
/// several threads run one after another.
TetgenResult tetgen_volume(const Mesh& mesh, const TetgenParams& params = {});

/// The tetrahedra as an ASCII MEDIT file (MeshVersionFormatted 2, 1-based indices, reference
/// 0), read by Gmsh, MEDIT and MMG.
std::string format_tets_medit(const TetMesh& tets);

/// The tetrahedra as an ASCII legacy VTK unstructured grid (cell type 10), read by ParaView.
std::string format_tets_vtk(const TetMesh& tets);

/// Writes the tetrahedra atomically, MEDIT for ".mesh" and legacy VTK for ".vtk"; Error for
/// any other extension (nothing is written then).
void write_tets(const std::filesystem::path& path, const TetMesh& tets);

}  // namespace fruitmesh
