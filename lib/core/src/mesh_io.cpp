#include "fruitmesh/core/mesh_io.hpp"

#include <string>
#include <string_view>
#include <vector>

#include "formats.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "parse_util.hpp"

namespace fruitmesh {
namespace {

/// Fan-triangulates the polygons (exact for the convex faces mesh files hold) and drops
/// vertices with non-finite coordinates together with every face that uses them.
LoadedMesh to_triangle_mesh(detail::PolygonMesh&& input) {
  LoadedMesh loaded;
  std::vector<std::uint32_t> new_index(input.vertices.size(), UINT32_MAX);
  Mesh& mesh = loaded.mesh;
  mesh.vertices.reserve(input.vertices.size());
  for (std::size_t i = 0; i < input.vertices.size(); ++i) {
    if (!detail::is_finite(input.vertices[i])) {
      ++loaded.dropped_nonfinite;
      continue;
    }
    new_index[i] = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(input.vertices[i]);
  }
  const detail::Polygons& polygons = input.polygons;
  mesh.faces.reserve(polygons.corners.size() >= 2 * polygons.size()
                         ? polygons.corners.size() - 2 * polygons.size()
                         : 0);
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const std::uint32_t* corner = polygons.corners.data() + polygons.offsets[f];
    const std::size_t count = polygons.offsets[f + 1] - polygons.offsets[f];
    if (count < 3) continue;  // a PLY face list may be shorter; such a face bounds nothing
    bool finite = true;
    for (std::size_t k = 0; k < count; ++k) finite = finite && new_index[corner[k]] != UINT32_MAX;
    if (!finite) continue;
    if (count > 3) ++loaded.polygons_triangulated;
    for (std::size_t k = 1; k + 1 < count; ++k) {
      mesh.faces.push_back({new_index[corner[0]], new_index[corner[k]], new_index[corner[k + 1]]});
    }
  }
  return loaded;
}

/// Corner indices of a polygon set refer to `vertex_count` vertices; PLY checks them here
/// because its face element may come before the vertex element.
void check_indices(const detail::PolygonMesh& mesh, const std::string& name) {
  for (std::uint32_t index : mesh.polygons.corners) {
    if (index >= mesh.vertices.size()) {
      throw Error(name + ": face refers to vertex " + std::to_string(index) + " of " +
                  std::to_string(mesh.vertices.size()));
    }
  }
}

/// Each format's file extension and reader.
struct MeshReader {
  MeshFormat format;
  std::string_view extension;
  detail::PolygonMesh (*parse)(std::string_view bytes, const std::string& name);
};

constexpr MeshReader kMeshReaders[] = {{MeshFormat::kPly, "ply", detail::parse_ply_mesh},
                                       {MeshFormat::kObj, "obj", detail::parse_obj},
                                       {MeshFormat::kOff, "off", detail::parse_off},
                                       {MeshFormat::kStl, "stl", detail::parse_stl}};

const MeshReader& reader_of(MeshFormat format) {
  for (const MeshReader& reader : kMeshReaders) {
    if (reader.format == format) return reader;
  }
  throw Error("no reader for mesh format " + std::to_string(static_cast<int>(format)));
}

}  // namespace

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  const std::string ext = lowercase_extension(path);
  for (const MeshReader& reader : kMeshReaders) {
    if (ext == reader.extension) return reader.format;
  }
  throw_file_error(path, (ext.empty() ? std::string("no file extension to tell the mesh format")
                                      : "unknown mesh format '." + ext + "'") +
                             " (expected .ply, .obj, .off or .stl)");
}

LoadedMesh parse_mesh(std::string_view bytes, MeshFormat format, const std::string& name) {
  if (bytes.empty()) throw Error(name + ": empty file");
  detail::PolygonMesh polygons = reader_of(format).parse(bytes, name);
  check_indices(polygons, name);
  LoadedMesh loaded = to_triangle_mesh(std::move(polygons));
  // STL repeats every shared corner: one vertex per position gives the mesh its connectivity.
  if (format == MeshFormat::kStl) loaded.mesh = weld_coincident_vertices(loaded.mesh).mesh;
  if (loaded.mesh.faces.empty()) {
    throw Error(name + (loaded.dropped_nonfinite > 0
                            ? ": no faces left after dropping " +
                                  std::to_string(loaded.dropped_nonfinite) + " non-finite vertices"
                            : std::string(": mesh has no faces")));
  }
  return loaded;
}

LoadedMesh read_mesh(const std::filesystem::path& path) {
  const MeshFormat format = mesh_format_from_path(path);
  const MappedFile file(path);
  return parse_mesh(file.bytes(), format, path.string());
}

std::string format_mesh(const Mesh& mesh, MeshFormat format, const WriteOptions& options) {
  for (const Triangle& t : mesh.faces) {
    for (std::uint32_t v : t) {
      if (v >= mesh.num_vertices()) throw Error("mesh face refers to a vertex it does not have");
    }
  }
  switch (format) {
    case MeshFormat::kPly: {
      PointCloud vertices;
      vertices.points = mesh.vertices;
      return detail::format_ply(vertices, &mesh.faces, options);
    }
    case MeshFormat::kObj:
      return detail::format_obj(mesh);
    case MeshFormat::kOff:
      return detail::format_off(mesh);
    case MeshFormat::kStl:
      return detail::format_stl(mesh, options.encoding != Encoding::kAscii);
  }
  return {};
}

void write_mesh(const std::filesystem::path& path, const Mesh& mesh, const WriteOptions& options) {
  write_file_atomically(path, format_mesh(mesh, mesh_format_from_path(path), options));
}

}  // namespace fruitmesh
