#include "fruitmesh/complete/revolution.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "fruitmesh/core/distance_transform.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/normals.hpp"
#include "resting_cloud.hpp"

namespace fruitmesh {
namespace {

/// Regula falsi (Illinois) steps on the contact equation in log k: each brings the bracket's
/// sides together superlinearly; 12 leave the contact gap far below a micrometre.
constexpr int kAspectSteps = 12;
/// The contact equation is solved when the lowest section is this close to the table: a
/// micrometre, three orders below the sensor noise.
constexpr double kContactToleranceM = 1e-6;
/// The aspect bracket grows from the last solution by this factor a step: neighbouring axes of
/// the search have aspects within a few percent of each other.
constexpr double kBracketFactor = 1.1;
/// Silhouette grid cells: about the pixel spacing of a depth camera at the rig's heights.
constexpr double kSilhouetteCellM = 1e-3;
/// The grid reaches this far beyond the observed points; farther counts as this far out.
constexpr double kSilhouetteMarginM = 0.03;
/// Points round each section tested against the silhouette.
constexpr int kSilhouetteAngles = 16;

/// An axis whose horizontal part is below this (cosine of its pitch: 84 degrees) stands: it has
/// no yaw to start the search from.
constexpr double kLeastHorizontal = 0.1;
/// Neighbours of the normals estimated when the cloud brings none (core's default plane fit).
constexpr std::size_t kNormalNeighbours = 12;

/// The axis search stops when the simplex has shrunk to this fraction of its first steps: a few
/// micrometres in position and 1e-4 to 3e-4 rad in angle for a 2 cm fruit, far below what noise
/// resolves.
constexpr double kSimplexSizeSteps = 1e-3;

/// Mesh rings per interval between profile samples: the rings follow the interpolated r^2
/// closely enough that the mesh's volume is the profile's to well under a tenth of a percent.
constexpr int kSubRings = 4;

/// A bin's second line fit leaves out points farther off the first than this many median
/// absolute residuals: about 2 sigma for Gaussian scatter, so the refit drops the few percent
/// of noisiest points with the gross outliers (flying pixels, a fattened rim), which at the
/// median's robustness costs the fit little.
constexpr double kOutlierMedians = 3.0;

/// The four axis parameters (eq. R1): yaw psi and pitch beta of the direction, and the axis's
/// offsets u (horizontal, across it) and w (height, z) from the frame's origin.
using AxisParameters = std::array<double, 4>;

/// An axis and the two unit directions across it: `across_h` horizontal, `across_v` in the
/// vertical plane through the axis, pointing down toward the table (+z).
struct Axis {
  Vec3 point, direction, across_h, across_v;
};

Axis make_axis(const AxisParameters& x) {
  const double psi = x[0], beta = x[1];
  Axis axis;
  axis.direction =
      Vec3(std::sin(psi) * std::cos(beta), std::cos(psi) * std::cos(beta), std::sin(beta));
  axis.across_h = Vec3(std::cos(psi), -std::sin(psi), 0.0);  // horizontal, across the axis
  axis.across_v = axis.direction.cross(axis.across_h);
  if (axis.across_v.z() < 0) axis.across_v = -axis.across_v;
  axis.point = x[2] * axis.across_h + Vec3(0.0, 0.0, x[3]);
  return axis;
}

/// The profile of one axis and aspect: per bin its centre, point count and median rho.
struct Profile {
  double aspect = 1;
  std::vector<double> centre_m, radius_m;
  std::vector<std::size_t> count;
  double residual_m = 0;
  bool contact = true;
};

/// Everything the objective needs for one axis: the sample points' coordinates along and across
/// it, grouped by bin (eq. R2).
class AxisCoordinates {
 public:
  AxisCoordinates(const std::vector<Vec3>& points, int bins)
      : points_(points),
        bins_(bins),
        start_(static_cast<std::size_t>(bins) + 1),
        fill_(static_cast<std::size_t>(bins)),
        bin_(points.size()),
        t_raw_(points.size()),
        t_(points.size()),
        h2_(points.size()),
        v2_(points.size()),
        rho2_(points.size()),
        scratch_(points.size()),
        centre_(static_cast<std::size_t>(bins)) {}

