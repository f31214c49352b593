#include "fruitmesh/core/mesh_topology.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/statistics.hpp"

namespace fruitmesh {
namespace {

/// Union-find with path halving.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

/// One directed edge of a face: from -> to, in face `face`.
struct HalfEdge {
  std::uint32_t low, high;  // the undirected edge, low < high
  bool forward;             // true when the face runs low -> high
  std::uint32_t face;
};

}  // namespace

MeshTopology analyze_topology(const Mesh& mesh) {
  MeshTopology topo;
  topo.vertices = mesh.num_vertices();
  topo.faces = mesh.num_faces();
  for (const Triangle& t : mesh.faces) {
    for (std::uint32_t v : t) {
      if (v >= mesh.num_vertices()) throw Error("mesh face refers to a vertex it does not have");
    }
  }

  // Sorting the half-edges groups each undirected edge's uses together.
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(3 * mesh.num_faces());
  std::vector<bool> referenced(mesh.num_vertices(), false);
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f) {
    const Triangle& t = mesh.faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++topo.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      half_edges.push_back({std::min(a, b), std::max(a, b), a < b, f});
      referenced[a] = true;
    }
  }
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.low != y.low ? x.low < y.low : x.high < y.high;
  });

  std::size_t edges = 0;
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i;
    while (j < half_edges.size() && half_edges[j].low == half_edges[i].low &&
           half_edges[j].high == half_edges[i].high) {
      ++j;
    }
    const std::size_t uses = j - i;
    ++edges;
    if (uses == 1) ++topo.boundary_edges;
    if (uses > 2) ++topo.non_manifold_edges;
    if (uses == 2 && half_edges[i].forward == half_edges[i + 1].forward) ++topo.misoriented_edges;
    i = j;
  }

  // A vertex is manifold when its faces form one fan: faces around it joined through the
  // edges they share at it. Faces are grouped per vertex, then united through shared edges.
  std::vector<std::vector<std::uint32_t>> vertex_faces(mesh.num_vertices());
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f) {
    const Triangle& t = mesh.faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    for (std::uint32_t v : t) vertex_faces[v].push_back(f);
  }
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto& faces = vertex_faces[v];
    if (faces.size() < 2) continue;
    DisjointSets fans(faces.size());
    // Two faces at v share an edge at v when they share another vertex besides v.
    std::unordered_map<std::uint32_t, std::size_t> first_face_with;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (std::uint32_t w : mesh.faces[faces[i]]) {
        if (w == v) continue;
        const auto [it, inserted] = first_face_with.try_emplace(w, i);
        if (!inserted) fans.unite(i, it->second);
      }
    }
    std::size_t groups = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) groups += fans.find(i) == i;
    if (groups > 1) ++topo.non_manifold_vertices;
  }

  DisjointSets components(mesh.num_vertices());
  for (const Triangle& t : mesh.faces) {
    components.unite(t[0], t[1]);
    components.unite(t[1], t[2]);
  }
  // A component is counted at its root, once, whichever vertex the root is: a degenerate face
  // can make the root a vertex that no other face uses, which is not itself referenced.
  std::vector<bool> counted(mesh.num_vertices(), false);
  std::size_t used_vertices = 0;
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) {
    if (!referenced[v]) continue;
    ++used_vertices;
    const std::size_t root = components.find(v);
    if (!counted[root]) {
      counted[root] = true;
      ++topo.components;
    }
  }
  // A vertex used only by degenerate faces counts as unreferenced here.
  topo.unreferenced_vertices = mesh.num_vertices() - used_vertices;
  const std::size_t good_faces = mesh.num_faces() - topo.degenerate_faces;
  topo.euler_characteristic =
      static_cast<long>(used_vertices) - static_cast<long>(edges) + static_cast<long>(good_faces);
  topo.closed = good_faces > 0 && topo.boundary_edges == 0;
  topo.manifold = good_faces > 0 && topo.non_manifold_edges == 0 &&
                  topo.non_manifold_vertices == 0 && topo.degenerate_faces == 0;
  topo.oriented = topo.manifold && topo.misoriented_edges == 0;
  if (topo.closed && topo.oriented) {
    // Each closed orientable component has chi = 2 - 2g, so sum g = components - chi / 2.
    topo.genus = static_cast<long>(topo.components) - topo.euler_characteristic / 2;
  }
  return topo;
}

WeldResult weld_coincident_vertices(const Mesh& mesh) {
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      return (k[0] * 0x9E3779B97F4A7C15ull) ^ (k[1] * 0xC2B2AE3D27D4EB4Full) ^
             (k[2] * 0x165667B19E3779F9ull);
    }
  };
  std::unordered_map<std::array<std::uint64_t, 3>, std::uint32_t, KeyHash> first;
  first.reserve(mesh.num_vertices());
  WeldResult result;
  std::vector<std::uint32_t> remap(mesh.num_vertices());
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3& p = mesh.vertices[v];
    // + 0.0 folds -0.0 into 0.0, which are the same position.
    const std::array<std::uint64_t, 3> key{std::bit_cast<std::uint64_t>(p.x() + 0.0),
                                           std::bit_cast<std::uint64_t>(p.y() + 0.0),
                                           std::bit_cast<std::uint64_t>(p.z() + 0.0)};
    const auto [it, inserted] =
        first.try_emplace(key, static_cast<std::uint32_t>(result.mesh.vertices.size()));
    if (inserted)
      result.mesh.vertices.push_back(p);
    else
      ++result.merged_vertices;
    remap[v] = it->second;
  }
  result.mesh.faces.reserve(mesh.num_faces());
  for (const Triangle& t : mesh.faces)
    result.mesh.faces.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return result;
}

double signed_volume_m3(const Mesh& mesh) {
  if (mesh.faces.empty()) throw Error("cannot take the volume of a mesh with no faces");
  const Vec3 origin = mesh.vertices[mesh.faces.front()[0]];
  // The determinants' compensated sum, divided by 6 once at the end: exact to about one
  // rounding of the total when the determinants are exact (integer input).
  CompensatedSum sum;
  for_each_face_about(mesh, origin, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    sum.add(a.dot(b.cross(c)));
  });
  return sum.value() / 6.0;
}

std::optional<Vec3> solid_centroid(const Mesh& mesh) {
  if (mesh.faces.empty()) return std::nullopt;
  const Vec3& o = mesh.vertices[mesh.faces.front()[0]];
  Vec3 moment = Vec3::Zero();
  double volume6 = 0.0;
  for_each_face_about(mesh, o, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double v6 = a.dot(b.cross(c));
    volume6 += v6;
    moment += v6 * (a + b + c) / 4.0;
  });
  if (!(volume6 > 0.0)) return std::nullopt;
  return o + moment / volume6;
}

}  // namespace fruitmesh
