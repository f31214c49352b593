// fruitmesh convert INPUT --out FILE: rewrite a cloud or mesh in another format or encoding,
// or turn a depth PNG (with --intrinsics) into a cloud in the camera frame.

#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"

namespace fruitmesh::cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string out;
  std::string intrinsics;
  std::string as;  // "cloud", "mesh" or "" (decide from the extensions)
  Encoding encoding = Encoding::kBinaryLittleEndian;
  ScalarType scalar = ScalarType::kFloat64;
  bool json = false;
};

bool is_mesh_only_extension(const std::string& ext) {
  return ext == "obj" || ext == "off" || ext == "stl";
}

/// Mesh when either side is a mesh-only format (OBJ, OFF, STL) or --as mesh says so.
bool converts_mesh(const ConvertOptions& o) {
  if (!o.as.empty()) return o.as == "mesh";
  return is_mesh_only_extension(lowercase_extension(o.input)) ||
         is_mesh_only_extension(lowercase_extension(o.out));
}

void run_convert(const ConvertOptions& o) {
  const WriteOptions write{o.encoding, o.scalar};
  Json j;
  j["input"] = o.input;
  j["out"] = o.out;
  const std::string ext = lowercase_extension(o.input);
  if (ext == "png") {
    if (o.intrinsics.empty()) throw Error(o.input + ": a depth PNG needs --intrinsics FILE.json");
    const PointCloud cloud = depth_to_cloud(read_depth_image(o.input, o.intrinsics));
    if (cloud.empty()) throw_file_error(o.input, "depth image has no valid (non-zero) pixel");
    write_cloud(o.out, cloud, write);
    j["kind"] = "cloud";
    j["points"] = cloud.size();
  } else if (converts_mesh(o)) {
    const LoadedMesh loaded = read_mesh(o.input);
    write_mesh(o.out, loaded.mesh, write);
    j["kind"] = "mesh";
    j["vertices"] = loaded.mesh.num_vertices();
    j["faces"] = loaded.mesh.num_faces();
    j["polygons_triangulated"] = loaded.polygons_triangulated;
    j["dropped_nonfinite"] = loaded.dropped_nonfinite;
  } else {
    const LoadedCloud loaded = read_cloud(o.input);
    write_cloud(o.out, loaded.cloud, write);
    j["kind"] = "cloud";
    j["points"] = loaded.cloud.size();
    j["dropped_nonfinite"] = loaded.dropped_nonfinite;
  }
  if (o.json) {
    print_json(j);
  } else if (j["kind"] == "mesh") {
    std::cout << o.out << ": " << j["vertices"] << " vertices, " << j["faces"] << " faces\n";
  } else {
    std::cout << o.out << ": " << j["points"] << " points\n";
  }
}

}  // namespace

void register_convert(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "convert",
      "Rewrite a cloud or mesh in another format or encoding, or a depth PNG as a cloud",
      run_convert);
  cmd->add_option("INPUT", o->input,
                  "Cloud (.ply .pcd .xyz .xyzn), mesh (.ply .obj .off .stl) or 16-bit depth .png")
      ->required();
  cmd->add_option("--out", o->out, "Output file; its extension picks the format")->required();
  cmd->add_option("--intrinsics", o->intrinsics, "Intrinsics JSON for a depth PNG input");
  cmd->add_option("--as", o->as,
                  "Treat PLY input as a cloud or a mesh (default: a mesh only "
                  "when the other file is OBJ, OFF or STL)")
      ->check(CLI::IsMember({"cloud", "mesh"}));
  const std::map<std::string, Encoding> encodings{{"ascii", Encoding::kAscii},
                                                  {"binary", Encoding::kBinaryLittleEndian},
                                                  {"binary-be", Encoding::kBinaryBigEndian}};
  cmd->add_option("--encoding", o->encoding, "ascii, binary (little endian) or binary-be")
      ->transform(CLI::CheckedTransformer(encodings, CLI::ignore_case));
  const std::map<std::string, ScalarType> scalars{{"float", ScalarType::kFloat32},
                                                  {"double", ScalarType::kFloat64}};
  cmd->add_option("--scalar", o->scalar, "Coordinate type in PLY and PCD: float or double")
      ->transform(CLI::CheckedTransformer(scalars, CLI::ignore_case));
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
