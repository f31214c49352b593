// A rendered strawberry standing on its calyx, end to end: the standing rule of the mirror
// completion (docs/pipeline.md, section 6) against the paper's plane alone.

#include <gtest/gtest.h>

#include <memory>
#include <numbers>
#include <string>

#include "fruitmesh/pipeline/estimate.hpp"
#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/noise.hpp"
#include "fruitmesh/rig/render.hpp"
#include "fruitmesh/rig/scene.hpp"
#include "fruitmesh/rig/synthetic.hpp"
#include "fruitmesh/rig/view_output.hpp"

namespace fruitmesh {
namespace {

struct StandingScan {
  PointCloud cloud;
  double true_volume_cm3 = 0;
};

// Fruit `index` of the synthetic strawberry sequence, turned base down (the model has its tip
// at z = 0 and its axis along z), on the table under a camera at `height_m`. The sensor keeps
// only its grazing dropout (70-85 degrees): no depth noise, so the test isolates completion.
StandingScan standing_scan(int index, double height_m) {
  rig::SyntheticParams synthetic;
  synthetic.seed = 11;
  synthetic.index = index;
  const rig::SyntheticFruit fruit = rig::make_synthetic_fruit(synthetic);
  const Mat3 tip_up = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  const Mesh& mesh = fruit.model.mesh;
  Vec3 centre = Vec3::Zero();
  for (const Vec3& v : mesh.vertices) centre += v;
  centre /= static_cast<double>(mesh.vertices.size());
  rig::Scene scene;
  scene.objects.push_back({std::make_shared<const rig::FruitModel>(fruit.model),
                           rig::place_on_table(mesh, centre, tip_up, 0.0, 0.0, 0.0)});
  rig::Camera camera;
  camera.T_world_camera = rig::top_down_camera_pose(Vec3::Zero(), height_m, 0.0);
  const rig::RenderedView view = rig::render_view(scene, camera);
  rig::NoiseParams grazing_only;
  grazing_only.axial_sigma_ref_m = 0;
  grazing_only.quantisation_m = 0;
  grazing_only.dropout_probability = 0;
  grazing_only.flying_probability = 0;
  const rig::NoiseResult noisy = rig::apply_noise(view, grazing_only);
  const std::vector<std::uint8_t> mask = rig::crop_mask(view, {.radius_m = 0.05});
  return {rig::view_cloud(view, noisy.depth_m, mask), fruit.volume_m3 * 1e6};
}

TEST(StandingFruit, RimRuleCompletesWhatThePapersPlaneMisses) {
  // Three fruits of the sequence standing, from two heights. The rim rule's remaining error
  // is the widest ring's extrapolation and the clamped base (docs/pipeline.md): measured -5.3
  // to +7.3% here, so 8% bounds it; the paper's plane alone mirrors the tip into the base and
  // comes out 16-30% low, so at least 8% short tells the two apart with room.
  constexpr double kRimRelTol = 0.08;
  constexpr double kPaperShortfall = 0.08;
  for (int index : {0, 1, 2}) {
    for (double height : {0.30, 0.40}) {
      const StandingScan scan = standing_scan(index, height);
      EstimateParams params;
      params.strategy = strategy_from_name("mirror-hull");
      const EstimateResult rim = estimate_fruit(scan.cloud, params);
      params.mirror.standing_rule = false;
      const EstimateResult paper = estimate_fruit(scan.cloud, params);
      const std::string at = std::to_string(index) + "_at_" + std::to_string(height);
      EXPECT_EQ(rim.completion_plane, "rim") << at;
      EXPECT_NEAR(rim.features.volume_cm3, scan.true_volume_cm3, kRimRelTol * scan.true_volume_cm3)
          << at;
      EXPECT_LT(paper.features.volume_cm3, (1 - kPaperShortfall) * scan.true_volume_cm3) << at;
      RecordProperty("rim_error_percent_" + at,
                     std::to_string(100 * (rim.features.volume_cm3 / scan.true_volume_cm3 - 1)));
      RecordProperty("paper_error_percent_" + at,
                     std::to_string(100 * (paper.features.volume_cm3 / scan.true_volume_cm3 - 1)));
    }
  }
}

}  // namespace
}  // namespace fruitmesh
