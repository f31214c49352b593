#pragma once
// What the two translation units of the fruitmesh Python module share: numpy arrays in and out
// and the pipeline options estimate and grade take. Out, arrays view the library's own
// vectors (no copy): a capsule owns them, or the Python result object that holds them. In, the
// library takes std::vector, so arrays are copied once into its types, checked first.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace fruitmesh::python {

namespace py = pybind11;

/// Any Python object given where an array is expected: the functions check and convert it
/// themselves (points_from, ...), so that bad input is a fruitmesh.Error naming the argument
/// and not pybind11's TypeError. Signatures show it as numpy.ndarray.
struct ArrayLike {
  py::object object;
};

/// Intrinsics: a file in any format fruitmesh reads, or a dict in one of those formats.
using IntrinsicsArg = std::variant<std::filesystem::path, py::dict>;

}  // namespace fruitmesh::python

namespace pybind11::detail {
template <>
struct type_caster<fruitmesh::python::ArrayLike> {
  PYBIND11_TYPE_CASTER(fruitmesh::python::ArrayLike, const_name("numpy.ndarray"));
  bool load(handle src, bool) {
    value.object = reinterpret_borrow<object>(src);
    return true;
  }
};
}  // namespace pybind11::detail

namespace fruitmesh::python {

// The layouts the zero-copy views rely on.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(Triangle) == 3 * sizeof(std::uint32_t), "Triangle must be packed");
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes");

/// A capsule that deletes `object` when the last array viewing it is gone.
template <class T>
py::capsule owner_of(std::unique_ptr<T> object) {
  py::capsule capsule(object.get(), [](void* p) { delete static_cast<T*>(p); });
  object.release();
  return capsule;
}

/// A row-major array of `shape` over `data` (elements of T), kept alive by `base`; no copy.
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle base) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  py::ssize_t count = 1;
  for (py::ssize_t n : shape) count *= n;
  // An empty vector may have no storage: numpy then allocates its own (empty) buffer.
  return py::array(py::dtype::of<T>(), std::move(shape), std::move(strides),
                   count == 0 ? nullptr : data, base);
}

inline py::ssize_t ssize(std::size_t n) { return static_cast<py::ssize_t>(n); }

/// (N, 3) float64 over the points, (F, 3) uint32 over the faces, kept alive by `base`.
inline py::array points_view(const std::vector<Vec3>& points, py::handle base) {
  return view(points.empty() ? nullptr : points.front().data(), {ssize(points.size()), 3}, base);
}
inline py::array faces_view(const std::vector<Triangle>& faces, py::handle base) {
  return view(faces.empty() ? nullptr : faces.front().data(), {ssize(faces.size()), 3}, base);
}
/// (vertices, faces) over a mesh that `base` keeps alive.
inline py::tuple mesh_view(const Mesh& mesh, py::handle base) {
  return py::make_tuple(points_view(mesh.vertices, base), faces_view(mesh.faces, base));
}

/// Arrays over a vector moved to the heap and owned by a capsule.
inline py::array points_array(std::vector<Vec3> points) {
  auto owned = std::make_unique<std::vector<Vec3>>(std::move(points));
  const std::vector<Vec3>& ref = *owned;
  const py::capsule base = owner_of(std::move(owned));
  return points_view(ref, base);
}
inline py::tuple mesh_arrays(Mesh mesh) {
  auto owned = std::make_unique<Mesh>(std::move(mesh));
  const Mesh& ref = *owned;
  const py::capsule base = owner_of(std::move(owned));
  return mesh_view(ref, base);
}

/// Small copies: a (3,) vector (times `scale`) and a (4, 4) matrix, row-major as numpy's.
inline py::array_t<double> vec3_array(const Vec3& v, double scale = 1.0) {
  py::array_t<double> a(3);
  for (py::ssize_t k = 0; k < 3; ++k) a.mutable_at(k) = v[k] * scale;
  return a;
}
inline py::array_t<double> mat4_array(const Mat4& T) {
  py::array_t<double> a({4, 4});
  for (py::ssize_t r = 0; r < 4; ++r) {
    for (py::ssize_t c = 0; c < 4; ++c) a.mutable_at(r, c) = T(r, c);
  }
  return a;
}
inline py::list vec3_list(const Vec3& v) { return py::cast(std::vector<double>{v[0], v[1], v[2]}); }

