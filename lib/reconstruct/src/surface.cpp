// reconstruct_surface: input checks, the spacing rule, the dispatch to the strategies, the
// height field (no CGAL), and the one topology check every strategy's mesh passes.

#include "fruitmesh/reconstruct/surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/reconstruct/convex_hull.hpp"
#include "surface_backends.hpp"

namespace fruitmesh {
namespace {

constexpr const char* kMethodNames[] = {"hull",    "alpha",  "wrap",
                                        "poisson", "afront", "heightfield"};

bool finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

/// A square grid on the table plane: cell (i, j) covers [i, i+1) x [j, j+1) cells along (u, v).
class ColumnGrid {
 public:
  ColumnGrid(int width, int height) : width_(width), height_(height) {
    cells_.assign(static_cast<std::size_t>(width) * height, kEmpty);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width_ && j < height_; }
  double& at(int i, int j) { return cells_[static_cast<std::size_t>(j) * width_ + i]; }
  double at(int i, int j) const { return cells_[static_cast<std::size_t>(j) * width_ + i]; }
  bool occupied(int i, int j) const { return inside(i, j) && at(i, j) > 0; }
  static constexpr double kEmpty = -1.0;

 private:
  int width_, height_;
  std::vector<double> cells_;  ///< column height above the table, or kEmpty
};

constexpr int kDi[4] = {1, -1, 0, 0};
constexpr int kDj[4] = {0, 0, 1, -1};

/// Morphological closing of the footprint (dilate, then erode, by one cell in the 8-neighbourhood):
/// fills the empty cells and one-cell channels that irregular sampling leaves between points
/// without moving the outline; a filled cell takes the mean height of its occupied 8-neighbours.
void close_footprint(ColumnGrid& grid) {
  const int w = grid.width(), h = grid.height();
  const auto any_neighbour = [](int i, int j, const auto& is_set) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (is_set(i + di, j + dj)) return true;
      }
    }
    return false;
  };
  std::vector<char> dilated(static_cast<std::size_t>(w) * h, 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      dilated[j * w + i] = any_neighbour(i, j, [&](int a, int b) { return grid.occupied(a, b); });
    }
  }
  const auto not_dilated = [&](int a, int b) {
    return !grid.inside(a, b) || !dilated[static_cast<std::size_t>(b) * w + a];
  };
  std::vector<std::pair<std::size_t, double>> filled;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (grid.occupied(i, j) || any_neighbour(i, j, not_dilated)) continue;
      double sum = 0;
      int count = 0;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if (grid.occupied(i + di, j + dj)) {
            sum += grid.at(i + di, j + dj);
            ++count;
          }
        }
      }
      if (count > 0) filled.emplace_back(static_cast<std::size_t>(j) * w + i, sum / count);
    }
  }
  for (const auto& [index, height] : filled) {
    grid.at(static_cast<int>(index % w), static_cast<int>(index / w)) = height;
  }
}

/// Keeps the largest 4-connected set of occupied cells (stray points make stray columns).
void keep_largest_footprint(ColumnGrid& grid) {
  std::vector<int> label(static_cast<std::size_t>(grid.width()) * grid.height(), -1);
  std::vector<std::size_t> sizes;
  std::vector<std::pair<int, int>> stack;
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      if (!grid.occupied(i, j) || label[j * grid.width() + i] >= 0) continue;
      const int id = static_cast<int>(sizes.size());
      sizes.push_back(0);
      stack.assign(1, {i, j});
      label[j * grid.width() + i] = id;
      while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        ++sizes[id];
        for (int d = 0; d < 4; ++d) {
          const int x = a + kDi[d], y = b + kDj[d];
          if (grid.occupied(x, y) && label[y * grid.width() + x] < 0) {
            label[y * grid.width() + x] = id;
            stack.emplace_back(x, y);
          }
        }
      }
    }
  }
  const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      if (label[j * grid.width() + i] != keep) grid.at(i, j) = ColumnGrid::kEmpty;
    }
  }
}

