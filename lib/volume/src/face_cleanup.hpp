#pragma once
// Faces that bound nothing, shared by repair and the TetGen input: after welding, a face that
// repeats a vertex, and a pair of faces on the same vertices run in opposite directions (a
// zero-volume fin, as 016_pear's coincident vertices leave once welded). Dropping either
// changes no signed volume.

#include <algorithm>
#include <cstddef>
#include <map>
#include <vector>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh::detail {

struct FaceCleanup {
  std::vector<Triangle> faces;  ///< what is kept, in input order
  std::size_t degenerate = 0;   ///< faces that repeat a vertex index
  std::size_t cancelling = 0;   ///< faces dropped in opposite-direction pairs
  std::size_t duplicate = 0;    ///< same-direction copies of an earlier face
};

/// With keep_duplicates, same-direction copies are kept (for a caller that must see them).
inline FaceCleanup clean_faces(const std::vector<Triangle>& input, bool keep_duplicates) {
  FaceCleanup out;
  // Key: sorted vertices; value: indices into out.faces of the kept faces on them.
  std::map<Triangle, std::vector<std::size_t>> on_vertices;
  std::vector<bool> dropped;
  for (const Triangle& t : input) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++out.degenerate;
      continue;
    }
    Triangle key = t;
    std::sort(key.begin(), key.end());
    std::vector<std::size_t>& kept = on_vertices[key];
    // Same direction: t is a rotation of the earlier face.
    auto same_direction = [&t](const Triangle& u) {
      for (int k = 0; k < 3; ++k) {
        if (u[k] == t[0]) return u[(k + 1) % 3] == t[1];
      }
      return false;
    };
    const auto opposite = std::find_if(kept.begin(), kept.end(), [&](std::size_t i) {
      return !dropped[i] && !same_direction(out.faces[i]);
    });
    if (opposite != kept.end()) {
      dropped[*opposite] = true;
      out.cancelling += 2;
      kept.erase(opposite);
      continue;
    }
    if (!keep_duplicates && !kept.empty()) {
      ++out.duplicate;
      continue;
    }
    kept.push_back(out.faces.size());
    out.faces.push_back(t);
    dropped.push_back(false);
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < out.faces.size(); ++i) {
    if (!dropped[i]) out.faces[w++] = out.faces[i];
  }
  out.faces.resize(w);
  return out;
}

}  // namespace fruitmesh::detail
