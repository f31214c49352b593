// The template cache's file (template.hpp): little-endian, in this order: the magic, the
// format's version, the mesh's hash, the params, the sizes and frame, then each array as a
// 64-bit count and its elements.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/register/template.hpp"

namespace fruitmesh {
namespace {

static_assert(std::endian::native == std::endian::little, "the cache is written little-endian");

constexpr std::string_view kMagic{"FMTEMPL\n", 8};
/// Bumped whenever what a template holds, or how it is prepared, changes: a cache of another
/// version is stale.
constexpr std::uint32_t kVersion = 2;

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    if constexpr (std::is_trivially_copyable_v<T>) {
      bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
    } else {  // a fixed-size Eigen matrix: its coefficients, column by column
      for (Eigen::Index i = 0; i < value.size(); ++i) put(value.data()[i]);
    }
  }
  template <typename T>
  void put_array(const std::vector<T>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    for (const T& value : values) put(value);
  }
  void put(std::string_view text) { bytes_.append(text); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::filesystem::path& file) : bytes_(bytes), file_(file) {}
  template <typename T>
  T get() {
    T value;
    if constexpr (std::is_trivially_copyable_v<T>) {
      std::memcpy(&value, take(sizeof value), sizeof value);
    } else {
      for (Eigen::Index i = 0; i < value.size(); ++i) value.data()[i] = get<double>();
    }
    return value;
  }
  template <typename T>
  std::vector<T> get_array() {
    const auto count = get<std::uint64_t>();
    if (count > (bytes_.size() - at_) / sizeof(T)) truncated();  // before allocating
    std::vector<T> values;
    values.reserve(count);
    for (std::uint64_t i = 0; i < count; ++i) values.push_back(get<T>());
    return values;
  }
  std::string_view get_text(std::size_t size) { return {take(size), size}; }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  const char* take(std::size_t size) {
    if (size > bytes_.size() - at_) truncated();
    const char* data = bytes_.data() + at_;
    at_ += size;
    return data;
  }
  [[noreturn]] void truncated() const {
    throw_file_error(file_,
                     "truncated template cache (" + std::to_string(bytes_.size()) + " bytes)");
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
  const std::filesystem::path& file_;
};

/// The params as they are compared: every field, in declaration order.
std::string params_bytes(const TemplateParams& p) {
  Writer w;
  w.put(p.dense_spacing_factor);
  w.put(p.feature_spacing_factor);
  w.put(p.pair_spacing_factor);
  w.put(p.fpfh_radius_factor);
  w.put(static_cast<std::uint64_t>(p.normal_k));
  w.put(p.seed);
  w.put(static_cast<std::int64_t>(p.rest_starts));
  w.put(static_cast<std::uint8_t>(p.fpfh));
  w.put(static_cast<std::uint8_t>(p.solid_volume));
  return w.bytes();
}

}  // namespace

void write_template_cache(const PoseTemplate& model, std::uint64_t mesh_hash,
                          const std::filesystem::path& file) {
  Writer w;
  w.put(kMagic);
  w.put(kVersion);
  w.put(mesh_hash);
  w.put(std::string_view(params_bytes(model.params_)));
  for (const double x :
       {model.diameter_m_, model.area_m2_, model.radius_m_, model.solid_volume_m3_}) {
    w.put(x);
  }
  w.put(model.centroid_);
  w.put(model.axes_);
  w.put(model.extents_m_);
  w.put_array(model.dense_.points());
  w.put_array(model.dense_normals_);
  w.put_array(model.coarse_.points());
  w.put_array(model.feature_normals_);
  w.put_array(model.features_);
  w.put_array(model.rest_directions_);
  w.put_array(model.rest_heights_m_);
  write_file_atomically(file, w.bytes());
}

PoseTemplate read_template_cache(const std::filesystem::path& file, std::uint64_t mesh_hash,
                                 const TemplateParams& params) {
  const MappedFile mapped(file);
  return parse_template_cache(mapped.bytes(), mesh_hash, params, file);
}

