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

/// Every reader of a file a user hands fruitmesh, in the order of FRUITMESH_FUZZ_READER.
inline constexpr std::array<std::string_view, 13> kFuzzTargets = {
    "ply_cloud", "pcd",       "xyz",       "xyzn",      "ply_mesh",   "obj",     "off",
    "stl",       "depth_png", "label_png", "color_png", "intrinsics", "manifest"};

/// Images larger than this a side are refused: a lying header must not make the fuzzer
/// allocate gigabytes (the readers' own cap, 16384, is tested in tests/core).
inline constexpr int kFuzzMaxSide = 2048;

/// Parses `bytes` as target `index` of kFuzzTargets.
inline void parse_input(std::size_t index, std::string_view bytes) {
  constexpr std::array<CloudFormat, 4> kClouds = {CloudFormat::kPly, CloudFormat::kPcd,
                                                  CloudFormat::kXyz, CloudFormat::kXyzn};
  constexpr std::array<MeshFormat, 4> kMeshes = {MeshFormat::kPly, MeshFormat::kObj,
                                                 MeshFormat::kOff, MeshFormat::kStl};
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