  /// Every point's t, h^2 and v^2 for this axis, grouped by bin.
  void set_axis(const Axis& axis) {
    const std::size_t n = points_.size();
    for (std::size_t i = 0; i < n; ++i) t_raw_[i] = (points_[i] - axis.point).dot(axis.direction);
    const auto [lo, hi] = std::minmax_element(t_raw_.begin(), t_raw_.end());
    t_lo_ = *lo;
    t_hi_ = *hi;
    // All points at one t (a flat cloud seen along the axis) have no profile along it.
    degenerate_ = !(t_hi_ > t_lo_);
    const double width = degenerate_ ? 1.0 : (t_hi_ - t_lo_) / bins_;
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      bin_[i] = std::clamp(static_cast<int>((t_raw_[i] - t_lo_) / width), 0, bins_ - 1);
      ++start_[static_cast<std::size_t>(bin_[i]) + 1];
    }
    for (int b = 0; b < bins_; ++b) start_[b + 1] += start_[b];
    std::copy(start_.begin(), start_.end() - 1, fill_.begin());
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 q = points_[i] - axis.point;
      const std::size_t at = fill_[static_cast<std::size_t>(bin_[i])]++;
      t_[at] = t_raw_[i];
      const double h = q.dot(axis.across_h), v = q.dot(axis.across_v);
      h2_[at] = h * h;
      v2_[at] = v * v;
    }
    for (int b = 0; b < bins_; ++b) centre_[b] = t_lo_ + (b + 0.5) * width;
  }

  bool degenerate() const { return degenerate_; }
  double t_lo() const { return t_lo_; }
  double t_hi() const { return t_hi_; }

  /// The profile for aspect k (eq. R3): in every bin, the straight line rho^2 = r^2 + s (t -
  /// t_c) fitted by least squares (r^2, not r: near a rounded end r^2 is the one that is
  /// straight), refitted once without the points more than three times the median residual off
  /// it (flying pixels, a fattened rim), and evaluated at the bin's centre t_c. Empty bins get
  /// radius 0, count 0. The residual is the mean distance |rho - sqrt(line)|, in metres.
  Profile profile(double k) {
    Profile p;
    p.aspect = k;
    p.centre_m = centre_;
    const double inv_k2 = 1.0 / (k * k);
    for (std::size_t i = 0; i < rho2_.size(); ++i) rho2_[i] = h2_[i] + v2_[i] * inv_k2;
    double residual = 0;
    for (int b = 0; b < bins_; ++b) {
      const std::size_t first = start_[b], last = start_[b + 1];
      p.count.push_back(last - first);
      if (last == first) {
        p.radius_m.push_back(0.0);
        continue;
      }
      const double tc = centre_[b];
      Line line = fit_line(first, last, tc, std::numeric_limits<double>::infinity());
      const std::size_t n = last - first;
      for (std::size_t i = first; i < last; ++i) {
        scratch_[i - first] = std::abs(line.off(rho2_[i], t_[i] - tc));
      }
      std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(n / 2),
                       scratch_.begin() + static_cast<std::ptrdiff_t>(n));
      line = fit_line(first, last, tc, kOutlierMedians * scratch_[n / 2]);
      p.radius_m.push_back(std::sqrt(std::max(0.0, line.r2)));
      for (std::size_t i = first; i < last; ++i) {
        const double fitted = std::max(0.0, line.r2 + line.slope * (t_[i] - tc));
        residual += std::abs(std::sqrt(rho2_[i]) - std::sqrt(fitted));
      }
    }
    p.residual_m = residual / static_cast<double>(rho2_.size());
    return p;
  }

 private:
  struct Line {
    double r2 = 0, slope = 0;
    double off(double rho2, double dt) const { return rho2 - r2 - slope * dt; }
  };

  /// Least-squares rho^2 = r2 + slope (t - tc) over [first, last), without the points farther
  /// than `keep` from the previous line (the first fit keeps all: keep = infinity).
  Line fit_line(std::size_t first, std::size_t last, double tc, double keep) const {
    double n = 0, st = 0, sr = 0, stt = 0, str = 0;
    for (std::size_t i = first; i < last; ++i) {
      const double dt = t_[i] - tc;
      if (std::isfinite(keep) && std::abs(previous_.off(rho2_[i], dt)) > keep) continue;
      n += 1;
      st += dt;
      sr += rho2_[i];
      stt += dt * dt;
      str += dt * rho2_[i];
    }
    Line line;
    const double det = n * stt - st * st;
    if (n >= 2 && det > 1e-12 * n * stt) {
      line.slope = (n * str - st * sr) / det;
      line.r2 = (sr - line.slope * st) / n;
    } else if (n > 0) {
      line.r2 = sr / n;
    }
    previous_ = line;
    return line;
  }

  const std::vector<Vec3>& points_;
  int bins_;
  std::vector<std::size_t> start_, fill_;
  std::vector<int> bin_;
  std::vector<double> t_raw_, t_, h2_, v2_, rho2_, scratch_, centre_;
  mutable Line previous_;
  double t_lo_ = 0, t_hi_ = 0;
  bool degenerate_ = false;
};

