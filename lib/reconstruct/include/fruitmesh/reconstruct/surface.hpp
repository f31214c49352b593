#pragma once
/// \file
/// Closed surfaces from a fruit's points, strategy by strategy (docs/strategies.md): the convex
/// hull, CGAL's regularized alpha shape, alpha wrap, Poisson and advancing front, and a 2.5D
/// height field down to the table. Every strategy returns a closed, manifold, outward mesh and
/// its volume, or says why it could not (SurfaceResult::ok, ::failure); none throws for a
/// geometric failure. Length parameters are multiples of the measured point spacing, so the
/// same defaults serve any scale and any sensor density.

#include <cstddef>
#include <string>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/types.hpp"
#include "fruitmesh/reconstruct/convex_hull.hpp"

namespace fruitmesh {

enum class SurfaceMethod {
  kHull,         ///< exact convex hull (convex_hull.hpp)
  kAlpha,        ///< CGAL Alpha_shape_3, regularized, boundary of its one solid component
  kWrap,         ///< CGAL alpha_wrap_3: watertight, intersection-free, offset outward
  kPoisson,      ///< CGAL Poisson surface reconstruction (Kazhdan et al. 2006)
  kAfront,       ///< CGAL advancing front surface reconstruction, holes filled (PMP)
  kHeightfield,  ///< the observed surface's columns down to the table plane, 2.5D
};

/// "hull", "alpha", "wrap", "poisson", "afront", "heightfield"; Error naming them otherwise.
SurfaceMethod surface_method_from_name(const std::string& name);
const char* surface_method_name(SurfaceMethod method);

/// A fruit's points and what is known about how they were seen (one frame, any: camera or
/// fruit frame, metres).
struct FruitPoints {
  std::vector<Vec3> points;  ///< N points: the observed ones, then (optionally) mirror images
  /// The first `observed` points were seen by the camera; points [observed, N) are the mirror
  /// images of points [0, N - observed) in that order (mirror_complete's layout). N when 0.
  std::size_t observed = 0;
  /// Empty, or one outward unit normal per point, which Poisson then uses as given; when empty
  /// it fits them (jet fitting, turned toward the viewpoint, reflected for mirror images).
  std::vector<Vec3> normals;
  Vec3 viewpoint = Vec3::Zero();       ///< the camera; observed normals face it (Poisson)
  Vec3 mirror_normal = Vec3::UnitZ();  ///< unit normal of the mirror plane (mirror images only)
  /// The table plane {p : table_normal . p = table_offset_m}, table_normal a unit vector
  /// pointing from the fruit toward the table (the fruit frame's z). Heightfield only.
  Vec3 table_normal = Vec3::UnitZ();
  double table_offset_m = 0.0;
};

struct SurfaceParams {
  /// The hull: 2 mm cells, a faster hull for volumes a fraction of a percent lower, and no
  /// interior cull, since after thinning few points lie inside the hull and the cull costs
  /// more than it saves (both measured in docs/results.md, "Measured choices in the code").
  /// The one absolute length here: the hull needs no spacing. {.thin_cell_m = 0} with the
  /// cull is the exact hull of every point.
  HullParams hull{.cull_interior = false, .thin_cell_m = 2.0e-3};
  /// [m] Point spacing the rules below scale with; 0 = measured as the median distance from
  /// each point to its nearest neighbour (robust to the denser silhouette and to outliers).
  double spacing_m = 0.0;
  /// Alpha shape: the radius sqrt(alpha) is the larger of this many spacings and CGAL's
  /// smallest alpha giving one solid component with every point on or inside it. Four
  /// spacings bridge the gaps of a depth scan's rows (up to ~2 spacings on slopes) with margin.
  /// Exterior cells a ball of that radius cannot reach from outside join the solid.
  double alpha_radius_spacings = 4.0;
  /// Alpha shape: the radius is doubled up to this many times while the points' centroid lies
  /// outside the solid (the ball got inside through a gap wider than the rule's radius).
  int alpha_max_doublings = 4;
  /// Alpha wrap: first ball radius alpha, in spacings; doubled (up to wrap_max_doublings
  /// times) while the wrap falls through a gap and is not one surface of sphere topology.
  /// Smaller is closer to the points' shape and slower; 3 spacings bridge a scan's row gaps.
  double wrap_alpha_spacings = 3.0;
  int wrap_max_doublings = 4;  ///< up to 48 spacings (34 mm at 0.7 mm): a fruit's size
  /// Alpha wrap: offset of the wrap outside the points, in spacings. The volume grows by about
  /// area x offset (docs/strategies.md measures it); smaller offsets cost time.
  double wrap_offset_spacings = 0.25;
  /// Poisson: neighbours of the jet fit for normals (CGAL's examples use 18 for 2-ring
  /// neighbourhoods of scans).
  std::size_t poisson_jet_neighbors = 18;
  double poisson_angle_deg = 20.0;      ///< [deg] smallest facet angle of the mesher (CGAL's)
  double poisson_radius_spacings = 30;  ///< Delaunay-ball radius bound, spacings (CGAL's)
  /// Surface-distance bound of the mesher, spacings. The mesh's vertices lie on the implicit
  /// surface and its facets are chords inside it, so a looser bound loses volume and a tighter
  /// one costs time (docs/results.md, "Measured choices in the code").
  double poisson_distance_spacings = 0.25;
  unsigned poisson_seed = 1;  ///< CGAL's default random generator is clock-seeded: reproducible
  /// Poisson: the surface mesher stops, and the strategy fails, when its triangulation passes
  /// this many vertices per input point (mirror images count). A mesh that follows the points
  /// needs about one vertex per point or fewer (docs/strategies.md); a mesher refining without
  /// end grows until memory runs out, and the cap bounds its memory by the input's size.
  double poisson_max_vertices_per_point = 10.0;
  /// Advancing front: a candidate triangle outside the beta-wedge is refused when its radius
  /// exceeds this many times its neighbour's (CGAL's default 5).
  double afront_radius_ratio = 5.0;
  double afront_beta_rad = 0.52;  ///< [rad] half-angle of the wedge (CGAL's default, 30 deg)
  /// Height field: square cells of this many spacings on the table plane: ~4 points in a cell
  /// seen from above, so few cells of the footprint are empty.
  double heightfield_cell_spacings = 2.0;
};

struct SurfaceResult {
  bool ok = false;             ///< a closed, manifold, outward mesh with positive volume was made
  std::string failure;         ///< why not, one line (empty when ok)
  Mesh mesh;                   ///< closed, manifold, outward triangles (same frame as the points)
  double volume_m3 = 0.0;      ///< enclosed volume, compensated signed-tetrahedra sum (eq. 10)
  bool watertight = false;     ///< mesh is closed, manifold and oriented (analyze_topology)
  double spacing_m = 0.0;      ///< the spacing the rules used (0 for the hull: it uses none)
  double scale_m = 0.0;        ///< the strategy's length: alpha radius, wrap alpha, cell size
  std::size_t components = 0;  ///< connected components of the mesh (1 when ok)
};

/// Median nearest-neighbour distance of `points`, metres (0 for fewer than 2 points).
double median_spacing_m(const std::vector<Vec3>& points);

/// One strategy on `input`. Throws Error only for malformed input (non-finite coordinates,
/// observed > N, more mirror images than observed points, normals not one per point, negative
/// parameters); degenerate
/// geometry (too few points, coplanar, no closed surface) is a failure in the result.
SurfaceResult reconstruct_surface(SurfaceMethod method, const FruitPoints& input,
                                  const SurfaceParams& params = {});

}  // namespace fruitmesh