/// Mean height of the occupied 4-neighbours, or 0 when there is none.
double neighbour_mean(const ColumnGrid& grid, int i, int j) {
  double sum = 0;
  int count = 0;
  for (int d = 0; d < 4; ++d) {
    if (grid.occupied(i + kDi[d], j + kDj[d])) {
      sum += grid.at(i + kDi[d], j + kDj[d]);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

/// Empty cells the outside cannot reach through empty 4-neighbours are holes of the
/// footprint (pixels between scan rows): filled, inward from their rims, with neighbour means.
void fill_holes(ColumnGrid& grid) {
  const int w = grid.width(), h = grid.height();
  std::vector<char> outside(static_cast<std::size_t>(w) * h, 0);
  std::vector<std::pair<int, int>> stack;
  for (int i = 0; i < w; ++i) stack.insert(stack.end(), {{i, 0}, {i, h - 1}});
  for (int j = 0; j < h; ++j) stack.insert(stack.end(), {{0, j}, {w - 1, j}});
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (!grid.inside(i, j) || grid.occupied(i, j) || outside[j * w + i]) continue;
    outside[j * w + i] = 1;
    for (int d = 0; d < 4; ++d) stack.emplace_back(i + kDi[d], j + kDj[d]);
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        if (grid.occupied(i, j) || outside[j * w + i]) continue;
        const double mean = neighbour_mean(grid, i, j);
        if (mean > 0) {
          grid.at(i, j) = mean;
          changed = true;
        }
      }
    }
  }
}

/// Two cells touching only at a corner would pinch the surface there into a non-manifold
/// vertex: one of the two empty cells of each such 2 x 2 block is filled.
void remove_pinches(ColumnGrid& grid) {
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j + 1 < grid.height(); ++j) {
      for (int i = 0; i + 1 < grid.width(); ++i) {
        const bool a = grid.occupied(i, j), b = grid.occupied(i + 1, j);
        const bool c = grid.occupied(i, j + 1), d = grid.occupied(i + 1, j + 1);
        if (a && d && !b && !c) {
          grid.at(i + 1, j) = neighbour_mean(grid, i + 1, j);
          changed = true;
        } else if (b && c && !a && !d) {
          grid.at(i, j) = neighbour_mean(grid, i, j);
          changed = true;
        }
      }
    }
  }
}