/// How far the lowest section reaches below the table (> 0) or stops short of it (< 0): a
/// section's lowest point is its centre's z plus k r times the vertical direction's z (eq. R4).
double contact_gap(const Axis& axis, const Profile& p, double z_plane_m) {
  double lowest = -std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < p.radius_m.size(); ++b) {
    if (p.count[b] == 0) continue;
    const double centre_z = axis.point.z() + p.centre_m[b] * axis.direction.z();
    lowest = std::max(lowest, centre_z + p.aspect * p.radius_m[b] * axis.across_v.z());
  }
  return lowest - z_plane_m;
}

/// The aspect that makes the body touch the table. k r(k) = sqrt(k^2 h^2 + v^2) summed by the
/// fits grows with k, so the gap does too: from `guess`, steps of kBracketFactor find a bracket,
/// then the Illinois method its root in log k. Outside [min_aspect, max_aspect], the nearest
/// end with contact = false.
Profile touching_profile(AxisCoordinates& coordinates, const Axis& axis, double z_plane_m,
                         const RevolutionParams& params, double guess) {
  if (coordinates.degenerate()) {
    Profile none;
    none.contact = false;
    return none;
  }
  const double log_min = std::log(params.min_aspect), log_max = std::log(params.max_aspect);
  double x0 = std::clamp(std::log(guess), log_min, log_max);
  Profile p0 = coordinates.profile(std::exp(x0));
  double g0 = contact_gap(axis, p0, z_plane_m);
  if (std::abs(g0) < kContactToleranceM) return p0;
  // Walk toward the root until the gap changes sign or the bracket's end is reached.
  const double step = std::log(kBracketFactor) * (g0 > 0 ? -1.0 : 1.0);
  double x1 = x0;
  Profile p1 = p0;
  double g1 = g0;
  while ((g1 > 0) == (g0 > 0)) {
    x0 = x1;
    p0 = std::move(p1);
    g0 = g1;
    if ((step < 0 && x0 <= log_min) || (step > 0 && x0 >= log_max)) {
      p0.contact = false;
      return p0;
    }
    x1 = std::clamp(x0 + step, log_min, log_max);
    p1 = coordinates.profile(std::exp(x1));
    g1 = contact_gap(axis, p1, z_plane_m);
    if (std::abs(g1) < kContactToleranceM) return p1;
  }
  int side = 0;  // which end stayed last: Illinois halves the other end's gap
  for (int i = 0; i < kAspectSteps; ++i) {
    const double x = (x0 * g1 - x1 * g0) / (g1 - g0);
    Profile p = coordinates.profile(std::exp(x));
    const double g = contact_gap(axis, p, z_plane_m);
    if (std::abs(g) < kContactToleranceM) return p;
    if ((g > 0) == (g0 > 0)) {
      x0 = x;
      g0 = g;
      p0 = std::move(p);
      if (side == 0) g1 *= 0.5;
      side = 0;
    } else {
      x1 = x;
      g1 = g;
      p1 = std::move(p);
      if (side == 1) g0 *= 0.5;
      side = 1;
    }
  }
  return std::abs(g0) < std::abs(g1) ? p0 : p1;
}