PoseTemplate parse_template_cache(std::string_view bytes, std::uint64_t mesh_hash,
                                  const TemplateParams& params, const std::filesystem::path& file) {
  Reader r(bytes, file);
  if (bytes.size() < kMagic.size() || r.get_text(kMagic.size()) != kMagic) {
    throw_file_error(file, "not a fruitmesh template cache");
  }
  const std::string stale =
      "stale template cache (delete it, or give another file, to prepare "
      "the template again): ";
  if (const auto version = r.get<std::uint32_t>(); version != kVersion) {
    throw_file_error(file, stale + "written by cache version " + std::to_string(version) +
                               ", this fruitmesh reads version " + std::to_string(kVersion));
  }
  if (r.get<std::uint64_t>() != mesh_hash) {
    throw_file_error(file, stale + "prepared from another mesh file, or the mesh has changed");
  }
  const std::string expected = params_bytes(params);
  if (r.get_text(expected.size()) != expected) {
    throw_file_error(file, stale + "prepared with other template settings");
  }
  PoseTemplate model;
  model.params_ = params;
  for (double* x :
       {&model.diameter_m_, &model.area_m2_, &model.radius_m_, &model.solid_volume_m3_}) {
    *x = r.get<double>();
  }
  model.derive_spacings();
  model.centroid_ = r.get<Vec3>();
  model.axes_ = r.get<Mat3>();
  model.extents_m_ = r.get<Vec3>();
  auto dense_points = r.get_array<Vec3>();
  auto dense_normals = r.get_array<Vec3>();
  auto feature_points = r.get_array<Vec3>();
  model.feature_normals_ = r.get_array<Vec3>();
  model.features_ = r.get_array<Fpfh>();
  model.rest_directions_ = r.get_array<Vec3>();
  model.rest_heights_m_ = r.get_array<double>();
  const auto finite = [](const std::vector<Vec3>& v) {
    return std::all_of(v.begin(), v.end(), [](const Vec3& p) { return p.allFinite(); });
  };
  if (!finite(dense_normals) || !finite(model.feature_normals_) ||
      !finite(model.rest_directions_) || !model.centroid_.allFinite() || !model.axes_.allFinite() ||
      !model.extents_m_.allFinite() ||
      !std::isfinite(model.diameter_m_ + model.area_m2_ + model.radius_m_ +
                     model.solid_volume_m3_)) {
    throw_file_error(file, "malformed template cache (a number is not finite)");
  }
  // The samples are voxel averages or surface samples within the template's box: a file that
  // holds more than that box has cells is not one this code wrote, and its counts could ask
  // for any amount of work.
  const auto cubed_cells = [&](double factor) {
    const double cells = 1.0 / factor + 2.0;
    return cells * cells * cells;
  };
  if (!(model.diameter_m_ > 0) ||
      static_cast<double>(feature_points.size()) > cubed_cells(params.feature_spacing_factor) ||
      static_cast<double>(dense_points.size()) > 4.0 * cubed_cells(params.dense_spacing_factor)) {
    throw_file_error(file, "malformed template cache (its sizes do not follow its diameter)");
  }
  // Every sample of a surface lies within its bounding box's diagonal of its solid's centroid.
  const auto within = [&](const std::vector<Vec3>& v) {
    return std::all_of(v.begin(), v.end(), [&](const Vec3& p) {
      return (p - model.centroid_).norm() <= model.diameter_m_;
    });
  };
  if (!within(dense_points) || !within(feature_points)) {
    throw_file_error(file, "malformed template cache (samples outside the template)");
  }
  if (!r.at_end() || dense_points.size() != dense_normals.size() || dense_points.empty() ||
      feature_points.size() != model.feature_normals_.size() || feature_points.size() < 2 ||
      (!model.features_.empty() && model.features_.size() != feature_points.size()) ||
      model.rest_directions_.size() != model.rest_heights_m_.size()) {
    throw_file_error(file, "malformed template cache (its arrays do not agree)");
  }
  try {
    model.index(std::move(dense_points), std::move(dense_normals), std::move(feature_points));
  } catch (const Error& e) {
    throw_file_error(file, std::string("malformed template cache: ") + e.what());
  }
  return model;
}

PoseTemplate cached_template(const std::filesystem::path& mesh_file,
                             const std::filesystem::path& cache, const TemplateParams& params) {
  // One read of the mesh file serves its hash and, when there is no cache, its parse.
  const MeshFormat format = mesh_format_from_path(mesh_file);
  const MappedFile mesh(mesh_file);
  const std::uint64_t hash = fnv1a_hash(mesh.bytes());
  if (std::filesystem::exists(cache)) return read_template_cache(cache, hash, params);
  PoseTemplate model(parse_mesh(mesh.bytes(), format, mesh_file.string()).mesh, params);
  write_template_cache(model, hash, cache);
  return model;
}

}  // namespace fruitmesh
