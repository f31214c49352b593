#include "pick_order.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fruitmesh {
namespace detail {

void assign_pick_order(std::vector<DetectedObject>& objects, double tie_m) {
  std::stable_sort(objects.begin(), objects.end(),
                   [](const auto& a, const auto& b) { return a.height_m > b.height_m; });
  // Layers: runs whose heights stay within tie_m of the run's highest member.
  std::vector<DetectedObject> ordered;
  for (std::size_t begin = 0; begin < objects.size();) {
    std::size_t end = begin + 1;
    while (end < objects.size() && objects[begin].height_m - objects[end].height_m <= tie_m) {
      ++end;
    }
    std::stable_sort(
        objects.begin() + static_cast<std::ptrdiff_t>(begin),
        objects.begin() + static_cast<std::ptrdiff_t>(end),
        [](const auto& a, const auto& b) { return a.visible_fraction > b.visible_fraction; });
    begin = end;
  }
  for (std::size_t i = 0; i < objects.size(); ++i) objects[i].pick_order = static_cast<int>(i) + 1;
}

}  // namespace detail

Vec3 euler_xyz_deg(const Mat3& R) {
  const double to_deg = 180.0 / std::numbers::pi;
  const double psi = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double beta = 0.0, omega = 0.0;
  if (std::fabs(R(2, 0)) < 1.0 - 1e-12) {
    beta = std::atan2(R(2, 1), R(2, 2));
    omega = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: only beta - omega (or + omega) is defined; put it all in omega
    omega = std::atan2(-R(0, 1), R(1, 1));
  }
  const auto wrap = [&](double a) { return a * to_deg <= -180.0 ? 180.0 : a * to_deg; };
  return Vec3(wrap(beta), psi * to_deg, wrap(omega));
}

}  // namespace fruitmesh
