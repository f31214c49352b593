#pragma once
// The CGAL strategies behind reconstruct_surface (surface.cpp), split over two translation
// units so that neither holds more than two of CGAL's heavy packages (docs/architecture.md
// gives their compile time and memory). Each returns a mesh it
// has tried to close and orient outward, or a failure; surface.cpp checks the topology.

#include <string>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/reconstruct/surface.hpp"

namespace fruitmesh::detail {

struct BackendSurface {
  Mesh mesh;
  std::string failure;  ///< empty when a mesh was made
  double scale_m = 0;   ///< the length the strategy used (alpha radius, wrap alpha)
};

// surface_delaunay.cpp
BackendSurface alpha_shape_surface(const std::vector<Vec3>& points, double spacing_m,
                                   const SurfaceParams& params);
BackendSurface advancing_front_surface(const std::vector<Vec3>& points,
                                       const SurfaceParams& params);

// surface_implicit.cpp
BackendSurface alpha_wrap_surface(const std::vector<Vec3>& points, double spacing_m,
                                  const SurfaceParams& params);
BackendSurface poisson_surface(const FruitPoints& input, double spacing_m,
                               const SurfaceParams& params);

}  // namespace fruitmesh::detail