/// The silhouette the camera saw (eq. R8): the observed points projected along the viewing
/// direction onto a grid of kSilhouetteCellM cells, grown by one cell to close the gaps between
/// samples, and every cell's distance to the nearest occupied one. A solid that reaches beyond
/// it puts matter where the camera saw the table through.
class Silhouette {
 public:
  Silhouette(const std::vector<Vec3>& points, const Vec3& view_direction) {
    const Vec3 d = view_direction.normalized();
    e1_ = (std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(d).normalized();
    e2_ = d.cross(e1_);
    double lo1 = std::numeric_limits<double>::infinity(), lo2 = lo1, hi1 = -lo1, hi2 = -lo1;
    for (const Vec3& p : points) {
      lo1 = std::min(lo1, p.dot(e1_));
      hi1 = std::max(hi1, p.dot(e1_));
      lo2 = std::min(lo2, p.dot(e2_));
      hi2 = std::max(hi2, p.dot(e2_));
    }
    origin1_ = lo1 - kSilhouetteMarginM;
    origin2_ = lo2 - kSilhouetteMarginM;
    n1_ = static_cast<int>((hi1 - lo1 + 2 * kSilhouetteMarginM) / kSilhouetteCellM) + 1;
    n2_ = static_cast<int>((hi2 - lo2 + 2 * kSilhouetteMarginM) / kSilhouetteCellM) + 1;
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(n1_) * n2_, 0);
    for (const Vec3& p : points) {
      const int i = cell(p.dot(e1_), origin1_), j = cell(p.dot(e2_), origin2_);
      for (int a = std::max(0, i - 1); a <= std::min(n1_ - 1, i + 1); ++a) {
        for (int b = std::max(0, j - 1); b <= std::min(n2_ - 1, j + 1); ++b) {
          seen[static_cast<std::size_t>(b) * n1_ + a] = 1;
        }
      }
    }
    distance_ = chamfer_distance(seen, n1_, n2_);
  }

  /// How far outside the silhouette the point p projects, metres (0 inside).
  double outside_m(const Vec3& p) const {
    const int i = cell(p.dot(e1_), origin1_), j = cell(p.dot(e2_), origin2_);
    if (i < 0 || j < 0 || i >= n1_ || j >= n2_) return kSilhouetteMarginM;
    return distance_[static_cast<std::size_t>(j) * n1_ + i] * kSilhouetteCellM;
  }

 private:
  static int cell(double x, double origin) {
    return static_cast<int>(std::floor((x - origin) / kSilhouetteCellM));
  }
  Vec3 e1_, e2_;
  double origin1_ = 0, origin2_ = 0;
  int n1_ = 0, n2_ = 0;
  std::vector<double> distance_;
};

/// The mean distance outside the silhouette of kSilhouetteAngles points round every section.
double silhouette_misfit(const Silhouette& silhouette, const Axis& axis, const Profile& p) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t b = 0; b < p.radius_m.size(); ++b) {
    if (p.count[b] == 0) continue;
    const Vec3 centre = axis.point + p.centre_m[b] * axis.direction;
    for (int j = 0; j < kSilhouetteAngles; ++j) {
      const double theta = 2.0 * std::numbers::pi * j / kSilhouetteAngles;
      sum += silhouette.outside_m(centre +
                                  p.radius_m[b] * (std::cos(theta) * axis.across_h +
                                                   p.aspect * std::sin(theta) * axis.across_v));
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

/// Nelder-Mead simplex minimisation (Lagarias et al. 1998's standard coefficients): no
/// derivatives, as the median profile makes the objective piecewise smooth.
AxisParameters nelder_mead(const std::function<double(const AxisParameters&)>& f,
                           const AxisParameters& start, const AxisParameters& steps,
                           int max_evaluations, int& evaluations) {
  constexpr int n = 4;
  std::array<AxisParameters, n + 1> x;
  std::array<double, n + 1> fx;
  x[0] = start;
  for (int i = 0; i < n; ++i) {
    x[i + 1] = start;
    x[i + 1][i] += steps[i];
  }
  for (int i = 0; i <= n; ++i) fx[i] = f(x[i]);
  evaluations = n + 1;
  const auto combine = [](const AxisParameters& a, const AxisParameters& b, double t) {
    AxisParameters out;
    for (int i = 0; i < n; ++i) out[i] = a[i] + t * (b[i] - a[i]);
    return out;
  };
  while (evaluations < max_evaluations) {
    std::array<int, n + 1> order{0, 1, 2, 3, 4};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return fx[a] < fx[b]; });
    const int best = order[0], worst = order[n], second = order[n - 1];
    double size = 0;  // the simplex's largest offset from its best vertex, in step units
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j < n; ++j) size = std::max(size, std::abs(x[i][j] - x[best][j]) / steps[j]);
    }
    if (size < kSimplexSizeSteps) break;
    AxisParameters centroid{};
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) centroid[j] += x[order[i]][j] / n;
    }
    const AxisParameters reflected = combine(centroid, x[worst], -1.0);
    const double f_reflected = f(reflected);
    ++evaluations;
    if (f_reflected < fx[best]) {
      const AxisParameters expanded = combine(centroid, x[worst], -2.0);
      const double f_expanded = f(expanded);
      ++evaluations;
      if (f_expanded < f_reflected) {
        x[worst] = expanded;
        fx[worst] = f_expanded;
      } else {
        x[worst] = reflected;
        fx[worst] = f_reflected;
      }
      continue;
    }
    if (f_reflected < fx[second]) {
      x[worst] = reflected;
      fx[worst] = f_reflected;
      continue;
    }
    const bool outside = f_reflected < fx[worst];
    const AxisParameters contracted = combine(centroid, x[worst], outside ? -0.5 : 0.5);
    const double f_contracted = f(contracted);
    ++evaluations;
    if (f_contracted < std::min(f_reflected, fx[worst])) {
      x[worst] = contracted;
      fx[worst] = f_contracted;
      continue;
    }
    for (int i = 1; i <= n; ++i) {  // shrink toward the best
      const int k = order[i];
      x[k] = combine(x[best], x[k], 0.5);
      fx[k] = f(x[k]);
      ++evaluations;
    }
  }
  return x[static_cast<std::size_t>(std::min_element(fx.begin(), fx.end()) - fx.begin())];
}

