// Pear-pile registration's speed, stage by stage: reading the template mesh and the scene,
// preparing the template or reading it from its cache, the whole detection (its spin stage on
// one thread, /1, or on every core, /0: DetectParams::threads), and everything one `fruitmesh
// register` process does after start-up, with and without --template-cache.
//   build/bench/bench_register
//   FRUITMESH_BENCH_SCENE=/tmp/reg_pears4/clouds/pile01_h0.60_r000.ply build/bench/bench_register
// Without FRUITMESH_BENCH_SCENE the scene is made here: a pile of 4 YCB pears seen from 0.6 m
// with SR300 noise, as `fruitmesh scan MESH --pile 4 --heights 0.6 --rolls 0 --seed 3` makes.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/register/pile.hpp"
#include "fruitmesh/register/template.hpp"
#include "fruitmesh/rig/dataset.hpp"
#include "fruitmesh/rig/model.hpp"
#include "process_memory.hpp"

namespace fruitmesh {
namespace {

const std::filesystem::path kPear =
    std::filesystem::path(FRUITMESH_SOURCE_DIR) / "data/ycb/016_pear/google_16k/textured.obj";

/// The scene cloud every benchmark reads, set once by main.
std::filesystem::path g_scene;

/// A 4-pear pile rendered into a temporary folder; returns its one cloud.
std::filesystem::path make_scene(const std::filesystem::path& folder) {
  std::vector<rig::DatasetFruit> fruits;
  fruits.push_back({"pear", kPear.string(),
                    std::make_shared<const rig::FruitModel>(rig::load_fruit_model(kPear)),
                    rig::kPearDensityGCm3});
  rig::ScanParams params;
  params.heights_m = {0.6};
  params.rolls_deg = {0};
  params.seed = 3;
  params.pile_copies = 4;
  params.pile_scenes = 1;
  const rig::ScanResult scan = rig::write_scan(fruits, folder, params);
  return folder / scan.views.front().file;
}

void BM_ReadTemplate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(read_mesh(kPear).mesh.faces.size());
}
BENCHMARK(BM_ReadTemplate)->Unit(benchmark::kMillisecond);

void BM_ReadScene(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(read_cloud(g_scene).cloud.size());
}
BENCHMARK(BM_ReadScene)->Unit(benchmark::kMillisecond);

void BM_PrepareTemplate(benchmark::State& state) {
  const Mesh mesh = read_mesh(kPear).mesh;
  TemplateParams params;
  params.fpfh = false;  // what `register --method ppf` (the default) builds
  for (auto _ : state) {
    const PoseTemplate model(mesh, params);
    benchmark::DoNotOptimize(model.diameter_m());
  }
}
BENCHMARK(BM_PrepareTemplate)->Unit(benchmark::kMillisecond);

/// The template cache every cached benchmark reads, written once by main.
std::filesystem::path g_cache;

void BM_ReadTemplateCache(benchmark::State& state) {
  for (auto _ : state) {
    const PoseTemplate model = cached_template(kPear, g_cache, TemplateParams{.fpfh = false});
    benchmark::DoNotOptimize(model.diameter_m());
  }
}
BENCHMARK(BM_ReadTemplateCache)->Unit(benchmark::kMillisecond);

void BM_Detect(benchmark::State& state) {
  TemplateParams params;
  params.fpfh = false;
  const PoseTemplate model(read_mesh(kPear).mesh, params);
  const PointCloud scene = read_cloud(g_scene).cloud;
  DetectParams detect;
  detect.threads = static_cast<int>(state.range(0));
  std::size_t found = 0;
  for (auto _ : state) found = detect_objects(model, scene, detect).objects.size();
  state.counters["objects"] = static_cast<double>(found);
}
BENCHMARK(BM_Detect)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

/// What one `fruitmesh register --template MESH --scene CLOUD` does after the loader.
void BM_WholeRegister(benchmark::State& state) {
  for (auto _ : state) {
    TemplateParams params;
    params.fpfh = false;
    const PoseTemplate model(read_mesh(kPear).mesh, params);
    benchmark::DoNotOptimize(detect_objects(model, read_cloud(g_scene).cloud, {}).objects.size());
  }
}
BENCHMARK(BM_WholeRegister)->Unit(benchmark::kMillisecond);

/// The same with `--template-cache`, the cache already written.
void BM_WholeRegisterCached(benchmark::State& state) {
  for (auto _ : state) {
    const PoseTemplate model = cached_template(kPear, g_cache, TemplateParams{.fpfh = false});
    benchmark::DoNotOptimize(detect_objects(model, read_cloud(g_scene).cloud, {}).objects.size());
  }
}
BENCHMARK(BM_WholeRegisterCached)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fruitmesh

int main(int argc, char** argv) {
  fruitmesh::set_process_memory_policy();  // as the command line does
  benchmark::Initialize(&argc, argv);
  const char* given = std::getenv("FRUITMESH_BENCH_SCENE");
  const std::filesystem::path folder = std::filesystem::temp_directory_path() /
                                       ("fruitmesh_bench_register_" + std::to_string(::getpid()));
  fruitmesh::g_scene = given ? std::filesystem::path(given) : fruitmesh::make_scene(folder);
  std::filesystem::create_directories(folder);
  fruitmesh::g_cache = folder / "pear.template";
  fruitmesh::cached_template(fruitmesh::kPear, fruitmesh::g_cache, {.fpfh = false});
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(folder);
  return 0;
}
