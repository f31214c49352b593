// Batch runs: a failing sample is a row with its error while the others go on, in one thread
// or several, and depth-PNG views load through their sidecar intrinsics.

#include <gtest/gtest.h>

#include "analytic_scan.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/pipeline/batch.hpp"
#include "fruitmesh/weight/calibration.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

TEST(Batch, AFailedSampleIsARowAndTheRunGoesOn) {
  test::TempDir dir;
  write_cloud(dir / "good.ply", test::analytic_scan({}));
  test::write_text(dir / "broken.ply", "ply\nformat ascii 1.0\nelement vertex 9\n");
  test::write_text(dir / "m.csv",
                   "file,mass_g,fruit_id\ngood.ply,17,a\nbroken.ply,17,b\nmissing.ply,17,c\n");
  const Manifest manifest = read_manifest(dir / "m.csv");
  std::vector<std::filesystem::path> files;
  for (const ManifestRow& row : manifest.rows) files.push_back(row.file);
  for (int jobs : {1, 2}) {
    std::size_t progress_calls = 0;
    const auto outcomes = run_batch(files, {.estimate = {}, .jobs = jobs},
                                    [&](std::size_t, std::size_t) { ++progress_calls; });
    ASSERT_EQ(outcomes.size(), 3u);
    EXPECT_TRUE(outcomes[0].ok) << outcomes[0].error;
    EXPECT_FALSE(outcomes[1].ok);
    EXPECT_NE(outcomes[1].error.find("broken.ply"), std::string::npos) << outcomes[1].error;
    EXPECT_FALSE(outcomes[2].ok);
    EXPECT_EQ(progress_calls, 3u);
    const CsvTable table = batch_results_table(manifest, outcomes);
    EXPECT_EQ(table.rows[0][table.column("status")], "ok");
    EXPECT_EQ(table.rows[1][table.column("status")], "error");
    const CalibrationSet set = calibration_set_from_results(table, "results");
    EXPECT_EQ(set.features.size(), 1u);
    EXPECT_EQ(set.skipped_errors, 2u);
  }
}

TEST(Batch, AllObjectsGivesOneRowPerObject) {
  test::TempDir dir;
  // Two analytic fruit 60 mm apart on one table: the left one's scan with the right one's
  // fruit points added (table points lie at z = table_z exactly).
  test::AnalyticScene left, right;
  left.centre_offset_m = Vec3(-0.03, 0, 0);
  right.centre_offset_m = Vec3(0.03, 0, 0);
  right.semi_axes_m = Vec3(0.012, 0.012, 0.012);
  PointCloud both = test::analytic_scan(left);
  for (const Vec3& p : test::analytic_scan(right).points) {
    if (p.z() < right.table_z_m - 1e-9) both.points.push_back(p);
  }
  write_cloud(dir / "two.ply", both);
  test::write_text(dir / "broken.ply", "ply\nformat ascii 1.0\nelement vertex 9\n");
  test::write_text(dir / "m.csv", "file,mass_g\ntwo.ply,30\nbroken.ply,17\n");
  const Manifest manifest = read_manifest(dir / "m.csv");
  BatchParams params;
  params.all_objects = true;
  const auto outcomes = run_batch({manifest.rows[0].file, manifest.rows[1].file}, params);
  ASSERT_TRUE(outcomes[0].ok) << outcomes[0].error;
  EXPECT_GE(outcomes[0].objects.size(), 2u);
  const CsvTable table = batch_results_table(manifest, outcomes, true);
  ASSERT_EQ(table.rows.size(), outcomes[0].objects.size() + 1);
  const int id = table.column("object_id"), status = table.column("status");
  ASSERT_GE(id, 0);
  EXPECT_EQ(table.rows[0][id], "0");
  EXPECT_EQ(table.rows[1][id], "1");
  EXPECT_EQ(table.rows.back()[id], "");  // the broken view: one error row
  EXPECT_EQ(table.rows.back()[status], "error");
}

TEST(Batch, DepthPngViewsLoadWithTheirSidecarIntrinsics) {
  test::TempDir dir;
  DepthImage depth;
  depth.intrinsics = test::pinhole(4, 2, 500, 500, 1.5, 0.5, 0.001);
  depth.pixels = {350, 351, 0, 352, 340, 341, 342, 0};
  write_depth_image(dir / "view.png", dir / "view.json", depth);
  const PointCloud loaded = load_view(dir / "view.png");
  const PointCloud direct = depth_to_cloud(depth);
  ASSERT_EQ(loaded.size(), direct.size());
  for (std::size_t i = 0; i < direct.size(); ++i) EXPECT_EQ(loaded.points[i], direct.points[i]);
}

}  // namespace
}  // namespace fruitmesh