/// The profile's samples: the pole at each end (radius 0) and every occupied bin's centre.
void profile_samples(const Profile& p, double t_lo, double t_hi, std::vector<double>& t,
                     std::vector<double>& r) {
  t = {t_lo};
  r = {0.0};
  for (std::size_t b = 0; b < p.radius_m.size(); ++b) {
    if (p.count[b] == 0 || !(p.radius_m[b] > 0)) continue;
    t.push_back(p.centre_m[b]);
    r.push_back(p.radius_m[b]);
  }
  t.push_back(t_hi);
  r.push_back(0.0);
}

/// r^2 between the samples by cubic Hermite interpolation with finite-difference tangents
/// (eq. R6): a rounded end, where r^2 grows linearly from the pole, is a smooth cap rather than
/// a cone, and a sphere's r^2 = R^2 - t^2 is followed to a few parts in a thousand; never
/// below 0.
double radius_squared_at(const std::vector<double>& t, const std::vector<double>& r, std::size_t i,
                         double w) {
  const std::size_t n = t.size();
  const auto r2 = [&](std::size_t k) { return r[k] * r[k]; };
  const auto tangent = [&](std::size_t k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? k : k + 1;
    return (r2(b) - r2(a)) / (t[b] - t[a]);
  };
  const double h = t[i + 1] - t[i];
  const double w2 = w * w, w3 = w2 * w;
  const double value = (2 * w3 - 3 * w2 + 1) * r2(i) + (w3 - 2 * w2 + w) * h * tangent(i) +
                       (-2 * w3 + 3 * w2) * r2(i + 1) + (w3 - w2) * h * tangent(i + 1);
  return std::max(0.0, value);
}