detail::BackendSurface heightfield_surface(const FruitPoints& input, std::size_t observed,
                                           double spacing_m, const SurfaceParams& params) {
  detail::BackendSurface result;
  const double cell = params.heightfield_cell_spacings * spacing_m;
  result.scale_m = cell;
  const Vec3 n = input.table_normal.normalized();
  const Vec3 up = -n;
  const Vec3 u = up.unitOrthogonal();
  const Vec3 v = up.cross(u);  // u x v = up: counter-clockwise in (u, v) faces up
  double u_min = HUGE_VAL, v_min = HUGE_VAL, u_max = -HUGE_VAL, v_max = -HUGE_VAL;
  for (std::size_t k = 0; k < observed; ++k) {
    const Vec3& p = input.points[k];
    u_min = std::min(u_min, u.dot(p));
    u_max = std::max(u_max, u.dot(p));
    v_min = std::min(v_min, v.dot(p));
    v_max = std::max(v_max, v.dot(p));
  }
  const double cells_u = (u_max - u_min) / cell, cells_v = (v_max - v_min) / cell;
  constexpr double kMaxCells = 4e7;  // a 6000 x 6000 grid; beyond that the input is no fruit
  if (!(cells_u * cells_v < kMaxCells)) {
    result.failure = "heightfield: the points span too many cells";
    return result;
  }
  // Cells on a lattice fixed to the frame, not to the points, so the outermost points fall
  // anywhere in their cells (the half-cell rule below is then unbiased); one empty cell of
  // margin on every side keeps the footprint off the border.
  const double u0 = (std::floor(u_min / cell) - 1) * cell;
  const double v0 = (std::floor(v_min / cell) - 1) * cell;
  ColumnGrid grid(static_cast<int>(cells_u) + 4, static_cast<int>(cells_v) + 4);
  std::size_t above = 0;
  for (std::size_t k = 0; k < observed; ++k) {
    const Vec3& p = input.points[k];
    const double height = input.table_offset_m - n.dot(p);
    if (!(height > 0)) continue;  // on or behind the table: no column
    ++above;
    const int i = static_cast<int>((u.dot(p) - u0) / cell);
    const int j = static_cast<int>((v.dot(p) - v0) / cell);
    // The column of the highest point in the cell: the union of the visible points' columns.
    grid.at(i, j) = std::max(grid.at(i, j), height);
  }
  if (above < 3) {
    result.failure = "heightfield: fewer than 3 points above the table plane";
    return result;
  }
  close_footprint(grid);
  keep_largest_footprint(grid);
  fill_holes(grid);
  remove_pinches(grid);

  // Nodes are cell corners, (width + 1) x (height + 1); a node's height is the mean of its
  // occupied cells'. A footprint-boundary node moves a quarter cell inward on each axis where
  // its occupied cells lie to one side: a point anywhere in a boundary cell marks the whole
  // cell, so the cells' outline lies on average half a cell outside the points'. Half a cell
  // would undo that on average, but it can put a corner on its cell's diagonal or past it,
  // folding the quad's triangles over each other (most views of the synthetic set then
  // crossed themselves: docs/strategies.md); with every corner within a quarter cell of its lattice
  // position on each axis, two consecutive edges of a quad have along-components of at least 1/2
  // cell and cross-components of at most 1/2, so their cross product (each turn of the outline) is
  // at least 1/4 - 1/4 = 0: a quad can at worst flatten, never fold, and its two triangles never
  // overlap. The outline is
  // then a quarter cell outside on average: part of the heightfield's bias (docs/strategies.md).
  const int nw = grid.width() + 1, nh = grid.height() + 1;
  std::vector<std::int64_t> top(static_cast<std::size_t>(nw) * nh, -1);
  Mesh& mesh = result.mesh;
  const auto node = [&](int a, int b) -> std::uint32_t {
    std::int64_t& id = top[static_cast<std::size_t>(b) * nw + a];
    if (id >= 0) return static_cast<std::uint32_t>(id);
    double sum = 0, di = 0, dj = 0;
    int count = 0;
    for (int cj = b - 1; cj <= b; ++cj) {
      for (int ci = a - 1; ci <= a; ++ci) {
        if (!grid.occupied(ci, cj)) continue;
        sum += grid.at(ci, cj);
        di += ci - a + 0.5;
        dj += cj - b + 0.5;
        ++count;
      }
    }
    double x = a, y = b;
    if (count < 4) {
      constexpr double kInward = 0.25;  // cells; see above
      x += kInward * ((di > 0) - (di < 0));
      y += kInward * ((dj > 0) - (dj < 0));
    }
    const Vec3 base = n * input.table_offset_m + u * (u0 + x * cell) + v * (v0 + y * cell);
    id = static_cast<std::int64_t>(mesh.vertices.size());
    mesh.vertices.push_back(base + up * (sum / count));  // top, then its foot on the table
    mesh.vertices.push_back(base);
    return static_cast<std::uint32_t>(id);
  };
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      if (!grid.occupied(i, j)) continue;
      // Corners counter-clockwise seen from above; each top index t has its foot at t + 1.
      const std::uint32_t c[4] = {node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)};
      mesh.faces.push_back({c[0], c[1], c[2]});
      mesh.faces.push_back({c[0], c[2], c[3]});
      mesh.faces.push_back({c[0] + 1, c[2] + 1, c[1] + 1});
      mesh.faces.push_back({c[0] + 1, c[3] + 1, c[2] + 1});
      const bool open[4] = {!grid.occupied(i, j - 1), !grid.occupied(i + 1, j),
                            !grid.occupied(i, j + 1), !grid.occupied(i - 1, j)};
      for (int e = 0; e < 4; ++e) {
        if (!open[e]) continue;
        const std::uint32_t a = c[e], b = c[(e + 1) % 4];  // boundary edge a -> b, outward wall
        mesh.faces.push_back({a, a + 1, b + 1});
        mesh.faces.push_back({a, b + 1, b});
      }
    }
  }
  return result;
}

}  // namespace

SurfaceMethod surface_method_from_name(const std::string& name) {
  for (int k = 0; k < 6; ++k) {
    if (name == kMethodNames[k]) return static_cast<SurfaceMethod>(k);
  }
  throw Error("unknown surface method '" + name +
              "' (expected hull, alpha, wrap, poisson, afront or heightfield)");
}

const char* surface_method_name(SurfaceMethod method) {
  return kMethodNames[static_cast<int>(method)];
}

double median_spacing_m(const std::vector<Vec3>& points) {
  if (points.size() < 2) return 0.0;
  // Exact nearest neighbours through the grid search, without building a tree.
  NeighborLists lists = knn_lists(points, 1);
  std::vector<double>& nearest = lists.squared_distances_m2;
  auto middle = nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2);
  std::nth_element(nearest.begin(), middle, nearest.end());
  return std::sqrt(*middle);
}

