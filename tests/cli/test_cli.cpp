// The command line as scripts see it: exit codes, one-line errors, --help and --version, the
// audit report on the YCB meshes, audit's repaired mesh and tetrahedra files, reconstruct's
// meshes, compare's figures against the truth, and every malformed file of tests/data/bad
// refused with exit code 2 and nothing written.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/png.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

using test::run_command;

std::string quoted(const std::filesystem::path& p) {
  std::string text = "'";
  text += p.string();
  text += '\'';
  return text;
}

/// Exactly one line on stderr, starting as docs/cli.md requires (exit codes).
void expect_one_line_error(const test::CommandResult& r, const std::string& context) {
  EXPECT_EQ(r.exit_code, 2) << context << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("fruitmesh: error: ", 0), 0u) << context << ": " << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << context << ": " << r.err;
}

TEST(Cli, HelpAndVersionExitZero) {
  for (const char* args : {"--help", "--version", "audit --help", "convert --help"}) {
    const auto r = run_command(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_FALSE(r.out.empty()) << args;
  }
}

TEST(Cli, UsageErrorsExitTwoWithOneLine) {
  for (const char* args : {"", "frobnicate", "audit", "audit a.ply --no-such-flag"}) {
    expect_one_line_error(run_command(args), args);
  }
}

TEST(CliAudit, ReportsYcbVolumesAndThePearsCoincidentVertices) {
  // The acceptance bound; the exact figure and a double sum differ by ~1e-13 on these meshes.
  constexpr double kRelTol = 1e-9;
  for (const auto& path : test::ycb_meshes()) {
    const auto r = run_command("audit --json " + quoted(path));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto json = nlohmann::json::parse(r.out);
    const double brute_cm3 = test::brute_force_volume_m3(read_mesh(path).mesh) * 1e6;
    EXPECT_NEAR(json["volume_cm3"]["exact"].get<double>(), brute_cm3, kRelTol * brute_cm3) << path;
    EXPECT_TRUE(json["closed"].get<bool>());
    EXPECT_TRUE(json["oriented"].get<bool>());
    EXPECT_EQ(json["genus"].get<int>(), 0);
    EXPECT_EQ(json["components"].get<int>(), 1);
    const bool is_pear = path.string().find("016_pear") != std::string::npos;
    // data/ycb/README.md: 016_pear has two pairs of coincident vertices; welded by
    // position they give 4 degenerate faces and 2 non-manifold edges.
    EXPECT_EQ(json["coincident_vertices"].get<int>(), is_pear ? 2 : 0) << path;
    EXPECT_EQ(json["welded"]["degenerate_faces"].get<int>(), is_pear ? 4 : 0) << path;
    EXPECT_EQ(json["welded"]["non_manifold_edges"].get<int>(), is_pear ? 2 : 0) << path;
  }
}

TEST(CliAudit, ReportsTetgensAbortAsAMissingFigureNotACrash) {
  // tests/data/volume/README.md: libtet 1.5.0 aborts on this closed convex hull.
  const auto mesh = test::source_dir() / "tests" / "data" / "volume" / "tetgen_abort_hull.ply";
  const auto r = run_command("audit --json " + quoted(mesh));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // the child's assertion message goes nowhere
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_TRUE(json["volume_cm3"]["tetgen"].is_null());
  EXPECT_NE(json["volume_unavailable"]["tetgen"].get<std::string>().find("TetGen aborted"),
            std::string::npos);
  EXPECT_GT(json["volume_cm3"]["exact"].get<double>(), 0);
  EXPECT_FALSE(json["self_intersecting"].get<bool>());
}

TEST(CliConvert, ConvertsBetweenFormatsAndWritesNothingOnFailure) {
  test::TempDir dir;
  const auto box = test::source_dir() / "meshes" / "box.ply";
  auto r = run_command("convert " + quoted(box) + " --out " + quoted(dir / "box.stl"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command("audit --json " + quoted(dir / "box.stl"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["volume_cm3"]["exact"].get<double>(), 72.0, 72.0 * 1e-6)
      << "binary STL holds float32 corners: 1e-6 relative covers their rounding";
  r = run_command("convert " + quoted(box) + " --as cloud --encoding ascii --out " +
                  quoted(dir / "box.xyz"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string xyz = test::read_text(dir / "box.xyz");
  EXPECT_EQ(std::count(xyz.begin(), xyz.end(), '\n'), 8);
  expect_one_line_error(run_command("convert " + quoted(box) + " --out " + quoted(dir / "x.las")),
                        "bad ext");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.las"));
}

TEST(CliEstimate, TheReadmeMainCommandPrintsVolumeAndWeightAndWritesAClosedMesh) {
  test::TempDir dir;
  const auto scans = test::source_dir() / "tests" / "data" / "scans";
  const auto r = run_command("estimate " + quoted(scans / "strawberry_0.35m.ply") + " --model " +
                             quoted(scans / "strawberry_method2.json") + " --mesh-out " +
                             quoted(dir / "hull.ply") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  // tests/data/scans/README.md: true mass 18.574 g, volume 19.551 cm^3. The set's method2
  // fit has a 4.4% mean error; 10% bounds this view's.
  constexpr double kTrueMassG = 18.574, kTrueVolumeCm3 = 19.551, kRelTol = 0.10;
  EXPECT_NEAR(json["weight_g"].get<double>(), kTrueMassG, kRelTol * kTrueMassG);
  EXPECT_NEAR(json["volume_cm3"].get<double>(), kTrueVolumeCm3, kRelTol * kTrueVolumeCm3);
  EXPECT_TRUE(json["watertight"].get<bool>());
  for (const char* key : {"depth_m", "z_plane_m", "aabb_m", "method", "points", "timings_ms"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  const auto audit =
      nlohmann::json::parse(run_command("audit --json " + quoted(dir / "hull.ply")).out);
  EXPECT_TRUE(audit["closed"].get<bool>() && audit["oriented"].get<bool>());
  EXPECT_NEAR(audit["volume_cm3"]["exact"].get<double>(), json["volume_cm3"].get<double>(),
              1e-9 * json["volume_cm3"].get<double>());
}

TEST(CliEstimate, BadInputWritesNoMesh) {
  test::TempDir dir;
  const auto flat = dir / "flat.xyz";
  std::string text;
  for (int i = 0; i < 400; ++i)
    text += std::to_string(0.001 * (i % 20)) + " " + std::to_string(0.001 * (i / 20)) + " 0.35\n";
  test::write_text(flat, text);
  const auto r =
      run_command("estimate " + quoted(flat) + " --mesh-out " + quoted(dir / "hull.ply"));
  expect_one_line_error(r, "table only");
  EXPECT_FALSE(std::filesystem::exists(dir / "hull.ply"));
  expect_one_line_error(run_command("estimate " + quoted(flat) + " --method mirror-nothing"),
                        "method");
}

/// Every file of the malformed corpus, through the subcommand that reads its kind.
TEST(BadInputCorpus, EveryFileExitsTwoWithOneLineAndWritesNothing) {
  const auto bad = test::source_dir() / "tests" / "data" / "bad";
  test::TempDir dir;
  // A good depth image and intrinsics to pair with the bad intrinsics and bad images.
  DepthImage depth;
  depth.intrinsics = test::pinhole(2, 2, 600, 600, 0.5, 0.5, 0.001);
  depth.pixels = {1000, 1000, 1000, 1000};
  write_depth_image(dir / "ok.png", dir / "ok.json", depth);

  std::istringstream cases(test::read_text(bad / "cases.csv"));
  std::string line;
  std::getline(cases, line);  // header
  int count = 0;
  while (std::getline(cases, line)) {
    std::istringstream fields(line);
    std::string file, reader, expect;
    std::getline(fields, file, ',');
    std::getline(fields, reader, ',');
    std::getline(fields, expect);
    const auto path = bad / file;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const auto out = dir / "out";
    std::filesystem::create_directories(out);
    std::vector<std::string> commands;
    if (reader == "mesh") {
      commands = {"audit --json " + quoted(path),
                  "convert " + quoted(path) + " --as mesh --out " + quoted(out / "o.ply")};
    } else if (reader == "cloud") {
      commands = {"convert " + quoted(path) + " --out " + quoted(out / "o.ply")};
    } else if (reader == "depth") {
      commands = {"convert " + quoted(path) + " --intrinsics " + quoted(dir / "ok.json") +
                  " --out " + quoted(out / "o.ply")};
    } else {
      ASSERT_EQ(reader, "intrinsics") << line;
      commands = {"convert " + quoted(dir / "ok.png") + " --intrinsics " + quoted(path) +
                  " --out " + quoted(out / "o.ply")};
    }
    for (const std::string& command : commands) {
      const auto r = run_command(command);
      expect_one_line_error(r, file);
      EXPECT_NE(r.err.find(expect), std::string::npos) << file << ": " << r.err;
      EXPECT_TRUE(r.out.empty()) << file;
      EXPECT_TRUE(std::filesystem::is_empty(out)) << file << " left a file behind";
    }
    ++count;
  }
  EXPECT_GE(count, 25) << "the corpus must hold at least 25 malformed files";
}

/// One synthetic strawberry seen from 0.35 m at rolls 0 and 45 degrees, rendered by `scan`
/// into DIR (seeded, so the same clouds every run): clouds/fruit01_h0.35_r000.ply and
/// clouds/fruit01_h0.35_r045.ply, and the truth mesh meshes/fruit01.ply.
void scan_one_strawberry(const std::filesystem::path& dir) {
  const auto r = run_command(
      "scan --synthetic strawberry --count 1 --seed 1 --heights 0.35 --rolls 0,45 --out " +
      quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

std::filesystem::path strawberry_view(const test::TempDir& dir, const std::string& roll) {
  return dir / "clouds" / ("fruit01_h0.35_r" + roll + ".ply");
}

/// The volume of a closed, oriented mesh file, cm^3, by the library.
double closed_mesh_volume_cm3(const std::filesystem::path& path) {
  const Mesh mesh = read_mesh(path).mesh;
  const MeshTopology topology = analyze_topology(mesh);
  EXPECT_TRUE(topology.closed && topology.oriented) << path;
  return signed_volume_m3(mesh) * 1e6;
}

/// The whitespace-separated fields of the line of a text table that starts with NAME.
std::vector<std::string> table_row(const std::string& text, const std::string& name) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(name + ' ', 0) != 0) continue;
    std::istringstream fields(line);
    std::vector<std::string> row;
    for (std::string field; fields >> field;) row.push_back(field);
    return row;
  }
  return {};
}

/// Whether TEXT, a fixed-point figure with an optional trailing '%', is VALUE rounded to the
/// decimals it shows.
::testing::AssertionResult printed_as(std::string text, double value) {
  if (!text.empty() && text.back() == '%') text.pop_back();
  const auto dot = text.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
  // Half a unit of the last digit shown, and a hair more: the text and the JSON figure come
  // from two runs, whose volumes may differ in their last bit.
  const double half_unit = 0.5 * std::pow(10.0, -decimals) * (1 + 1e-9);
  if (std::abs(std::stod(text) - value) <= half_unit) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "'" << text << "' is not " << value << " rounded to " << decimals << " decimals";
}

/// tests/data/frames: the reference strawberry (label 2) and pear (label 3) on a table.
struct Frame {
  std::filesystem::path dir = test::source_dir() / "tests" / "data" / "frames";
  // mirror-hull: the two fruit were dropped into a pile, where one may rest on the other, and
  // the default's columns reach down to the table under a fruit that does not (docs/pipeline.md,
  // section 6d); the mirror's contact with the plane is the lesser error there.
  std::string depth = quoted(dir / "two_fruit.png") + " --intrinsics " +
                      quoted(dir / "two_fruit_rs2.json") + " --method mirror-hull";
  std::string mask = quoted(dir / "two_fruit_labels.png");
};
// meshes/README.md's volumes. The chain's error on one view of each (mirror-hull, SR300 noise
// at 0.45 m) is within 20% for both fruit (the pear, a lying fruit the strawberry rules were
// not made for, measures +19%): the bound tells which fruit was measured, not how well.
constexpr double kStrawberryCm3 = 20.346, kPearCm3 = 203.337, kWhichFruitTol = 0.20;

TEST(CliEstimateFrame, AMaskAndLabelMeasureThatFruitAndReportTheOther) {
  const Frame f;
  for (const auto& [label, truth] : {std::pair{2, kStrawberryCm3}, std::pair{3, kPearCm3}}) {
    const auto r = run_command("estimate " + f.depth + " --mask " + f.mask + " --label " +
                               std::to_string(label) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["volume_cm3"].get<double>(), truth, kWhichFruitTol * truth) << label;
    EXPECT_EQ(j["other_objects"]["count"].get<int>(), 1) << label;
    EXPECT_EQ(j["bbox_px"].size(), 4u);
  }
}

TEST(CliEstimateFrame, AllMeasuresEveryObjectAndARegionPicksOne) {
  const Frame f;
  test::TempDir dir;
  const auto r =
      run_command("estimate " + f.depth + " --rgb " + quoted(f.dir / "two_fruit_rgb.png") +
                  " --all --json --mesh-out " + quoted(dir / "fruit_{id}.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["fruits"].size(), 2u);
  const auto& pear = j["fruits"][0];  // largest first
  const auto& strawberry = j["fruits"][1];
  EXPECT_EQ(pear["id"].get<int>(), 0);
  EXPECT_NEAR(pear["volume_cm3"].get<double>(), kPearCm3, kWhichFruitTol * kPearCm3);
  EXPECT_NEAR(strawberry["volume_cm3"].get<double>(), kStrawberryCm3,
              kWhichFruitTol * kStrawberryCm3);
  for (int id : {0, 1}) {
    const auto mesh = dir / ("fruit_" + std::to_string(id) + ".ply");
    EXPECT_NEAR(closed_mesh_volume_cm3(mesh), j["fruits"][id]["volume_cm3"].get<double>(), 1e-6);
  }
  // The strawberry's own pixel box as a region measures it alone, as --all did, but for the
  // plane: --all fits it on the frame's grid of every 4th pixel, one fruit on the whole cloud,
  // and the two planes' small difference moves where the fruit's base is cut (0.12% here).
  constexpr double kPlaneSampleTol = 0.005;
  const auto& box = strawberry["bbox_px"];
  const std::string roi =
      std::to_string(box[0].get<int>()) + "," + std::to_string(box[1].get<int>()) + "," +
      std::to_string(box[2].get<int>()) + "," + std::to_string(box[3].get<int>());
  const auto one = run_command("estimate " + f.depth + " --roi " + roi + " --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NEAR(nlohmann::json::parse(one.out)["volume_cm3"].get<double>(),
              strawberry["volume_cm3"].get<double>(),
              kPlaneSampleTol * strawberry["volume_cm3"].get<double>());
}

/// A sphere hanging in front of the camera with nothing behind it: the exact cap a 640x480
/// camera (f = 475 px) sees, as an XYZ cloud.
std::string hanging_sphere_xyz(const Vec3& centre, double r) {
  std::string text;
  char line[96];
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Vec3 d = Vec3((u - 319.5) / 475, (v - 239.5) / 475, 1.0).normalized();
      const double b = d.dot(centre), disc = b * b - centre.squaredNorm() + r * r;
      if (disc < 0) continue;
      const Vec3 p = (b - std::sqrt(disc)) * d;
      std::snprintf(line, sizeof line, "%.9f %.9f %.9f\n", p.x(), p.y(), p.z());
      text += line;
    }
  }
  return text;
}

TEST(CliEstimate, AFruitWithNoTableIsCompletedAboutItsSilhouette) {
  test::TempDir dir;
  constexpr double r = 0.018;
  test::write_text(dir / "hanging.xyz", hanging_sphere_xyz(Vec3(0.01, -0.005, 0.3), r));
  const double truth = 4.0 / 3.0 * std::numbers::pi * r * r * r * 1e6;
  // The default chain on an exact cap: thinning (0.5%) and the outlier filter, which on
  // noise-free data takes the one-pixel rim ring (docs/pipeline.md, section 3), shrink it:
  // measured -2.6%; the library's analytic test without them holds 2%.
  constexpr double kNoTableRelTol = 0.04;
  for (const char* support : {"", " --support none"}) {
    const auto r_json =
        run_command("estimate " + quoted(dir / "hanging.xyz") + support + " --json");
    ASSERT_EQ(r_json.exit_code, 0) << r_json.err;
    const auto j = nlohmann::json::parse(r_json.out);
    EXPECT_EQ(j["support"], "none") << support;
    EXPECT_TRUE(j["z_plane_m"].is_null());
    EXPECT_EQ(j["completion"]["plane"], "silhouette");
    EXPECT_NEAR(j["volume_cm3"].get<double>(), truth, kNoTableRelTol * truth) << support;
  }
  expect_one_line_error(run_command("estimate " + quoted(dir / "hanging.xyz") + " --support table"),
                        "table");
  expect_one_line_error(
      run_command("estimate " + quoted(dir / "hanging.xyz") + " --method heightfield"),
      "heightfield");
  expect_one_line_error(run_command("estimate " + quoted(dir / "hanging.xyz") + " --support air"),
                        "bad support");
  const auto rec = run_command("reconstruct " + quoted(dir / "hanging.xyz") +
                               " --support none --json --out " + quoted(dir / "h.ply"));
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  EXPECT_NEAR(closed_mesh_volume_cm3(dir / "h.ply"), truth, kNoTableRelTol * truth);
}

TEST(CliEstimateFrame, BadRegionsMasksAndLabelsExitTwoAndWriteNothing) {
  const Frame f;
  test::TempDir dir;
  test::write_text(dir / "small.png", [] {
    PngImage tiny{.width = 2, .height = 2, .channels = 1, .bit_depth = 8, .bytes = {0, 2, 2, 0}};
    return encode_png(tiny);
  }());
  const std::string out = " --mesh-out " + quoted(dir / "m.ply");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"roi outside", f.depth + " --roi 600,400,700,480"},
      {"roi empty", f.depth + " --roi 10,10,10,20"},
      {"roi not numbers", f.depth + " --roi a,b,c,d"},
      {"roi on bare table", f.depth + " --roi 0,0,20,20"},
      {"mask of another size", f.depth + " --mask " + quoted(dir / "small.png")},
      {"label not there", f.depth + " --mask " + f.mask + " --label 9"},
      {"label without mask", f.depth + " --label 2"},
      {"all with a region", f.depth + " --all --roi 0,0,100,100"},
      {"all without {id}", f.depth + " --all"},
      {"rgb on a cloud", quoted(test::source_dir() / "tests/data/scans/strawberry_0.35m.ply") +
                             " --rgb " + quoted(f.dir / "two_fruit_rgb.png")},
  };
  for (const auto& [what, args] : cases) {
    expect_one_line_error(run_command("estimate " + args + out), what);
    EXPECT_FALSE(std::filesystem::exists(dir / "m.ply")) << what;
  }
}

TEST(CliReconstruct, EachFastStrategyWritesTheClosedMeshWhoseVolumeItPrints) {
  test::TempDir dir;
  ASSERT_NO_FATAL_FAILURE(scan_one_strawberry(dir.path()));
  const auto view = strawberry_view(dir, "000");
  const double truth_cm3 = closed_mesh_volume_cm3(dir / "meshes" / "fruit01.ply");
  // docs/strategies.md, 420 views: after the mirror completion the hull and the alpha shape
  // are 3-4% low (sd 4.5%), on the observed points alone 44-46% low (sd 5.5%). The bands are
  // about three sd around those biases: outside them the completion or the fruit was lost.
  constexpr double kCompletedMin = 0.85, kCompletedMax = 1.15;
  constexpr double kObservedMin = 0.35, kObservedMax = 0.75;
  // The file holds binary doubles, so its volume is the printed one up to the rigid move into
  // the camera frame (~1e-15 relative); 1e-9 is the audit's acceptance bound.
  constexpr double kVolumeRelTol = 1e-9;
  for (const std::string method : {"hull", "alpha"}) {
    for (const std::string complete : {"mirror", "none"}) {
      const std::string context = method + " --complete " + complete;
      const auto out = dir / (method + "_" + complete + ".ply");
      const auto r = run_command("reconstruct " + quoted(view) + " --method " + method +
                                 " --complete " + complete + " --out " + quoted(out) + " --json");
      ASSERT_EQ(r.exit_code, 0) << context << ": " << r.err;
      EXPECT_TRUE(r.err.empty()) << context << ": " << r.err;
      const auto json = nlohmann::json::parse(r.out);
      EXPECT_EQ(json["method"].get<std::string>(), method);
      EXPECT_EQ(json["complete"].get<std::string>(), complete);
      EXPECT_TRUE(json["watertight"].get<bool>()) << context;

      const Mesh mesh = read_mesh(out).mesh;
      const MeshTopology topology = analyze_topology(mesh);
      EXPECT_TRUE(topology.closed) << context;
      EXPECT_TRUE(topology.manifold) << context;
      EXPECT_TRUE(topology.oriented) << context;
      EXPECT_EQ(topology.components, 1u) << context;
      EXPECT_EQ(topology.genus, 0) << context;
      EXPECT_EQ(weld_coincident_vertices(mesh).merged_vertices, 0u) << context;
      EXPECT_EQ(json["vertices"].get<std::size_t>(), mesh.num_vertices()) << context;
      EXPECT_EQ(json["faces"].get<std::size_t>(), mesh.num_faces()) << context;
      const double printed_cm3 = json["volume_cm3"].get<double>();
      // Positive: the faces point outward.
      EXPECT_NEAR(signed_volume_m3(mesh) * 1e6, printed_cm3, kVolumeRelTol * printed_cm3)
          << context;
      const double ratio = printed_cm3 / truth_cm3;
      if (complete == "mirror") {
        EXPECT_TRUE(ratio > kCompletedMin && ratio < kCompletedMax) << context << ": " << ratio;
      } else {
        EXPECT_TRUE(ratio > kObservedMin && ratio < kObservedMax) << context << ": " << ratio;
      }
    }
  }
  // The heightfield needs no completion (the table closes it) and takes none by default;
  // docs/strategies.md measures it 10% high with a 3.2% sd, so 0.95-1.25 is about three sd.
  {
    constexpr double kHeightfieldMin = 0.95, kHeightfieldMax = 1.25;
    const auto out = dir / "heightfield.ply";
    const auto r = run_command("reconstruct " + quoted(view) + " --method heightfield --out " +
                               quoted(out) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto json = nlohmann::json::parse(r.out);
    EXPECT_EQ(json["complete"].get<std::string>(), "none");
    const Mesh mesh = read_mesh(out).mesh;
    const MeshTopology topology = analyze_topology(mesh);
    EXPECT_TRUE(topology.closed && topology.manifold && topology.oriented);
    const double printed_cm3 = json["volume_cm3"].get<double>();
    EXPECT_NEAR(signed_volume_m3(mesh) * 1e6, printed_cm3, kVolumeRelTol * printed_cm3);
    const double ratio = printed_cm3 / truth_cm3;
    EXPECT_TRUE(ratio > kHeightfieldMin && ratio < kHeightfieldMax) << ratio;
  }
  // The defaults (mirror completion, hull) on the view's depth image, as text.
  const auto png = dir / "depth" / "fruit01_h0.35_r000.png";
  const auto r = run_command("reconstruct " + quoted(png) + " --out " + quoted(dir / "d.off"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mirror-hull, volume "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("watertight yes"), std::string::npos) << r.out;
  const MeshTopology topology = analyze_topology(read_mesh(dir / "d.off").mesh);
  EXPECT_TRUE(topology.closed && topology.manifold && topology.oriented);
}

TEST(CliReconstruct, BadMethodOrInputExitsTwoWithOneLineAndWritesNothing) {
  test::TempDir dir;
  ASSERT_NO_FATAL_FAILURE(scan_one_strawberry(dir.path()));
  const std::string view = quoted(strawberry_view(dir, "000"));
  const auto out_dir = dir / "out";
  std::filesystem::create_directories(out_dir);
  const std::string out = " --out " + quoted(out_dir / "mesh.ply");
  test::write_text(dir / "empty.ply", "");
  test::write_text(dir / "no_points.ply",
                   "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"bad method", "reconstruct " + view + " --method marching-cubes" + out},
      {"bad completion", "reconstruct " + view + " --complete half" + out},
      {"heightfield mirrored",
       "reconstruct " + view + " --method heightfield --complete mirror" + out},
      {"missing input", "reconstruct " + quoted(dir / "absent.ply") + out},
      {"empty input", "reconstruct " + quoted(dir / "empty.ply") + out},
      {"no points", "reconstruct " + quoted(dir / "no_points.ply") + out},
      {"bad extension", "reconstruct " + view + " --out " + quoted(out_dir / "mesh.xyz")},
  };
  for (const auto& [name, command] : cases) {
    const auto r = run_command(command);
    expect_one_line_error(r, name);
    EXPECT_TRUE(r.out.empty()) << name;
    EXPECT_TRUE(std::filesystem::is_empty(out_dir)) << name << " left a file behind";
  }
}

TEST(CliCompare, OneViewGivesEachMethodsVolumeAndItsErrorAgainstTheTruthMesh) {
  test::TempDir dir;
  ASSERT_NO_FATAL_FAILURE(scan_one_strawberry(dir.path()));
  const std::string view = quoted(strawberry_view(dir, "000"));
  const auto truth_mesh = dir / "meshes" / "fruit01.ply";
  const double truth_cm3 = closed_mesh_volume_cm3(truth_mesh);
  const std::vector<std::string> methods = {"mirror-hull", "hull", "heightfield", "mirror-alpha"};
  const std::string command = "compare " + view +
                              " --methods mirror-hull,hull,heightfield,mirror-alpha --truth-mesh " +
                              quoted(truth_mesh);
  const auto r = run_command(command + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(json["truth_volume_cm3"].get<double>(), truth_cm3);
  ASSERT_EQ(json["strategies"].size(), methods.size());
  // JSON doubles round-trip, so the only difference from (v - t) / t is the command's
  // rounding of v / t - 1: a few 1e-17 on errors of order 0.1.
  constexpr double kRelErrorTol = 1e-15;
  std::map<std::string, nlohmann::json> rows;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const auto& row = json["strategies"][i];
    EXPECT_EQ(row["method"].get<std::string>(), methods[i]);
    ASSERT_EQ(row["status"].get<std::string>(), "ok") << row.dump();
    const double volume = row["volume_cm3"].get<double>();
    EXPECT_GT(volume, 0) << methods[i];
    EXPECT_NEAR(row["rel_error"].get<double>(), (volume - truth_cm3) / truth_cm3, kRelErrorTol)
        << methods[i];
    EXPECT_TRUE(row["watertight"].get<bool>()) << methods[i];
    EXPECT_GT(row["vertices"].get<std::size_t>(), 0u) << methods[i];
    EXPECT_GE(row["ms"].get<double>(), 0.0) << methods[i];
    rows[methods[i]] = row;
  }

  // The text table shows the same figures, each rounded to the digits it prints.
  const auto text = run_command(command);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const std::string& method : methods) {
    const auto fields = table_row(text.out, method);
    ASSERT_GE(fields.size(), 6u) << method << " missing from:\n" << text.out;
    const double volume = rows[method]["volume_cm3"].get<double>();
    EXPECT_TRUE(printed_as(fields[1], volume)) << method;
    EXPECT_TRUE(printed_as(fields[2], 100 * (volume - truth_cm3) / truth_cm3)) << method;
    EXPECT_EQ(fields[3], "yes") << method;
    EXPECT_EQ(fields[4], std::to_string(rows[method]["vertices"].get<std::size_t>())) << method;
  }

  // Without a truth there is no error to give.
  const auto unknown = run_command("compare " + view + " --methods mirror-hull,heightfield --json");
  ASSERT_EQ(unknown.exit_code, 0) << unknown.err;
  const auto unknown_json = nlohmann::json::parse(unknown.out);
  EXPECT_TRUE(unknown_json["truth_volume_cm3"].is_null());
  ASSERT_EQ(unknown_json["strategies"].size(), 2u);
  for (const auto& row : unknown_json["strategies"]) {
    EXPECT_TRUE(row["rel_error"].is_null()) << row.dump();
    EXPECT_GT(row["volume_cm3"].get<double>(), 0) << row.dump();
  }
}

TEST(CliCompare, OnAManifestBiasAndSpreadAreThoseOfThePerSampleErrors) {
  test::TempDir dir;
  ASSERT_NO_FATAL_FAILURE(scan_one_strawberry(dir.path()));
  const double truth_cm3 = closed_mesh_volume_cm3(dir / "meshes" / "fruit01.ply");
  // Row 0 states the truth; row 1 (the other view) 10% less, so that errors taken against
  // the wrong row's volume would show; row 2 repeats view 0 with no volume: done, but with no
  // error to count.
  const std::array<double, 2> stated_cm3 = {truth_cm3, 0.9 * truth_cm3};
  char volumes[2][32];
  for (int i = 0; i < 2; ++i) std::snprintf(volumes[i], sizeof volumes[i], "%.17g", stated_cm3[i]);
  test::write_text(dir / "compare.csv", std::string("file,mass_g,volume_cm3\n") +
                                            "clouds/fruit01_h0.35_r000.ply,19.8," + volumes[0] +
                                            "\nclouds/fruit01_h0.35_r045.ply,19.8," + volumes[1] +
                                            "\nclouds/fruit01_h0.35_r000.ply,19.8,\n");
  const std::string methods = " --methods mirror-hull,hull,heightfield";

  // Each view on its own gives the per-sample volumes and vertex counts.
  std::map<std::string, std::array<double, 2>> volume;
  std::map<std::string, std::array<double, 2>> vertices;
  for (int i = 0; i < 2; ++i) {
    const auto r = run_command("compare " + quoted(strawberry_view(dir, i == 0 ? "000" : "045")) +
                               methods + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto json = nlohmann::json::parse(r.out);
    for (const auto& row : json["strategies"]) {
      ASSERT_EQ(row["status"].get<std::string>(), "ok") << row.dump();
      volume[row["method"].get<std::string>()][i] = row["volume_cm3"].get<double>();
      vertices[row["method"].get<std::string>()][i] = row["vertices"].get<double>();
    }
  }
  ASSERT_EQ(volume.size(), 3u);

  const auto r =
      run_command("compare " + quoted(dir / "compare.csv") + methods + " --jobs 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["samples"].get<int>(), 3);
  EXPECT_EQ(json["truth"].get<std::string>(), "manifest volume_cm3");
  ASSERT_EQ(json["strategies"].size(), 3u);
  // The manifest run and the single views are separate runs whose volumes may differ in
  // their last bit (~1e-16 relative); the errors are of order 0.1.
  constexpr double kStatTol = 1e-12;
  std::map<std::string, std::array<double, 3>> expected;  // bias, spread, mean |error|
  for (const auto& row : json["strategies"]) {
    const std::string method = row["method"].get<std::string>();
    ASSERT_EQ(volume.count(method), 1u) << method;
    const std::array<double, 2> errors = {volume[method][0] / stated_cm3[0] - 1,
                                          volume[method][1] / stated_cm3[1] - 1};
    const double bias = (errors[0] + errors[1]) / 2;
    // The sample standard deviation of two values: |a - b| / sqrt(2).
    const double spread = std::abs(errors[0] - errors[1]) / std::sqrt(2.0);
    const double mean_abs = (std::abs(errors[0]) + std::abs(errors[1])) / 2;
    expected[method] = {bias, spread, mean_abs};
    EXPECT_EQ(row["samples"].get<int>(), 3) << method;
    EXPECT_EQ(row["ok"].get<int>(), 3) << method;
    EXPECT_EQ(row["watertight"].get<int>(), 3) << method;
    EXPECT_DOUBLE_EQ(row["watertight_rate"].get<double>(), 1.0) << method;
    EXPECT_EQ(row["with_truth"].get<int>(), 2) << method;
    EXPECT_NEAR(row["bias"].get<double>(), bias, kStatTol) << method;
    EXPECT_NEAR(row["spread"].get<double>(), spread, kStatTol) << method;
    EXPECT_NEAR(row["mean_abs_rel_error"].get<double>(), mean_abs, kStatTol) << method;
    EXPECT_DOUBLE_EQ(row["mean_vertices"].get<double>(),
                     (2 * vertices[method][0] + vertices[method][1]) / 3)
        << method;
    EXPECT_GE(row["median_ms"].get<double>(), 0.0) << method;
    EXPECT_TRUE(row["failures"].empty()) << method;
  }

  const auto text = run_command("compare " + quoted(dir / "compare.csv") + methods);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const auto& [method, stats] : expected) {
    const auto fields = table_row(text.out, method);
    ASSERT_EQ(fields.size(), 8u) << method << " missing from:\n" << text.out;
    EXPECT_EQ(fields[1], "3") << method;
    EXPECT_EQ(fields[2], "100.0%") << method;
    EXPECT_TRUE(printed_as(fields[3], 100 * stats[0])) << method;
    EXPECT_TRUE(printed_as(fields[4], 100 * stats[1])) << method;
    EXPECT_TRUE(printed_as(fields[5], 100 * stats[2])) << method;
    EXPECT_EQ(fields[7], "0") << method;
  }
}

/// A cube of side 2^-5 m as OFF text, outward triangles; its volume, 2^-15 m^3 =
/// 30.517578125 cm^3, is exact in binary. DIRTY duplicates vertex 0 as vertex 8 and gives the
/// copy to faces 4 and 5 (by index the cube is then open along the copy's edges), and adds
/// the zero-area face (1, 8, 0), which repeats a vertex once 8 is welded to 0, as the YCB
/// pear's faces do. FLIP reverses face 6.
std::string cube_off(bool dirty, bool flip) {
  constexpr double kSide = 0.03125;
  std::vector<std::array<double, 3>> vertices = {
      {0, 0, 0},     {kSide, 0, 0},     {kSide, kSide, 0},     {0, kSide, 0},
      {0, 0, kSide}, {kSide, 0, kSide}, {kSide, kSide, kSide}, {0, kSide, kSide}};
  std::vector<std::array<int, 3>> faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                           {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                           {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  if (dirty) {
    vertices.push_back(vertices[0]);
    for (const int f : {4, 5}) std::replace(faces[f].begin(), faces[f].end(), 0, 8);
    faces.push_back({1, 8, 0});
  }
  if (flip) std::swap(faces[6][1], faces[6][2]);
  std::ostringstream off;
  off.precision(17);
  off << "OFF\n" << vertices.size() << ' ' << faces.size() << " 0\n";
  for (const auto& v : vertices) off << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
  for (const auto& f : faces) off << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return off.str();
}

/// `audit --json ARGS` on a coarse ray grid: the ray figure is not under test here, and the
/// default grid of 1024 x 1024 rays would be most of each run's time.
std::string audit_json(const std::string& args) {
  return "audit --json --ray-resolution 64 " + args;
}

TEST(CliAudit, RepairWeldsTheCopyDropsTheDegenerateFaceAndKeepsTheExactVolume) {
  test::TempDir dir;
  test::write_text(dir / "clean.off", cube_off(false, false));
  const auto clean = run_command(audit_json(quoted(dir / "clean.off")));
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  const double clean_cm3 = nlohmann::json::parse(clean.out)["volume_cm3"]["exact"].get<double>();
  EXPECT_DOUBLE_EQ(clean_cm3, 30.517578125) << "power-of-two corners: every term is exact";
  // Repair moves no vertex and drops a zero-area face only, so the exact sum is unchanged; the
  // PLY it writes holds doubles. 1e-12 leaves room for nothing but a rounding in the writer.
  constexpr double kSameVolumeRelTol = 1e-12;

  using Changes = std::vector<std::pair<std::string, std::size_t>>;
  const std::vector<std::tuple<std::string, bool, Changes>> cases = {
      {"duplicate vertex, degenerate face", false, {{"weld", 1}, {"degenerate_faces", 1}}},
      {"and a reversed face", true, {{"weld", 1}, {"degenerate_faces", 1}, {"faces_flipped", 1}}},
  };
  int index = 0;
  for (const auto& [name, flip, expected_changes] : cases) {
    const auto dirty = dir / ("dirty" + std::to_string(index) + ".off");
    const auto repaired = dir / ("repaired" + std::to_string(index) + ".ply");
    ++index;
    test::write_text(dirty, cube_off(true, flip));
    const auto r = run_command(audit_json(quoted(dirty) + " --repair " + quoted(repaired)));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const auto json = nlohmann::json::parse(r.out);
    EXPECT_FALSE(json["closed"].get<bool>()) << name << ": by index the copy opens the cube";
    EXPECT_EQ(json["coincident_vertices"].get<int>(), 1) << name;
    EXPECT_EQ(json["welded"]["degenerate_faces"].get<int>(), 1) << name;
    Changes changes;
    for (const auto& c : json["repair"]["changes"]) {
      changes.emplace_back(c["kind"].get<std::string>(), c["count"].get<std::size_t>());
      EXPECT_FALSE(c["description"].get<std::string>().empty()) << name;
    }
    EXPECT_EQ(changes, expected_changes) << name << ": " << json["repair"].dump();
    EXPECT_EQ(json["repair"]["holes_left"].get<int>(), 0) << name;
    const auto& result = json["repair"]["result"];
    EXPECT_TRUE(result["closed"].get<bool>() && result["manifold"].get<bool>() &&
                result["oriented"].get<bool>())
        << name << ": " << result.dump();

    // The file itself, read back by the library and audited again.
    const Mesh mesh = read_mesh(repaired).mesh;
    const MeshTopology topology = analyze_topology(mesh);
    EXPECT_TRUE(topology.closed && topology.manifold && topology.oriented) << name;
    EXPECT_EQ(topology.genus, 0) << name;
    EXPECT_EQ(mesh.num_vertices(), 8u) << name;
    EXPECT_EQ(mesh.num_faces(), 12u) << name;
    const auto again = run_command(audit_json(quoted(repaired)));
    ASSERT_EQ(again.exit_code, 0) << name << ": " << again.err;
    const double repaired_cm3 =
        nlohmann::json::parse(again.out)["volume_cm3"]["exact"].get<double>();
    EXPECT_NEAR(repaired_cm3, clean_cm3, kSameVolumeRelTol * clean_cm3) << name;
    EXPECT_NEAR(test::brute_force_volume_m3(mesh) * 1e6, clean_cm3, kSameVolumeRelTol * clean_cm3)
        << name;
  }
}

/// TetGen's tetrahedra as a --tets-out file holds them: nodes (metres), 0-based corners.
struct TetFile {
  std::vector<Vec3> nodes;
  std::vector<std::array<std::size_t, 4>> tets;
};

/// MEDIT .mesh: Vertices (x y z ref), Tetrahedra (four 1-based corners and a ref), End.
void read_medit(const std::filesystem::path& path, TetFile& file) {
  std::istringstream in(test::read_text(path));
  std::string word;
  int value = 0;
  ASSERT_TRUE(in >> word >> value && word == "MeshVersionFormatted") << word;
  ASSERT_TRUE(in >> word >> value && word == "Dimension" && value == 3) << word;
  while (in >> word && word != "End") {
    std::size_t count = 0;
    ASSERT_TRUE(in >> count) << word;
    if (word == "Vertices") {
      file.nodes.resize(count);
      for (Vec3& p : file.nodes) ASSERT_TRUE(in >> p.x() >> p.y() >> p.z() >> value);
    } else {
      ASSERT_EQ(word, "Tetrahedra") << "unexpected MEDIT section";
      file.tets.resize(count);
      for (auto& t : file.tets) {
        for (std::size_t& corner : t) {
          ASSERT_TRUE(in >> corner);
          ASSERT_GE(corner, 1u) << "MEDIT corners count from 1";
          --corner;
        }
        ASSERT_TRUE(in >> value);
      }
    }
  }
  ASSERT_EQ(word, "End");
}

/// Legacy ASCII VTK unstructured grid: POINTS, CELLS of "4 a b c d", CELL_TYPES all 10.
void read_vtk(const std::filesystem::path& path, TetFile& file) {
  std::istringstream in(test::read_text(path));
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("# vtk DataFile Version ", 0), 0u) << line;
  std::getline(in, line);  // the title
  std::getline(in, line);
  ASSERT_EQ(line, "ASCII");
  std::getline(in, line);
  ASSERT_EQ(line, "DATASET UNSTRUCTURED_GRID");
  std::string word, type;
  std::size_t count = 0, size = 0;
  ASSERT_TRUE(in >> word >> count >> type && word == "POINTS") << word;
  file.nodes.resize(count);
  for (Vec3& p : file.nodes) ASSERT_TRUE(in >> p.x() >> p.y() >> p.z());
  ASSERT_TRUE(in >> word >> count >> size && word == "CELLS") << word;
  ASSERT_EQ(size, 5 * count);
  file.tets.resize(count);
  for (auto& t : file.tets) {
    std::size_t corners = 0;
    ASSERT_TRUE(in >> corners >> t[0] >> t[1] >> t[2] >> t[3]);
    ASSERT_EQ(corners, 4u);
  }
  ASSERT_TRUE(in >> word >> count && word == "CELL_TYPES") << word;
  ASSERT_EQ(count, file.tets.size());
  constexpr int kVtkTetra = 10;
  for (std::size_t i = 0; i < count; ++i) {
    int cell_type = 0;
    ASSERT_TRUE(in >> cell_type);
    ASSERT_EQ(cell_type, kVtkTetra);
  }
  EXPECT_FALSE(in >> word) << "trailing '" << word << "'";
}

TEST(CliAudit, TetsOutWritesMeditAndVtkTetrahedraThatSumToTheExactVolume) {
  test::TempDir dir;
  // 162 vertices, 320 faces: curved, and small enough for TetGen to take milliseconds.
  const Mesh ellipsoid = make_ellipsoid(0.035, 0.025, 0.02, 2);
  write_mesh(dir / "ellipsoid.ply", ellipsoid);
  // TetGen's tetrahedra tile the closed surface, so in exact arithmetic they sum to its
  // volume. The file gives every coordinate to 17 digits (a double round-trips), which leaves
  // the double sum of ~1e3 terms and TetGen's Steiner points, on the surface to its rounding
  // only: ~1e-13 in all. 1e-9 is the audit's acceptance bound for a volume.
  constexpr double kTetSumRelTol = 1e-9;
  for (const std::string name : {"tets.mesh", "tets.vtk"}) {
    const auto out = dir / name;
    const auto r =
        run_command(audit_json(quoted(dir / "ellipsoid.ply") + " --tets-out " + quoted(out)));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const auto json = nlohmann::json::parse(r.out);
    EXPECT_EQ(json["tets_out"].get<std::string>(), out.string());
    const double exact_cm3 = json["volume_cm3"]["exact"].get<double>();
    EXPECT_NEAR(exact_cm3, signed_volume_m3(ellipsoid) * 1e6, kTetSumRelTol * exact_cm3);

    TetFile file;
    if (name == "tets.mesh") {
      ASSERT_NO_FATAL_FAILURE(read_medit(out, file)) << name;
    } else {
      ASSERT_NO_FATAL_FAILURE(read_vtk(out, file)) << name;
    }
    EXPECT_EQ(file.nodes.size(), json["tetgen"]["nodes"].get<std::size_t>()) << name;
    EXPECT_EQ(file.tets.size(), json["tetgen"]["tets"].get<std::size_t>()) << name;
    ASSERT_GT(file.tets.size(), 0u) << name;
    double sum_m3 = 0;
    std::size_t positive = 0, negative = 0;
    for (const auto& t : file.tets) {
      for (const std::size_t corner : t) ASSERT_LT(corner, file.nodes.size()) << name;
      const Vec3& a = file.nodes[t[0]];
      const double six_v =
          (file.nodes[t[1]] - a).dot((file.nodes[t[2]] - a).cross(file.nodes[t[3]] - a));
      positive += six_v > 0 ? 1 : 0;
      negative += six_v < 0 ? 1 : 0;
      sum_m3 += six_v / 6;
    }
    // One orientation for all and none flat: a tiling, not a soup.
    EXPECT_TRUE(positive == file.tets.size() || negative == file.tets.size())
        << name << ": " << positive << " positive, " << negative << " negative of "
        << file.tets.size();
    EXPECT_NEAR(std::abs(sum_m3) * 1e6, exact_cm3, kTetSumRelTol * exact_cm3) << name;
  }
}

TEST(CliAudit, TetsOutAndRepairRefuseBadRequestsAndWriteNothing) {
  test::TempDir dir;
  test::write_text(dir / "clean.off", cube_off(false, false));
  test::write_text(dir / "dirty.off", cube_off(true, false));
  const auto out_dir = dir / "out";
  std::filesystem::create_directories(out_dir);
  const std::string clean = quoted(dir / "clean.off"), dirty = quoted(dir / "dirty.off");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"tets extension", audit_json(clean) + " --tets-out " + quoted(out_dir / "tets.obj")},
      // The open input has no tetrahedra; the repair alone would succeed, yet is not written.
      {"open mesh", audit_json(dirty) + " --tets-out " + quoted(out_dir / "tets.mesh") +
                        " --repair " + quoted(out_dir / "repaired.ply")},
      {"repair extension", audit_json(dirty) + " --repair " + quoted(out_dir / "repaired.xyz")},
  };
  for (const auto& [name, command] : cases) {
    const auto r = run_command(command);
    expect_one_line_error(r, name);
    EXPECT_TRUE(r.out.empty()) << name;
    EXPECT_TRUE(std::filesystem::is_empty(out_dir)) << name << " left a file behind";
  }
}

}  // namespace
}  // namespace fruitmesh
