#include "fruitmesh/volume/audit.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/volume/exact_volume.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"

namespace fruitmesh {
namespace {

/// Runs one volume method, turning its Error into the figure's reason.
template <typename Method>
VolumeFigure measure(Method&& method) {
  VolumeFigure figure;
  const Stopwatch clock;
  try {
    figure.volume_m3 = method();
  } catch (const Error& e) {
    figure.reason = e.what();
  }
  figure.ms = clock.elapsed_ms();
  return figure;
}

}  // namespace

AuditResult audit_mesh(const Mesh& mesh, const AuditParams& params) {
  AuditResult result;
  result.topology = analyze_topology(mesh);  // Error for a face index out of range
  if (mesh.faces.empty()) throw Error("audit: the mesh has no faces");
  result.self_intersecting = self_intersects(mesh);

  const std::string open_reason = "the mesh is open (" +
                                  std::to_string(result.topology.boundary_edges) +
                                  " boundary edges): it bounds no volume";
  if (result.topology.closed) {
    result.exact = measure([&] { return exact_volume_m3(mesh); });
    result.tetgen = measure([&] {
      result.tetgen_result = tetgen_volume(mesh, params.tetgen);
      return result.tetgen_result.volume_m3;
    });
  } else {
    result.exact.reason = open_reason;
    result.tetgen.reason = open_reason;
  }
  result.rays = measure([&] {
    result.rays_result = ray_volume(mesh, params.rays);
    return result.rays_result.volume_m3;
  });

  std::vector<double> figures;
  for (const VolumeFigure* f : {&result.exact, &result.tetgen, &result.rays}) {
    if (f->volume_m3) figures.push_back(*f->volume_m3);
  }
  if (figures.size() >= 2) {
    const double reference = result.exact.volume_m3
                                 ? std::abs(*result.exact.volume_m3)
                                 : std::max(std::abs(figures[0]), std::abs(figures[1]));
    double largest = 0;
    for (std::size_t i = 0; i < figures.size(); ++i) {
      for (std::size_t j = i + 1; j < figures.size(); ++j) {
        largest = std::max(largest, std::abs(figures[i] - figures[j]));
      }
    }
    if (reference > 0) result.max_rel_disagreement = largest / reference;
  }
  return result;
}

}  // namespace fruitmesh
