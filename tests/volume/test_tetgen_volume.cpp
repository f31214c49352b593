// TetGen's tetrahedra against the exact volume of the surface they fill (cavities left out), the
// tetrahedra files read back, and TetGen's refusals turned into errors.

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/volume/exact_volume.hpp"
#include "fruitmesh/volume/tetgen_volume.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

// The acceptance bound. Without boundary Steiner points the tetrahedra tile the polyhedron
// exactly and the sum differs from the exact figure only by rounding of ~1e5 determinants
// (~1e-14 relative with the compensated sum); points TetGen adds on the surface lie on it to
// rounding too.
constexpr double kTetgenRelTol = 1e-9;

std::vector<std::filesystem::path> reference_meshes() {
  std::vector<std::filesystem::path> files;
  for (const char* name :
       {"sphere.ply", "ellipsoid.ply", "box.ply", "cylinder.ply", "strawberry.ply", "pear.ply"}) {
    files.push_back(test::source_dir() / "meshes" / name);
  }
  return files;
}

TEST(TetgenVolume, MatchesTheExactVolumeOfEveryReferenceMesh) {
  for (const auto& file : reference_meshes()) {
    const Mesh mesh = read_mesh(file).mesh;
    const double exact = exact_volume_m3(mesh);
    const TetgenResult r = tetgen_volume(mesh);
    EXPECT_NEAR(r.volume_m3, exact, kTetgenRelTol * exact) << file;
    EXPECT_GT(r.tets, 0u) << file;
    EXPECT_TRUE(r.mesh.tets.empty()) << "tetrahedra are kept only when asked";
  }
}

TEST(TetgenVolume, QualitySwitchesAddPointsAndKeepTheVolume) {
  const Mesh sphere = make_icosphere(0.03, 2);
  const double exact = exact_volume_m3(sphere);
  const TetgenResult plain = tetgen_volume(sphere);
  TetgenParams params;
  params.quality_switches = "q1.2a1e-7";
  const TetgenResult refined = tetgen_volume(sphere, params);
  EXPECT_GT(refined.steiner_points, plain.steiner_points);
  EXPECT_GT(refined.tets, plain.tets);
  EXPECT_NEAR(refined.volume_m3, exact, kTetgenRelTol * exact);
}

TEST(TetgenVolume, KeptTetrahedraArePositiveAndSumToTheVolume) {
  TetgenParams params;
  params.keep_tets = true;
  const TetgenResult r = tetgen_volume(make_box(0.06, 0.04, 0.03), params);
  ASSERT_EQ(r.mesh.tets.size(), r.tets);
  ASSERT_EQ(r.mesh.nodes.size(), r.nodes);
  double sum = 0;
  for (const Tetrahedron& t : r.mesh.tets) {
    const Vec3& o = r.mesh.nodes[t[0]];
    const double det =
        (r.mesh.nodes[t[1]] - o).dot((r.mesh.nodes[t[2]] - o).cross(r.mesh.nodes[t[3]] - o));
    EXPECT_GT(det, 0);
    sum += det / 6;
  }
  EXPECT_NEAR(sum, 0.06 * 0.04 * 0.03, kTetgenRelTol * 0.06 * 0.04 * 0.03);
}

Mesh inside_out(Mesh mesh) {
  for (Triangle& t : mesh.faces) std::swap(t[1], t[2]);
  return mesh;
}

// TetGen fills every region the surface encloses, a cavity too; the solid is what lies inside an
// odd number of shells, whichever way their faces point. Nested cubes about one centre (edges
// 2, 1 and 0.5 m, their volumes exact in binary) give exact expectations.
TEST(TetgenVolume, LeavesCavitiesOutWhicheverWayTheirShellsFace) {
  const Mesh outer = make_box(2, 2, 2), inner = make_box(1, 1, 1), core = make_box(0.5, 0.5, 0.5);
  TetgenParams params;
  params.keep_tets = true;
  // A hollow cube, its inner shell facing into the cavity: the exact signed sum agrees.
  const Mesh hollow = test::merged(outer, inside_out(inner));
  TetgenResult r = tetgen_volume(hollow, params);
  EXPECT_NEAR(r.volume_m3, 7.0, kTetgenRelTol * 7.0);
  EXPECT_NEAR(exact_volume_m3(hollow), 7.0, kTetgenRelTol * 7.0);
  // The kept tetrahedra are the solid's: none inside the cavity.
  EXPECT_EQ(r.mesh.tets.size(), r.tets);
  for (const Tetrahedron& t : r.mesh.tets) {
    Vec3 centre = Vec3::Zero();
    for (const std::uint32_t n : t) centre += r.mesh.nodes[n] / 4;
    EXPECT_GT(centre.cwiseAbs().maxCoeff(), 0.5) << "a tetrahedron in the cavity";
  }
  // The inner shell facing out, as an exporter may leave it: the same solid.
  EXPECT_NEAR(tetgen_volume(test::merged(outer, inner)).volume_m3, 7.0, kTetgenRelTol * 7.0);
  // A core in the cavity is solid again (depth 3): 8 - 1 + 1/8.
  const Mesh nested = test::merged(test::merged(outer, inner), core);
  EXPECT_NEAR(tetgen_volume(nested).volume_m3, 7.125, kTetgenRelTol * 7.125);
}

