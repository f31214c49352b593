// The per-cloud pipeline's speed, stage by stage, on one core: load, plane, the neighbour
// search (tree and grid), outlier removal, veil filter, clustering, the whole segmentation,
// smoothing, frame, mirror completion, hull, and the whole estimate. Each stage gets the input it
// gets inside estimate_fruit.
//   FRUITMESH_BENCH_CLOUD=/tmp/speed_scan/clouds/fruit01_h0.35_r000.ply bench_pipeline
// Without FRUITMESH_BENCH_CLOUD the cloud is the closed-form scan of tests/pipeline (a 20 mm
// sphere on a table seen from 0.35 m), written to a temporary binary PLY for the load stage.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/pipeline/estimate.hpp"
#include "pipeline/analytic_scan.hpp"
#include "process_memory.hpp"

namespace fruitmesh {
namespace {

/// The table of the closed-form scan is cropped to this half-width around the fruit: about
/// 26,000 points in all, 2,300 of them on the fruit, the size of a rig view from 0.35 m.
constexpr double kAnalyticTableHalfWidthM = 0.06;

/// Every stage's input, computed once by running the chain as estimate_fruit does.
struct Inputs {
  std::filesystem::path file;
  PointCloud cloud;
  PointCloud above;  ///< points above the plane: the outlier filter's input
  PointCloud sor;    ///< what the outlier filter keeps: the veil filter's input
  PointCloud kept;   ///< what the veil filter keeps: the clustering's input
  SegmentResult segment;
  PointCloud fruit;  ///< the segmented fruit after smoothing: the frame's input
  FruitFrame frame;
  MirrorResult mirror;
};

/// The cloud file every benchmark reads, set once by main before any benchmark runs.
std::filesystem::path g_cloud_file;

/// Writes the closed-form scan as the rig writes its clouds: float32 binary little-endian PLY.
std::filesystem::path write_analytic_cloud() {
  test::AnalyticScene scene;
  scene.table_half_width_m = kAnalyticTableHalfWidthM;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("fruitmesh_bench_pipeline_" + std::to_string(::getpid()) + ".ply");
  write_cloud(file, test::analytic_scan(scene),
              {Encoding::kBinaryLittleEndian, ScalarType::kFloat32});
  return file;
}

Inputs make_inputs() {
  Inputs in;
  in.file = g_cloud_file;
  in.cloud = read_cloud(in.file).cloud;
  const SegmentParams params;
  in.segment = segment_fruit(in.cloud, params);
  std::vector<std::size_t> above;
  for (std::size_t i = 0; i < in.cloud.size(); ++i) {
    if (in.segment.plane.plane.signed_distance_m(in.cloud.points[i]) > in.segment.margin_m) {
      above.push_back(i);
    }
  }
  in.above = select_points(in.cloud, above);
  in.sor = select_points(in.above, remove_statistical_outliers(in.above, params.outliers).kept);
  in.kept = select_points(in.sor, remove_veil_points(in.sor, params.veil).kept);
  in.fruit = in.segment.fruit;
  const EstimateParams estimate;
  if (estimate.smoothing_k > 0) {
    in.fruit.points = smooth_to_local_planes(KdTree(in.fruit.points), estimate.smoothing_k);
  }
  in.frame = compute_fruit_frame(in.fruit, in.segment.plane.plane, estimate.frame);
  in.mirror = mirror_complete(in.frame);
  return in;
}

const Inputs& inputs() {
  static const Inputs in = make_inputs();
  return in;
}

void count_points(benchmark::State& state, std::size_t points) {
  state.counters["points"] = static_cast<double>(points);
}

void BM_ReadCloud(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(read_cloud(in.file));
  count_points(state, in.cloud.size());
}
BENCHMARK(BM_ReadCloud)->Unit(benchmark::kMillisecond);

void BM_FitPlane(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(fit_plane(in.cloud));
  count_points(state, in.cloud.size());
  state.counters["ransac_iterations"] = in.segment.plane.ransac_iterations;
  state.counters["refinements"] = in.segment.plane.refinements;
}
BENCHMARK(BM_FitPlane)->Unit(benchmark::kMillisecond);

void BM_RemoveStatisticalOutliers(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(remove_statistical_outliers(in.above));
  count_points(state, in.above.size());
}
BENCHMARK(BM_RemoveStatisticalOutliers)->Unit(benchmark::kMillisecond);

/// The one neighbour search of the segmentation (k = 20 over the points above the plane),
/// over a kd-tree and over the grid.
void BM_NeighborListsTree(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(knn_lists(KdTree(in.above.points), 20));
  count_points(state, in.above.size());
}
BENCHMARK(BM_NeighborListsTree)->Unit(benchmark::kMillisecond);

void BM_NeighborListsGrid(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(knn_lists(in.above.points, 20));
  count_points(state, in.above.size());
}
BENCHMARK(BM_NeighborListsGrid)->Unit(benchmark::kMillisecond);

void BM_RemoveVeilPoints(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(remove_veil_points(in.sor));
  count_points(state, in.sor.size());
}
BENCHMARK(BM_RemoveVeilPoints)->Unit(benchmark::kMillisecond);

void BM_EuclideanClusters(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(euclidean_clusters(in.kept));
  count_points(state, in.kept.size());
}
BENCHMARK(BM_EuclideanClusters)->Unit(benchmark::kMillisecond);

void BM_SegmentFruit(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(segment_fruit(in.cloud));
  count_points(state, in.cloud.size());
}
BENCHMARK(BM_SegmentFruit)->Unit(benchmark::kMillisecond);

void BM_SmoothToLocalPlanes(benchmark::State& state) {
  const Inputs& in = inputs();
  const std::size_t k = EstimateParams{}.smoothing_k;
  for (auto _ : state) {
    benchmark::DoNotOptimize(smooth_to_local_planes(KdTree(in.segment.fruit.points), k));
  }
  count_points(state, in.segment.fruit.size());
}
BENCHMARK(BM_SmoothToLocalPlanes)->Unit(benchmark::kMillisecond);

void BM_ComputeFruitFrame(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) {
    benchmark::DoNotOptimize(compute_fruit_frame(in.fruit, in.segment.plane.plane));
  }
  count_points(state, in.fruit.size());
}
BENCHMARK(BM_ComputeFruitFrame)->Unit(benchmark::kMillisecond);

void BM_MirrorComplete(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(mirror_complete(in.frame));
  count_points(state, in.frame.cloud.size());
}
BENCHMARK(BM_MirrorComplete)->Unit(benchmark::kMillisecond);

void BM_ConvexHull(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(convex_hull(in.mirror.completed.points));
  count_points(state, in.mirror.completed.size());
}
BENCHMARK(BM_ConvexHull)->Unit(benchmark::kMillisecond);

void BM_EstimateFruit(benchmark::State& state) {
  const Inputs& in = inputs();
  std::vector<std::pair<std::string, double>> total_ms;
  for (auto _ : state) {
    const EstimateResult result = estimate_fruit(in.cloud);
    if (total_ms.empty()) total_ms.assign(result.timings_ms.size(), {"", 0.0});
    for (std::size_t i = 0; i < result.timings_ms.size() && i < total_ms.size(); ++i) {
      total_ms[i].first = result.timings_ms[i].first;
      total_ms[i].second += result.timings_ms[i].second;
    }
  }
  count_points(state, in.cloud.size());
  // estimate_fruit's own stage timings, mean ms per call
  for (const auto& [stage, ms] : total_ms) {
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  }
}
BENCHMARK(BM_EstimateFruit)->Unit(benchmark::kMillisecond);

/// What `fruitmesh batch` spends on one sample: load and estimate.
void BM_LoadAndEstimate(benchmark::State& state) {
  const Inputs& in = inputs();
  for (auto _ : state) benchmark::DoNotOptimize(estimate_fruit(read_cloud(in.file).cloud));
  count_points(state, in.cloud.size());
}
BENCHMARK(BM_LoadAndEstimate)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fruitmesh

int main(int argc, char** argv) {
  fruitmesh::set_process_memory_policy();  // as the command line does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const char* env = std::getenv("FRUITMESH_BENCH_CLOUD");
  const bool analytic = !(env && *env);
  fruitmesh::g_cloud_file = analytic ? fruitmesh::write_analytic_cloud() : env;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (analytic) {  // the temporary file; a given FRUITMESH_BENCH_CLOUD is left alone
    std::error_code ignored;
    std::filesystem::remove(fruitmesh::g_cloud_file, ignored);
  }
  return 0;
}