/// The closed mesh of the fitted solid: a pole on the axis at each end and elliptic rings of
/// `segments` vertices between, `kSubRings` per interval of the samples, on the interpolated
/// r^2 (radius_squared_at).
Mesh revolution_mesh(const Axis& axis, const Profile& p, double t_lo, double t_hi, int segments) {
  std::vector<double> ts, rs;
  profile_samples(p, t_lo, t_hi, ts, rs);
  if (ts.size() < 3) throw Error("revolution: no section of the profile has a radius");
  Mesh mesh;
  mesh.vertices.push_back(axis.point + t_lo * axis.direction);
  std::uint32_t rings = 0;
  for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
    for (int sub = (i == 0 ? 1 : 0); sub < kSubRings; ++sub) {
      const double w = static_cast<double>(sub) / kSubRings;
      const double t = ts[i] + w * (ts[i + 1] - ts[i]);
      const double r = std::sqrt(radius_squared_at(ts, rs, i, w));
      const Vec3 centre = axis.point + t * axis.direction;
      for (int j = 0; j < segments; ++j) {
        const double theta = 2.0 * std::numbers::pi * j / segments;
        mesh.vertices.push_back(centre + r * (std::cos(theta) * axis.across_h +
                                              p.aspect * std::sin(theta) * axis.across_v));
      }
      ++rings;
    }
  }
  mesh.vertices.push_back(axis.point + t_hi * axis.direction);
  const auto s = static_cast<std::uint32_t>(segments);
  const auto top = static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  const auto ring = [s](std::uint32_t r, std::uint32_t j) { return 1 + r * s + j % s; };
  for (std::uint32_t j = 0; j < s; ++j) {
    mesh.faces.push_back({0, ring(0, j + 1), ring(0, j)});
    for (std::uint32_t r = 0; r + 1 < rings; ++r) {
      mesh.faces.push_back({ring(r, j), ring(r, j + 1), ring(r + 1, j + 1)});
      mesh.faces.push_back({ring(r, j), ring(r + 1, j + 1), ring(r + 1, j)});
    }
    mesh.faces.push_back({top, ring(rings - 1, j), ring(rings - 1, j + 1)});
  }
  // The frame's handedness decides which way the rings turn: orient outward by the volume.
  if (signed_volume_m3(mesh) < 0) {
    for (Triangle& f : mesh.faces) std::swap(f[1], f[2]);
  }
  return mesh;
}

/// The axis of the line complex the normal lines belong to (Pottmann and Randrup 1998, eq. R7):
/// every normal line of a surface of revolution meets its axis, so with w_i = (p_i x n_i, n_i)
/// the axis's Pluecker coordinates (a, a_bar) minimise sum (w_i . (a, a_bar))^2 with |a| = 1.
/// For fixed a the best a_bar is -C^-1 B^T a (C = sum n n^T, B = sum (p x n) n^T), which leaves
/// the smallest eigenvector of the Schur complement A - B C^-1 B^T as a. The axis passes
/// through a x a_bar. Returned as the search's parameters; empty when the normals do not span
/// space or the axis is vertical (no yaw).
std::optional<AxisParameters> axis_from_normals(const std::vector<Vec3>& points,
                                                const std::vector<Vec3>& normals) {
  Mat3 A = Mat3::Zero(), B = Mat3::Zero(), C = Mat3::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 m = points[i].cross(normals[i]);
    A += m * m.transpose();
    B += m * normals[i].transpose();
    C += normals[i] * normals[i].transpose();
  }
  const Eigen::LDLT<Mat3> c_solver(C);
  if (c_solver.info() != Eigen::Success || !(c_solver.vectorD().minCoeff() > 1e-9 * C.trace())) {
    return std::nullopt;
  }
  const Mat3 schur = A - B * c_solver.solve(B.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(schur);
  Vec3 a = eigen.eigenvectors().col(0);
  if (a.y() < 0) a = -a;
  const Vec3 a_bar = -c_solver.solve(B.transpose() * a);
  const Vec3 on_axis = a.cross(a_bar);
  const double horizontal = std::hypot(a.x(), a.y());
  if (!(horizontal > kLeastHorizontal) || !on_axis.allFinite()) return std::nullopt;
  // The axis meets the plane spanned by across_h and z where its component along the
  // horizontal projection m of a vanishes.
  AxisParameters x{std::atan2(a.x(), a.y()), std::asin(std::clamp(a.z(), -1.0, 1.0)), 0.0, 0.0};
  const Axis axis = make_axis(x);
  const Vec3 m(a.x() / horizontal, a.y() / horizontal, 0.0);
  const Vec3 meet = on_axis - (on_axis.dot(m) / a.dot(m)) * a;
  x[2] = meet.dot(axis.across_h);
  x[3] = meet.z();
  return x;
}

