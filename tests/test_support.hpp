#pragma once
// Helpers shared by the test suites: where things are, scratch folders, brute-force truths.

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh::test {

inline std::filesystem::path source_dir() { return FRUITMESH_SOURCE_DIR; }

/// The YCB fruit folders of data/ycb (data/ycb/README.md), in order.
inline constexpr const char* kYcbFruit[] = {"011_banana", "012_strawberry", "013_apple",
                                            "014_lemon",  "015_peach",      "016_pear",
                                            "017_orange", "018_plum"};

/// One YCB fruit's mesh in the repository, `object` a folder name such as "016_pear".
inline std::filesystem::path ycb_mesh(const std::string& object) {
  return source_dir() / "data" / "ycb" / object / "google_16k" / "textured.obj";
}

/// The eight YCB fruit meshes of data/ycb, whether or not they are there: a missing file is a
/// failure of the test that reads it, never a skip.
inline std::vector<std::filesystem::path> ycb_meshes() {
  std::vector<std::filesystem::path> meshes;
  for (const char* object : kYcbFruit) meshes.push_back(ycb_mesh(object));
  return meshes;
}

/// A distortion-free pinhole camera.
inline Intrinsics pinhole(int width, int height, double fx, double fy, double cx, double cy,
                          double metres_per_unit) {
  Intrinsics in;
  in.width = width;
  in.height = height;
  in.fx = fx;
  in.fy = fy;
  in.cx = cx;
  in.cy = cy;
  in.metres_per_unit = metres_per_unit;
  return in;
}

/// A fresh folder under the system temp dir, removed with everything in it at destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device seed;
    path_ = std::filesystem::temp_directory_path() /
            ("fruitmesh-test-" + std::to_string(seed()) + std::to_string(seed()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// `a` and a copy of `b` moved by `offset`, as one mesh (b's vertices after a's, each shell on
/// its own vertices).
inline Mesh merged(const Mesh& a, const Mesh& b, const Vec3& offset = Vec3::Zero()) {
  Mesh out = a;
  const auto base = static_cast<std::uint32_t>(out.vertices.size());
  for (const Vec3& v : b.vertices) out.vertices.push_back(v + offset);
  for (const Triangle& t : b.faces) out.faces.push_back({t[0] + base, t[1] + base, t[2] + base});
  return out;
}

/// The obvious volume: plain double sum of origin-based signed tetrahedra, nothing clever.
inline double brute_force_volume_m3(const Mesh& mesh) {
  double sum = 0;
  for (const Triangle& t : mesh.faces) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    sum += a.dot(b.cross(c));
  }
  return sum / 6.0;
}

/// Runs a shell command and captures its stdout, stderr and exit code.
struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline CommandResult run_command(const std::string& args) {
  TempDir capture;
  const std::string command = std::string("'") + FRUITMESH_CLI + "' " + args + " > '" +
                              (capture / "out").string() + "' 2> '" + (capture / "err").string() +
                              "' < /dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read_text(capture / "out");
  result.err = read_text(capture / "err");
  return result;
}

}  // namespace fruitmesh::test
