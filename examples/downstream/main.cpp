// One cloud of a fruit on a table to its volume, through an installed fruitmesh: the library's
// default chain, as `fruitmesh estimate CLOUD` runs it.
#include <charconv>
#include <cstdio>
#include <exception>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fruit_volume CLOUD (.ply .pcd .xyz, camera frame, metres)\n");
    return 2;
  }
  try {
    const fruitmesh::LoadedCloud loaded = fruitmesh::read_cloud(argv[1]);
    const fruitmesh::EstimateResult result = fruitmesh::estimate_fruit(loaded.cloud);
    // The shortest digits that read back as the same double, as `fruitmesh estimate --json`
    // prints volume_cm3.
    char volume[32];
    const auto end = std::to_chars(volume, volume + sizeof volume, result.features.volume_cm3);
    *end.ptr = '\0';
    std::printf("%s: volume %s cm^3 (%s, %zu fruit points, watertight %s)\n", argv[1], volume,
                fruitmesh::strategy_name(result.strategy), result.points.fruit,
                result.watertight ? "yes" : "no");
  } catch (const fruitmesh::Error& e) {
    std::fprintf(stderr, "fruit_volume: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fruit_volume: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