/// The counts a MEDIT file declares after its "Vertices" and "Tetrahedra" keywords.
std::pair<std::size_t, std::size_t> medit_counts(const std::string& text) {
  std::istringstream in(text);
  std::string word;
  std::size_t nodes = 0, tets = 0;
  while (in >> word) {
    if (word == "Vertices") in >> nodes;
    if (word == "Tetrahedra") in >> tets;
  }
  return {nodes, tets};
}

TEST(TetgenVolume, WritesMeditAndVtkFilesThatReadBack) {
  test::TempDir dir;
  TetgenParams params;
  params.keep_tets = true;
  const TetgenResult r = tetgen_volume(make_icosphere(0.02, 1), params);
  write_tets(dir / "s.mesh", r.mesh);
  const std::string medit = test::read_text(dir / "s.mesh");
  EXPECT_EQ(medit_counts(medit), std::make_pair(r.nodes, r.tets));
  EXPECT_EQ(medit.substr(0, 22), "MeshVersionFormatted 2");

  write_tets(dir / "s.vtk", r.mesh);
  std::istringstream vtk(test::read_text(dir / "s.vtk"));
  std::string word;
  std::size_t points = 0, cells = 0, types = 0;
  while (vtk >> word) {
    if (word == "POINTS") vtk >> points;
    if (word == "CELLS") vtk >> cells;
    if (word == "CELL_TYPES") vtk >> types;
  }
  EXPECT_EQ(points, r.nodes);
  EXPECT_EQ(cells, r.tets);
  EXPECT_EQ(types, r.tets);

  EXPECT_THROW(write_tets(dir / "s.obj", r.mesh), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "s.obj"));
}

TEST(TetgenVolume, RefusalsAreErrorsNotExits) {
  Mesh open = make_box(1, 1, 1);
  open.faces.pop_back();
  EXPECT_THROW(tetgen_volume(open), Error);

  TetgenParams loud;
  loud.quality_switches = "V";  // would print
  EXPECT_THROW(tetgen_volume(make_box(1, 1, 1), loud), Error);

  // Two boxes overlapping by half: facets cross each other, which TetGen refuses.
  const Mesh box = make_box(0.02, 0.02, 0.02);
  const Mesh two = test::merged(box, box, Vec3(0.01, 0.013, 0.007));
  try {
    tetgen_volume(two);
    ADD_FAILURE() << "TetGen accepted intersecting boxes";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

// libtet 1.5.0 aborts (an assertion) on this closed, self-intersection-free convex hull: TetGen
// runs in a child process, so the abort is a one-line Error and this process goes on.
TEST(TetgenVolume, AnAbortInsideTetgenIsAnError) {
  const Mesh hull =
      read_mesh(test::source_dir() / "tests" / "data" / "volume" / "tetgen_abort_hull.ply").mesh;
  try {
    tetgen_volume(hull);
    ADD_FAILURE() << "libtet 1.5.0 took this surface: the test mesh no longer exercises the abort";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("TetGen aborted"), std::string::npos) << e.what();
  }
  // And the next surface is tetrahedralised as usual.
  EXPECT_GT(tetgen_volume(make_box(0.02, 0.02, 0.02)).tets, 0U);
}

// libtet 1.5.0 runs on and on on this height field: the child is killed at the time limit.
TEST(TetgenVolume, ARunPastTheTimeLimitIsStoppedAndAnError) {
  // Long enough for any small mesh, short for a test; the mesh needs over 10 minutes.
  constexpr double kTestTimeLimitS = 1.0;
  const Mesh field =
      read_mesh(test::source_dir() / "tests" / "data" / "volume" / "tetgen_loop_heightfield.ply")
          .mesh;
  TetgenParams params;
  params.time_limit_s = kTestTimeLimitS;
  try {
    tetgen_volume(field, params);
    ADD_FAILURE() << "libtet 1.5.0 finished: the test mesh no longer exercises the time limit";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did not finish within 1 s"), std::string::npos)
        << e.what();
  }
  params.time_limit_s = 0;
  EXPECT_THROW(tetgen_volume(make_box(1, 1, 1), params), Error);
}

}  // namespace
}  // namespace fruitmesh