/// Error for invalid parameters or a cloud check_resting_cloud refuses; returns the fruit's
/// top (smallest z).
double check_input(const PointCloud& cloud, double z_plane_m, const RevolutionParams& params) {
  if (params.bins < 3 || params.segments < 3 || params.max_fit_points < 3u * params.bins ||
      params.max_evaluations < 5 || !(params.min_aspect > 0) ||
      !(params.min_aspect < params.max_aspect) || !std::isfinite(params.max_aspect)) {
    throw Error(
        "revolution: parameters need bins >= 3, segments >= 3, 3 fit points a bin, "
        "5 evaluations and 0 < min aspect < max aspect");
  }
  return detail::check_resting_cloud(cloud, z_plane_m, 3u * static_cast<std::size_t>(params.bins),
                                     "revolution");
}

}  // namespace

RevolutionFit fit_revolution(const PointCloud& fruit_cloud, double z_plane_m,
                             const Vec3& view_direction, const RevolutionParams& params) {
  const double z_top = check_input(fruit_cloud, z_plane_m, params);
  if (!view_direction.allFinite() || !(view_direction.norm() > 0)) {
    throw Error("revolution: the viewing direction must be a finite non-zero vector");
  }
  const std::size_t stride =
      (fruit_cloud.size() + params.max_fit_points - 1) / params.max_fit_points;
  std::vector<Vec3> sample;
  for (std::size_t i = 0; i < fruit_cloud.size(); i += stride)
    sample.push_back(fruit_cloud.points[i]);

  AxisCoordinates coordinates(sample, params.bins);
  const Silhouette silhouette(fruit_cloud.points, view_direction);
  // The last solution is the next solve's first guess: the solve reaches the same root from
  // any guess to within kContactToleranceM, so the order of evaluations matters no further.
  double aspect = 1.0;
  RevolutionFit fit;
  const auto objective = [&](const AxisParameters& x) {
    const Axis axis = make_axis(x);
    coordinates.set_axis(axis);
    const Profile p = touching_profile(coordinates, axis, z_plane_m, params, aspect);
    ++fit.evaluations;
    // An axis whose solid cannot touch the table within the aspect bracket is no resting fruit.
    if (!p.contact) return std::numeric_limits<double>::infinity();
    aspect = p.aspect;
    return p.residual_m + silhouette_misfit(silhouette, axis, p);
  };
  // Two starts for the simplex (eq. R5): the axis the normals meet (eq. R7), and a level axis
  // along the frame's y at mid-height under the centroid, the principal axis of a lying fruit.
  std::vector<Vec3> normals = fruit_cloud.normals;
  if (normals.empty())
    normals = estimate_normals(KdTree(fruit_cloud.points), {.k = kNormalNeighbours});
  std::vector<Vec3> sample_normals;
  for (std::size_t i = 0; i < fruit_cloud.size(); i += stride) sample_normals.push_back(normals[i]);
  std::vector<AxisParameters> starts{{0.0, 0.0, 0.0, 0.5 * (z_top + z_plane_m)}};
  if (const auto from_normals = axis_from_normals(sample, sample_normals)) {
    starts.push_back(*from_normals);
  }
  const double height = z_plane_m - z_top;
  const AxisParameters steps{0.3, 0.1, 0.2 * height, 0.2 * height};
  AxisParameters best = starts.front();
  double best_f = std::numeric_limits<double>::infinity();
  for (const AxisParameters& start : starts) {
    aspect = 1.0;
    int evaluations = 0;
    const AxisParameters x =
        nelder_mead(objective, start, steps, params.max_evaluations, evaluations);
    aspect = 1.0;
    const double f = objective(x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }

  // The final profile from every point, not just the sample.
  const Axis axis = make_axis(best);
  AxisCoordinates all(fruit_cloud.points, params.bins);
  all.set_axis(axis);
  if (all.degenerate()) throw Error("revolution: the points have no extent along any axis tried");
  const Profile profile = touching_profile(all, axis, z_plane_m, params, aspect);
  fit.mesh = revolution_mesh(axis, profile, all.t_lo(), all.t_hi(), params.segments);
  fit.volume_m3 = signed_volume_m3(fit.mesh);
  fit.axis_point = axis.point;
  fit.axis_direction = axis.direction;
  fit.aspect = profile.aspect;
  fit.residual_m = profile.residual_m;
  fit.contact = profile.contact;
  profile_samples(profile, all.t_lo(), all.t_hi(), fit.t_m, fit.radius_m);
  return fit;
}

}  // namespace fruitmesh
