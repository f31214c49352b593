// The volume audit's methods on the YCB pear (16k triangles), one core each: the exact
// rational sum, TetGen (with its self-intersection pre-check), the ray integral at the default
// resolution and at half of it, the inside test, the self-intersection test and the repair.
//   cmake -S . -B build -DFRUITMESH_BUILD_BENCH=ON && cmake --build build --target bench_volume
//   build/bench/bench_volume

#include <benchmark/benchmark.h>

#include <filesystem>

#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/volume/exact_volume.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"
#include "fruitmesh/volume/ray_volume.hpp"
#include "fruitmesh/volume/tetgen_volume.hpp"

namespace fruitmesh {
namespace {

const std::filesystem::path kPear =
    std::filesystem::path(FRUITMESH_SOURCE_DIR) / "data/ycb/016_pear/google_16k/textured.obj";

const Mesh& pear() {
  static const Mesh mesh = read_mesh(kPear).mesh;
  return mesh;
}

void BM_ExactVolume(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(exact_volume_m3(pear()));
}
BENCHMARK(BM_ExactVolume)->Unit(benchmark::kMillisecond);

void BM_TetgenVolume(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(tetgen_volume(pear()).volume_m3);
}
BENCHMARK(BM_TetgenVolume)->Unit(benchmark::kMillisecond);

/// The whole ray volume, BVH build included, at state.range(0) rays across.
void BM_RayVolume(benchmark::State& state) {
  RayVolumeParams params;
  params.resolution = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ray_volume(pear(), params).volume_m3);
}
BENCHMARK(BM_RayVolume)
    ->Arg(RayVolumeParams{}.resolution / 2)
    ->Arg(RayVolumeParams{}.resolution)
    ->Unit(benchmark::kMillisecond);

/// One inside test on a built scene (7 directions).
void BM_PointInside(benchmark::State& state) {
  const RayCaster caster(pear());
  Vec3 centre = Vec3::Zero();
  for (const Vec3& v : pear().vertices) centre += v / static_cast<double>(pear().vertices.size());
  for (auto _ : state) benchmark::DoNotOptimize(caster.inside(centre).inside);
}
BENCHMARK(BM_PointInside)->Unit(benchmark::kMicrosecond);

/// On the repaired pear, which no two faces cross: the whole test, as docs/audit.md times it.
void BM_SelfIntersects(benchmark::State& state) {
  const Mesh repaired = repair_mesh(pear()).mesh;
  for (auto _ : state) benchmark::DoNotOptimize(self_intersects(repaired));
}
BENCHMARK(BM_SelfIntersects)->Unit(benchmark::kMillisecond);

void BM_RepairMesh(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(repair_mesh(pear()).changes.size());
}
BENCHMARK(BM_RepairMesh)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fruitmesh

BENCHMARK_MAIN();
