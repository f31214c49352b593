// The parsers the fuzz targets drive, by name: one libFuzzer target per folder of
// tests/fuzz/corpus, each built from fuzz_reader.cpp for the entry of kFuzzTargets of that
// name, and the corpus replay test (test_fuzz_corpus.cpp) runs every file of
// tests/fuzz/corpus/<name> through the same function. Every input must either parse or throw
// fruitmesh::Error; anything else (a crash, a sanitizer report, another exception) is a bug.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/register/template.hpp"

namespace fruitmesh::fuzz {

/// Label and colour images larger than this a side are refused, as their callers' own caps
/// refuse larger ones (the files' readers allow 16384, tested in tests/core): a lying header
/// must not make the fuzzer allocate gigabytes. The depth reader keeps its own cap: decode_png
/// allocates no more pixels than its deflate-ratio bound lets the file's bytes hold.
inline constexpr int kFuzzMaxSide = 2048;

/// One reader of a file a user hands fruitmesh.
struct FuzzTarget {
  std::string_view name;                  ///< the fuzz target's and its corpus folder's name
  void (*parse)(std::string_view bytes);  ///< parses, or throws Error
};

inline const std::string kFuzzName = "fuzz";  ///< the file name in the readers' errors

/// A template cache is checked against its mesh's hash before anything else: the fuzzed file's
/// own hash field (bytes 12-19, after the magic and the version) stands for the mesh's, so
/// that the inputs reach the reader's body.
inline void parse_template_cache_bytes(std::string_view b) {
  constexpr std::size_t kHashAt = 12;
  std::uint64_t hash = 0;
  if (b.size() >= kHashAt + sizeof hash) std::memcpy(&hash, b.data() + kHashAt, sizeof hash);
  parse_template_cache(b, hash, TemplateParams{}, kFuzzName);
}

inline constexpr std::array<FuzzTarget, 14> kFuzzTargets = {{
    {"ply_cloud", [](std::string_view b) { parse_cloud(b, CloudFormat::kPly, kFuzzName); }},
    {"pcd", [](std::string_view b) { parse_cloud(b, CloudFormat::kPcd, kFuzzName); }},
    {"xyz", [](std::string_view b) { parse_cloud(b, CloudFormat::kXyz, kFuzzName); }},
    {"xyzn", [](std::string_view b) { parse_cloud(b, CloudFormat::kXyzn, kFuzzName); }},
    {"ply_mesh", [](std::string_view b) { parse_mesh(b, MeshFormat::kPly, kFuzzName); }},
    {"obj", [](std::string_view b) { parse_mesh(b, MeshFormat::kObj, kFuzzName); }},
    {"off", [](std::string_view b) { parse_mesh(b, MeshFormat::kOff, kFuzzName); }},
    {"stl", [](std::string_view b) { parse_mesh(b, MeshFormat::kStl, kFuzzName); }},
    {"depth_png",
     [](std::string_view b) {
       Intrinsics intrinsics;
       intrinsics.fx = intrinsics.fy = 600;
       intrinsics.cx = 320;
       intrinsics.cy = 240;
       depth_to_cloud(decode_depth_png(b, intrinsics, kFuzzName));
     }},
    {"label_png", [](std::string_view b) { decode_label_png(b, kFuzzName, kFuzzMaxSide); }},
    {"color_png", [](std::string_view b) { decode_color_png(b, kFuzzName, kFuzzMaxSide); }},
    {"intrinsics", [](std::string_view b) { parse_intrinsics(b, kFuzzName); }},
    {"manifest",
     [](std::string_view b) {
       parse_manifest(std::string(b), std::filesystem::path("fuzz"), kFuzzName);
     }},
    {"template_cache", parse_template_cache_bytes},
}};

/// The target called `name`; Error when there is none.
inline const FuzzTarget& fuzz_target(std::string_view name) {
  for (const FuzzTarget& target : kFuzzTargets) {
    if (target.name == name) return target;
  }
  throw Error("no fuzz target '" + std::string(name) + "'");
}

}  // namespace fruitmesh::fuzz
