#include "fruitmesh/report/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/png.hpp"
#include "fruitmesh/report/svg.hpp"

namespace fruitmesh::report {
namespace {

// Grey levels: the background, and the shade range of front and back faces. Back faces stay
// below the darkest front face so an open mesh reads as open.
constexpr double kBackground = 255;
constexpr double kFrontDark = 70, kFrontLight = 235;
constexpr double kBackDark = 25, kBackLight = 60;
// The picture's margin, a share of its side, so the silhouette does not touch the border.
constexpr double kMargin = 0.06;

struct Projected {
  double x, y, z;  // pixels right, pixels down, depth away from the eye (metres)
};

std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t word = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      word = (word << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      out += k <= n ? kDigits[(word >> (18 - 6 * k)) & 63u] : '=';
    }
  }
  return out;
}

}  // namespace

std::string render_mesh_png(const Mesh& mesh, const RenderParams& params) {
  if (mesh.empty()) throw Error("render: the mesh has no face");
  if (params.size_px < 8 || params.size_px > 4096) throw Error("render: size_px outside 8..4096");
  const double tilt = params.tilt_deg * std::numbers::pi / 180;
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(tilt), -std::sin(tilt), 0, std::sin(tilt), std::cos(tilt);

  std::vector<Vec3> turned(mesh.vertices.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) throw Error("render: a vertex is not finite");
    turned[i] = R * mesh.vertices[i];
    lo = lo.cwiseMin(turned[i]);
    hi = hi.cwiseMax(turned[i]);
  }
  // One scale for x and y keeps the fruit's proportions; the larger extent fills the picture.
  const double side = params.size_px;
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-12});
  const double scale = side * (1 - 2 * kMargin) / extent;
  const Vec3 centre = (lo + hi) / 2;
  std::vector<Projected> p(turned.size());
  for (std::size_t i = 0; i < turned.size(); ++i) {
    p[i] = {side / 2 + scale * (turned[i].x() - centre.x()),
            side / 2 + scale * (turned[i].y() - centre.y()), turned[i].z()};
  }

  const int n = params.size_px;
  std::vector<double> depth(static_cast<std::size_t>(n) * n,
                            std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> grey(depth.size(), static_cast<std::uint8_t>(kBackground));
  for (const Triangle& f : mesh.faces) {
    const Vec3 normal =
        (turned[f[1]] - turned[f[0]]).cross(turned[f[2]] - turned[f[0]]).normalized();
    if (!normal.allFinite()) continue;  // a degenerate face covers no pixel
    // The eye looks along +z: a face whose outward normal points to -z faces it.
    const double facing = -normal.z();
    const double shade = facing >= 0 ? kFrontDark + (kFrontLight - kFrontDark) * facing
                                     : kBackDark + (kBackLight - kBackDark) * -facing;
    const Projected &a = p[f[0]], &b = p[f[1]], &c = p[f[2]];
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        // Barycentric weights at the pixel's centre; inside when all share the area's sign.
        const double px = x + 0.5, py = y + 0.5;
        const double wa = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const double wb = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const double wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * a.z + wb * b.z + wc * c.z;
        const std::size_t at = static_cast<std::size_t>(y) * n + x;
        if (z < depth[at]) {
          depth[at] = z;
          grey[at] = static_cast<std::uint8_t>(std::lround(shade));
        }
      }
    }
  }
  PngImage image;
  image.width = image.height = n;
  image.channels = 1;
  image.bit_depth = 8;
  image.bytes = std::move(grey);
  return encode_png(image, {9, false});
}

std::string png_svg(const std::string& png, int size_px, const std::string& title) {
  const std::string s = std::to_string(size_px);
  return "<svg class=\"render\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + s +
         "\" height=\"" + s + "\" viewBox=\"0 0 " + s + " " + s + "\" role=\"img\"><title>" +
         escape(title) + "</title><image width=\"" + s + "\" height=\"" + s +
         "\" href=\"data:image/png;base64," + base64(png) + "\"/></svg>";
}

}  // namespace fruitmesh::report
