// The parsers the fuzz targets drive, by name: one libFuzzer target per entry of
// kFuzzTargets (fuzz_reader.cpp), and the corpus replay test (test_fuzz_corpus.cpp) runs every
// file of tests/fuzz/corpus/<target> through the same function. Every input must either parse
// or throw fruitmesh::Error; anything else (a crash, a sanitizer report, another exception)
// is a bug.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/mesh_io.hpp"

namespace fruitmesh::fuzz {

/// Every reader of a file a user hands fruitmesh, in the order of tests/fuzz/CMakeLists.txt's
/// FRUITMESH_FUZZ_READERS (FRUITMESH_FUZZ_READER is a target's index here).
inline constexpr std::array<std::string_view, 13> kFuzzTargets = {
    "ply_cloud", "pcd",       "xyz",       "xyzn",      "ply_mesh",   "obj",     "off",
    "stl",       "depth_png", "label_png", "color_png", "intrinsics", "manifest"};

/// Label and colour images larger than this a side are refused, as their callers' own caps
/// refuse larger ones (the files' readers allow 16384, tested in tests/core): a lying header
/// must not make the fuzzer allocate gigabytes. The depth reader keeps its own cap: decode_png
/// allocates no more pixels than its deflate-ratio bound lets the file's bytes hold.
inline constexpr int kFuzzMaxSide = 2048;

/// Parses `bytes` as target `index` of kFuzzTargets.
inline void parse_input(std::size_t index, std::string_view bytes) {
  constexpr std::array<CloudFormat, 4> kClouds = {CloudFormat::kPly, CloudFormat::kPcd,
                                                  CloudFormat::kXyz, CloudFormat::kXyzn};
  constexpr std::array<MeshFormat, 4> kMeshes = {MeshFormat::kPly, MeshFormat::kObj,
                                                 MeshFormat::kOff, MeshFormat::kStl};
  static_assert(kFuzzTargets[0] == "ply_cloud" && kFuzzTargets[3] == "xyzn" &&
                    kFuzzTargets[4] == "ply_mesh" && kFuzzTargets[7] == "stl",
                "the cloud and mesh targets come first, in kClouds' and kMeshes' order");
  const std::string name = "fuzz";
  if (index < kClouds.size()) {
    parse_cloud(bytes, kClouds[index], name);
  } else if (index < kClouds.size() + kMeshes.size()) {
    parse_mesh(bytes, kMeshes[index - kClouds.size()], name);
  } else if (kFuzzTargets.at(index) == "depth_png") {
    Intrinsics intrinsics;
    intrinsics.fx = intrinsics.fy = 600;
    intrinsics.cx = 320;
    intrinsics.cy = 240;
    depth_to_cloud(decode_depth_png(bytes, intrinsics, name));
  } else if (kFuzzTargets[index] == "label_png") {
    decode_label_png(bytes, name, kFuzzMaxSide);
  } else if (kFuzzTargets[index] == "color_png") {
    decode_color_png(bytes, name, kFuzzMaxSide);
  } else if (kFuzzTargets[index] == "intrinsics") {
    parse_intrinsics(bytes, name);
  } else {  // "manifest"
    parse_manifest(std::string(bytes), std::filesystem::path("fuzz"), name);
  }
}

}  // namespace fruitmesh::fuzz
