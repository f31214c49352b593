#include "fruitmesh/rig/all_sides.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/rig/scene.hpp"
#include "random.hpp"

namespace fruitmesh::rig {

PointCloud sample_all_sides(const Mesh& mesh, std::size_t count, double sigma_m,
                            std::uint64_t seed) {
  if (count == 0) throw Error("all sides: no points asked for");
  if (!(sigma_m >= 0 && std::isfinite(sigma_m))) throw Error("all sides: sigma must be >= 0");
  // The faces' cumulative areas: a face is drawn by a uniform number's place among them.
  std::vector<double> cumulative;
  cumulative.reserve(mesh.faces.size());
  double total = 0;
  for (const Triangle& f : mesh.faces) {
    const Vec3& a = mesh.vertices[f[0]];
    total += 0.5 * (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a).norm();
    cumulative.push_back(total);
  }
  if (!(total > 0) || !std::isfinite(total)) throw Error("all sides: the mesh has no area");
  detail::Random rng(seed);
  PointCloud cloud;
  cloud.points.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double pick = rng.uniform() * total;
    const std::size_t face = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) -
                                 cumulative.begin()),
        mesh.faces.size() - 1);
    const Triangle& f = mesh.faces[face];
    // Uniform on the triangle: the square root folds the unit square onto it evenly.
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const Vec3 p = (1 - r1) * mesh.vertices[f[0]] + r1 * (1 - r2) * mesh.vertices[f[1]] +
                   r1 * r2 * mesh.vertices[f[2]];
    cloud.points.push_back(p + sigma_m * Vec3(rng.normal(), rng.normal(), rng.normal()));
  }
  return cloud;
}

ScanResult write_all_sides(const std::vector<DatasetFruit>& fruits,
                           const std::filesystem::path& out, const AllSidesParams& params) {
  check_fruits(fruits);
  if (params.points == 0) throw Error("scan: --all-sides needs at least one point");
  if (!(params.sigma_m >= 0 && std::isfinite(params.sigma_m))) {
    throw Error("scan: the all-sides noise must be a sigma >= 0");
  }
  if (!(params.distance_m > 0 && std::isfinite(params.distance_m))) {
    throw Error("scan: the all-sides distance must be positive");
  }
  std::vector<MassProperties> mass;
  for (const DatasetFruit& fruit : fruits) {
    try {
      mass.push_back(mass_properties(fruit.model->mesh));
    } catch (const Error& e) {
      throw Error(fruit.source + ": " + e.what());
    }
  }
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw_file_error(out, "exists and is not a folder");
  }
  for (const char* folder : {"meshes", "clouds"}) std::filesystem::create_directories(out / folder);

  ScanResult result;
  const WriteOptions encoding{Encoding::kBinaryLittleEndian, ScalarType::kFloat32};
  for (std::size_t i = 0; i < fruits.size(); ++i) {
    const DatasetFruit& fruit = fruits[i];
    const std::string mesh_file = "meshes/" + fruit.fruit_id + ".ply";
    write_mesh(out / mesh_file, fruit.model->mesh);
    result.bytes_written += std::filesystem::file_size(out / mesh_file);

    // A uniform random rotation (Shoemake's unit quaternion from three uniforms), so the
    // camera sees each fruit from its own side, then its centroid on the optical axis.
    detail::Random turn(params.seed ^ (0x9e3779b97f4a7c15ULL * (i + 1)));
    const double u1 = turn.uniform(), u2 = 2 * std::numbers::pi * turn.uniform(),
                 u3 = 2 * std::numbers::pi * turn.uniform();
    const Eigen::Quaterniond q(std::sqrt(u1) * std::cos(u3), std::sqrt(1 - u1) * std::sin(u2),
                               std::sqrt(1 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
    const Mat3 R = q.normalized().toRotationMatrix();
    Mat4 T_camera_model = Mat4::Identity();
    T_camera_model.topLeftCorner<3, 3>() = R;
    T_camera_model.topRightCorner<3, 1>() = Vec3(0, 0, params.distance_m) - R * mass[i].centroid;
    PointCloud cloud =
        sample_all_sides(fruit.model->mesh, params.points, params.sigma_m, params.seed + i);
    for (Vec3& p : cloud.points) p = transform_point(T_camera_model, p);

    ScanView view;
    view.file = "clouds/" + fruit.fruit_id + "_all.ply";
    view.volume_cm3 = mass[i].volume_m3 * 1e6;
    view.mass_g = fruit.density_g_cm3 * view.volume_cm3;
    view.fruit_id = fruit.fruit_id;
    view.height_m = params.distance_m;
    view.objects.push_back({mesh_file, T_camera_model, ""});
    view.points = view.fruit_points = cloud.size();
    view.noise_model = "gauss";
    std::string bytes = format_cloud(cloud, CloudFormat::kPly, encoding);
    write_file_atomically(out / view.file, bytes);
    result.bytes_written += bytes.size();
    result.views.push_back(std::move(view));
  }
  const std::string poses = format_poses(result.views), manifest = format_manifest(result.views);
  write_file_atomically(out / "poses.json", poses);
  write_file_atomically(out / "manifest.csv", manifest);
  result.bytes_written += poses.size() + manifest.size();
  return result;
}

}  // namespace fruitmesh::rig