inline std::string shape_text(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    text += (k ? ", " : "") + std::to_string(a.shape(k));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

/// `object` as a numpy array whose dtype kind is one of `kinds` ("f", "iu", ...) and whose
/// shape is `shape` (-1: any length); Error naming `what` and saying `expected` otherwise.
inline py::array checked_array(const py::handle& object, const std::string& what,
                               const std::string& kinds, const std::vector<py::ssize_t>& shape,
                               const char* expected) {
  const std::string intro = what + ": expected " + expected + "; got ";
  const py::array a = py::array::ensure(object);
  if (!a) throw Error(intro + std::string(py::str(py::type::of(object).attr("__name__"))));
  if (kinds.find(a.dtype().kind()) == std::string::npos) {
    throw Error(intro + "dtype " + std::string(py::str(a.dtype())));
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t k = 0; ok && k < shape.size(); ++k) {
    ok = shape[k] < 0 || a.shape(static_cast<py::ssize_t>(k)) == shape[k];
  }
  if (!ok) throw Error(intro + "shape " + shape_text(a));
  return a;
}

/// An (N, 3) array of finite numbers (any real dtype) as points; Error naming `what` otherwise.
inline std::vector<Vec3> points_from(const py::handle& object, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
      checked_array(object, what, "fiu", {-1, 3}, "an (N, 3) array, metres"));
  std::vector<Vec3> points(static_cast<std::size_t>(a.shape(0)));
  if (!points.empty()) std::memcpy(points.front().data(), a.data(), points.size() * sizeof(Vec3));
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw Error(what + ": point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  return points;
}

/// An (F, 3) integer array as triangles; Error for an index outside 0 .. 2^32 - 1.
inline std::vector<Triangle> faces_from(const py::handle& object, const std::string& what) {
  const auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(
      checked_array(object, what, "iu", {-1, 3}, "an (F, 3) array of vertex indices"));
  std::vector<Triangle> faces(static_cast<std::size_t>(a.shape(0)));
  const std::int64_t* index = a.data();
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (std::size_t c = 0; c < 3; ++c, ++index) {
      if (*index < 0 || *index > std::int64_t{UINT32_MAX}) {
        throw Error(what + ": face " + std::to_string(f) + " has vertex index " +
                    std::to_string(*index));
      }
      faces[f][c] = static_cast<std::uint32_t>(*index);
    }
  }
  return faces;
}

inline Mesh mesh_from(const py::handle& vertices, const py::handle& faces,
                      const std::string& what) {
  Mesh mesh;
  mesh.vertices = points_from(vertices, what + " vertices");
  mesh.faces = faces_from(faces, what + " faces");
  return mesh;
}

/// The intrinsics of a file (str or os.PathLike) or a dict (fruitmesh's own format: fx, fy, cx,
/// cy, depth_scale, optional width, height; or any other fruitmesh reads).
inline Intrinsics intrinsics_from(const IntrinsicsArg& intrinsics) {
  if (const auto* dict = std::get_if<py::dict>(&intrinsics)) {
    const std::string text = py::str(py::module_::import("json").attr("dumps")(*dict));
    return parse_intrinsics(text, "intrinsics");
  }
  return read_intrinsics(std::get<std::filesystem::path>(intrinsics));
}

/// A (H, W) uint16 depth image in the intrinsics' depth unit; Error when the intrinsics state
/// another size.
inline DepthImage depth_from(const py::handle& object, const Intrinsics& intrinsics) {
  const auto a = py::array_t<std::uint16_t, py::array::c_style>::ensure(
      checked_array(object, "depth", "u", {-1, -1}, "an (H, W) uint16 array"));
  if (!a || a.itemsize() != 2) throw Error("depth: expected a uint16 array");
  const int height = static_cast<int>(a.shape(0)), width = static_cast<int>(a.shape(1));
  if ((intrinsics.width && intrinsics.width != width) ||
      (intrinsics.height && intrinsics.height != height)) {
    throw Error("depth: image is " + std::to_string(width) + "x" + std::to_string(height) +
                " but the intrinsics say " + std::to_string(intrinsics.width) + "x" +
                std::to_string(intrinsics.height));
  }
  DepthImage depth;
  depth.intrinsics = intrinsics;
  depth.intrinsics.width = width;
  depth.intrinsics.height = height;
  depth.pixels.assign(a.data(), a.data() + a.size());
  return depth;
}

/// Stage timings as a dict, with the whole call's under "total".
inline py::dict timings_dict(const std::vector<std::pair<std::string, double>>& stages,
                             double total_ms) {
  py::dict timings;
  for (const auto& [stage, ms] : stages) timings[py::str(stage)] = ms;
  timings["total"] = total_ms;
  return timings;
}

/// The pipeline settings of estimate and grade, with the command line's defaults (the
/// library's: apps/fruitmesh/cli_support.hpp, PipelineOptions) and its checks.
struct PipelineArgs {
  std::string method = strategy_name(EstimateParams{}.strategy);
  std::string support = "auto";
  double sor_alpha = EstimateParams{}.segment.outliers.alpha;
  double veil_deg = EstimateParams{}.segment.veil.max_incidence_deg;
  std::size_t smoothing_k = EstimateParams{}.smoothing_k;

  EstimateParams params() const {
    if (!(sor_alpha > 0 && std::isfinite(sor_alpha))) {
      throw Error("sor_alpha must be a positive number, got " + std::to_string(sor_alpha));
    }
    if (!(veil_deg >= 1 && veil_deg <= 90)) {
      throw Error("veil_deg must be in [1, 90], got " + std::to_string(veil_deg));
    }
    EstimateParams p;
    p.strategy = strategy_from_name(method);
    p.segment.outliers.alpha = sor_alpha;
    p.segment.veil.max_incidence_deg = veil_deg;
    p.smoothing_k = smoothing_k;
    p.segment.support = support_from_name(support);
    return p;
  }
};

/// The keyword arguments of PipelineArgs, in its order, with its defaults.
#define FRUITMESH_PIPELINE_ARGS                                                                   \
  py::arg("method") = PipelineArgs{}.method, py::arg("support") = PipelineArgs{}.support,         \
  py::arg("sor_alpha") = PipelineArgs{}.sor_alpha, py::arg("veil_deg") = PipelineArgs{}.veil_deg, \
  py::arg("smoothing_k") = PipelineArgs{}.smoothing_k

/// Registers everything (module.cpp), of which register(), scan() and grade() (scenes.cpp).
void bind_module(py::module_& m);
void bind_scenes(py::module_& m);

}  // namespace fruitmesh::python