SurfaceResult reconstruct_surface(SurfaceMethod method, const FruitPoints& input,
                                  const SurfaceParams& params) {
  const std::size_t n = input.points.size();
  if (input.observed > n) {
    throw Error("surface: " + std::to_string(input.observed) + " observed points of " +
                std::to_string(n));
  }
  const std::size_t observed = input.observed == 0 ? n : input.observed;
  if (n - observed > observed) throw Error("surface: more mirror images than observed points");
  for (const Vec3& p : input.points) {
    if (!finite(p)) throw Error("surface: a point has a non-finite coordinate");
  }
  if (!input.normals.empty() && input.normals.size() != n) {
    throw Error("surface: " + std::to_string(input.normals.size()) + " normals for " +
                std::to_string(n) + " points");
  }
  for (const Vec3& normal : input.normals) {
    if (!finite(normal)) throw Error("surface: a normal has a non-finite coordinate");
  }
  if (!finite(input.viewpoint) || !finite(input.mirror_normal) || !finite(input.table_normal) ||
      !std::isfinite(input.table_offset_m) || !(input.table_normal.norm() > 0)) {
    throw Error("surface: non-finite viewpoint, mirror or table plane");
  }
  const double factors[] = {params.spacing_m,
                            params.alpha_radius_spacings,
                            params.wrap_alpha_spacings,
                            params.wrap_offset_spacings,
                            params.poisson_radius_spacings,
                            params.poisson_distance_spacings,
                            params.poisson_max_vertices_per_point,
                            params.afront_radius_ratio,
                            params.heightfield_cell_spacings,
                            params.hull.thin_cell_m};
  for (double f : factors) {
    if (!(f >= 0) || !std::isfinite(f)) throw Error("surface: a negative or non-finite parameter");
  }
  if (params.wrap_max_doublings < 0 || params.alpha_max_doublings < 0) {
    throw Error("surface: a negative number of doublings");
  }

  SurfaceResult result;
  constexpr std::size_t kMinPoints = 4;  // fewer span no volume
  if (n < kMinPoints) {
    result.failure = std::string(surface_method_name(method)) + ": " + std::to_string(n) +
                     " points, at least 4 needed";
    return result;
  }
  // The hull needs no spacing (its own error names coincident points).
  if (method != SurfaceMethod::kHull) {
    result.spacing_m = params.spacing_m > 0 ? params.spacing_m : median_spacing_m(input.points);
    if (!(result.spacing_m > 0)) {
      result.failure = std::string(surface_method_name(method)) + ": the points coincide";
      return result;
    }
  }
  detail::BackendSurface made;
  switch (method) {
    case SurfaceMethod::kHull:
      try {
        made.mesh = convex_hull(input.points, params.hull).mesh;
      } catch (const Error& e) {
        made.failure = e.what();  // "convex hull ..." already
      }
      break;
    case SurfaceMethod::kAlpha:
      made = detail::alpha_shape_surface(input.points, result.spacing_m, params);
      break;
    case SurfaceMethod::kWrap:
      made = detail::alpha_wrap_surface(input.points, result.spacing_m, params);
      break;
    case SurfaceMethod::kPoisson:
      made = detail::poisson_surface(input, result.spacing_m, params);
      break;
    case SurfaceMethod::kAfront:
      made = detail::advancing_front_surface(input.points, params);
      break;
    case SurfaceMethod::kHeightfield:
      made = heightfield_surface(input, observed, result.spacing_m, params);
      break;
  }
  result.scale_m = made.scale_m;
  if (!made.failure.empty()) {
    result.failure = made.failure;
    return result;
  }
  if (made.mesh.faces.empty()) {
    result.failure = std::string(surface_method_name(method)) + ": empty surface";
    return result;
  }
  const MeshTopology topology = analyze_topology(made.mesh);
  result.components = topology.components;
  result.watertight = topology.closed && topology.manifold && topology.oriented;
  result.volume_m3 = signed_volume_m3(made.mesh);
  result.mesh = std::move(made.mesh);
  if (!result.watertight) {
    result.failure = std::string(surface_method_name(method)) + ": the mesh has " +
                     std::to_string(topology.boundary_edges) + " boundary, " +
                     std::to_string(topology.non_manifold_edges) + " non-manifold and " +
                     std::to_string(topology.misoriented_edges) + " misoriented edges";
  } else if (!(result.volume_m3 > 0)) {
    result.failure = std::string(surface_method_name(method)) + ": the mesh bounds no volume";
  } else {
    result.ok = true;
  }
  return result;
}

}  // namespace fruitmesh
