// The noise models against their own documented parameters: sr300's axial sigma = k z^2 measured
// on a level table, quantisation to the depth unit, dropout rates, grazing-angle and range
// dropout, flying pixels only at depth edges, seeded reproducibility; gauss's power law and the
// noise scale; d435's stereo law, its holes against an analytic shadow of a sphere and its
// fattened edges; tof's multipath bias against its formula and its flying pixels.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/rig/noise.hpp"

namespace fruitmesh::rig {
namespace {

RenderedView table_view(double height_m) {
  return render_view(Scene{},
                     {sr300_depth_intrinsics(), top_down_camera_pose(Vec3::Zero(), height_m, 0)});
}

/// A sphere of radius 4 cm on the table, seen from 0.35 m: depth edges all round it and every
/// incidence angle from 0 to 90 degrees on it.
RenderedView sphere_view() {
  Scene scene;
  FruitModel sphere;
  sphere.mesh = make_icosphere(0.04, 5);
  Mat4 T = Mat4::Identity();
  T(2, 3) = 0.04;
  scene.objects.push_back({std::make_shared<const FruitModel>(sphere), T});
  return render_view(scene,
                     {sr300_depth_intrinsics(), top_down_camera_pose(Vec3(0, 0, 0.04), 0.35, 0)});
}

/// The largest noise-free depth step from interior pixel i to its 4 neighbours.
double largest_step_m(const RenderedView& view, std::size_t i) {
  const std::size_t w = static_cast<std::size_t>(view.width());
  double step = 0;
  for (const std::size_t j : {i - 1, i + 1, i - w, i + w}) {
    step = std::max(step, std::abs(view.depth_m[j] - view.depth_m[i]));
  }
  return step;
}

NoiseParams only_axial() {
  NoiseParams p;
  p.dropout_probability = 0;
  p.flying_probability = 0;
  return p;
}

TEST(Noise, NoneLeavesTheRenderAlone) {
  const RenderedView view = sphere_view();
  NoiseParams p;
  p.model = NoiseModel::kNone;
  EXPECT_EQ(apply_noise(view, p).depth_m, view.depth_m);
  EXPECT_EQ(axial_sigma_m(0.35, p), 0.0);
  EXPECT_EQ(parse_noise_model("none"), NoiseModel::kNone);
  EXPECT_EQ(parse_noise_model("sr300"), NoiseModel::kSr300);
  EXPECT_THROW(parse_noise_model("kinect"), Error);
  for (const NoiseModel model : sensor_noise_models()) {
    EXPECT_EQ(parse_noise_model(noise_model_name(model)), model);
    EXPECT_NO_THROW(check_noise_params(noise_preset(model)));
  }
}

TEST(Noise, AxialSigmaAtThirtyFiveCentimetresMatchesTheModel) {
  const RenderedView view = table_view(0.35);  // every pixel at depth 0.35 m
  const NoiseParams p = only_axial();
  const NoiseResult noisy = apply_noise(view, p);
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < noisy.depth_m.size(); ++i) {
    const double e = noisy.depth_m[i] - 0.35;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double count = static_cast<double>(n);
  const double mean = sum / count, sigma = std::sqrt(sum2 / count - mean * mean);
  // Rounding to the step q adds variance q^2 / 12 to the model's (k z^2)^2.
  const double model = std::hypot(axial_sigma_m(0.35, p), p.quantisation_m / std::sqrt(12.0));
  // The bound is 10%; 307200 samples pin sigma down to about 0.13%, so 2% is ample.
  constexpr double kSigmaRelTol = 0.02;
  EXPECT_NEAR(sigma, model, kSigmaRelTol * model);
  EXPECT_NEAR(axial_sigma_m(0.35, p), 0.008 * 0.1225, 1e-15);
  // Unbiased: the mean error is far below sigma / sqrt(n) * 5.
  EXPECT_LT(std::abs(mean), 5 * sigma / std::sqrt(count));
}

TEST(Noise, DepthIsQuantisedToTheDepthUnit) {
  const NoiseResult noisy = apply_noise(table_view(0.3), only_axial());
  const double q = NoiseParams{}.quantisation_m;
  for (const double z : noisy.depth_m) {
    const double units = z / q;
    ASSERT_NEAR(units, std::round(units), 1e-6);
  }
}

TEST(Noise, RandomDropoutRateMatchesItsProbability) {
  NoiseParams p;
  p.dropout_probability = 0.01;
  const RenderedView view = table_view(0.35);  // incidence <= 40 deg: no grazing loss
  const NoiseResult noisy = apply_noise(view, p);
  std::size_t zeros = 0;
  for (const double z : noisy.depth_m) zeros += z == 0.0;
  EXPECT_EQ(zeros, noisy.dropped_random);
  EXPECT_EQ(noisy.dropped_grazing, 0u);
  EXPECT_EQ(noisy.flying, 0u);  // a level table has no depth edge
  const double n = static_cast<double>(view.depth_m.size());
  const double sd = std::sqrt(n * 0.01 * 0.99);  // binomial
  EXPECT_NEAR(static_cast<double>(zeros), 0.01 * n, 5 * sd);
}

TEST(Noise, GrazingPixelsDropAndFrontalOnesStay) {
  const RenderedView view = sphere_view();
  NoiseParams p;
  p.dropout_probability = 0;
  const NoiseResult noisy = apply_noise(view, p);
  const double cos_start = std::cos(p.grazing_start_deg * std::numbers::pi / 180.0);
  const double cos_end = std::cos(p.grazing_end_deg * std::numbers::pi / 180.0);
  std::size_t beyond_end = 0;
  for (std::size_t i = 0; i < view.depth_m.size(); ++i) {
    if (view.label[i] != 1) continue;
    if (view.cos_incidence[i] < cos_end) {
      ++beyond_end;
      EXPECT_EQ(noisy.depth_m[i], 0.0);
    }
    if (view.cos_incidence[i] > cos_start) {
      EXPECT_GT(noisy.depth_m[i], 0.0);
    }
  }
  EXPECT_GT(beyond_end, 10u);
  EXPECT_GT(noisy.dropped_grazing, beyond_end);
}

TEST(Noise, FlyingPixelsOnlyAtDepthEdges) {
  const RenderedView view = sphere_view();
  NoiseParams p;
  p.dropout_probability = 0;
  p.grazing_start_deg = 89.0;
  p.grazing_end_deg = 90.0;
  const NoiseResult noisy = apply_noise(view, p);
  EXPECT_GT(noisy.flying, 20u);
  const int w = view.width(), h = view.height();
  std::size_t far_moves = 0;
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (noisy.depth_m[i] == 0.0) continue;
      // Ten sigma is beyond any Gaussian draw here; only a flying pixel moves that far.
      if (std::abs(noisy.depth_m[i] - view.depth_m[i]) < 10 * axial_sigma_m(view.depth_m[i], p)) {
        continue;
      }
      ++far_moves;
      EXPECT_GT(largest_step_m(view, i), p.edge_jump_m) << "pixel " << u << "," << v;
    }
  }
  EXPECT_GT(far_moves, 0u);
  EXPECT_LE(far_moves, noisy.flying);
}

TEST(Noise, OutOfRangeDepthIsDropped) {
  const NoiseResult near = apply_noise(table_view(0.15), only_axial());  // below 0.2 m
  for (const double z : near.depth_m) ASSERT_EQ(z, 0.0);
  EXPECT_EQ(near.dropped_range, near.depth_m.size());
}

TEST(Noise, SeededAndReproducible) {
  const RenderedView view = sphere_view();
  NoiseParams p;
  p.seed = 7;
  const NoiseResult a = apply_noise(view, p), b = apply_noise(view, p);
  EXPECT_EQ(a.depth_m, b.depth_m);
  p.seed = 8;
  EXPECT_NE(apply_noise(view, p).depth_m, a.depth_m);
  // A mask keeps the chosen pixels and zeroes the rest.
  std::vector<std::uint8_t> mask(view.depth_m.size(), 0);
  for (std::size_t i = 0; i < mask.size(); i += 3) mask[i] = 1;
  const NoiseResult masked = apply_noise(view, p, &mask);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] == 0) {
      ASSERT_EQ(masked.depth_m[i], 0.0);
    }
  }
}

TEST(Noise, BadParametersAreRefused) {
  NoiseParams p;
  p.dropout_probability = 1.5;
  EXPECT_THROW(check_noise_params(p), Error);
  p = {};
  p.grazing_start_deg = 80;
  p.grazing_end_deg = 70;
  EXPECT_THROW(check_noise_params(p), Error);
  p = {};
  p.axial_sigma_ref_m = -1;
  EXPECT_THROW(apply_noise(table_view(0.3), p), Error);
}

/// Mean and sd of the depth error over the valid pixels of a level table view.
std::pair<double, double> table_error_stats(const NoiseResult& noisy, double depth_m) {
  double sum = 0, sum2 = 0, n = 0;
  for (const double z : noisy.depth_m) {
    if (z == 0.0) continue;
    sum += z - depth_m;
    sum2 += (z - depth_m) * (z - depth_m);
    ++n;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(sum2 / n - mean * mean)};
}

/// Only the axial draw of a model: the other mechanisms off.
NoiseParams axial_only(NoiseModel model) {
  NoiseParams p = noise_preset(model);
  p.quantisation_m = 0;
  p.dropout_probability = 0;
  p.flying_probability = 0;
  return p;
}

// 307,200 samples pin a sigma down to about 0.13%: 2% is ample and still tells a wrong law
// (the power laws differ by 30% or more between the depths used here).
constexpr double kMeasuredSigmaRelTol = 0.02;

TEST(Noise, GaussFollowsItsPowerLawAndTheScale) {
  NoiseParams p = axial_only(NoiseModel::kGauss);
  EXPECT_DOUBLE_EQ(axial_sigma_m(0.3, p), 0.0005);
  EXPECT_DOUBLE_EQ(axial_sigma_m(0.6, p), 4 * 0.0005);  // z^2: twice the depth, four times
  for (const double z : {0.3, 0.45}) {
    const auto [mean, sigma] = table_error_stats(apply_noise(table_view(z), p), z);
    EXPECT_NEAR(sigma, axial_sigma_m(z, p), kMeasuredSigmaRelTol * axial_sigma_m(z, p));
  }
  p.scale = 2.0;
  const auto [mean, sigma] = table_error_stats(apply_noise(table_view(0.3), p), 0.3);
  EXPECT_NEAR(sigma, 0.001, kMeasuredSigmaRelTol * 0.001);
  p.axial_exponent = 1.0;
  EXPECT_DOUBLE_EQ(axial_sigma_m(0.6, p), 2 * 2 * 0.0005);
}

TEST(Noise, D435FollowsTheStereoLaw) {
  const NoiseParams p = axial_only(NoiseModel::kD435);
  const double f = sr300_depth_intrinsics().fx;
  EXPECT_DOUBLE_EQ(axial_sigma_m(0.35, p, f), 0.35 * 0.35 * 0.08 / (f * 0.05));
  EXPECT_THROW(axial_sigma_m(0.35, p), Error);  // the stereo law needs the focal length
  const NoiseResult noisy = apply_noise(table_view(0.35), p);
  EXPECT_EQ(noisy.dropped_occluded, 0u);  // a bare table hides nothing from either eye
  EXPECT_EQ(noisy.fattened, 0u);          // nor has an edge
  const auto [mean, sigma] = table_error_stats(noisy, 0.35);
  const double model = axial_sigma_m(0.35, p, f);
  EXPECT_NEAR(sigma, model, kMeasuredSigmaRelTol * model);
}

/// Whether the segment from p to q passes through the ball of radius r about c.
bool segment_hits_ball(const Vec3& p, const Vec3& q, const Vec3& c, double r) {
  const Vec3 d = q - p;
  const double t = std::clamp((c - p).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p + t * d - c).norm() < r;
}

TEST(Noise, D435HolesAreTheSphereShadowsOfTheSecondImagerAndTheEmitter) {
  const RenderedView view = sphere_view();
  NoiseParams p = axial_only(NoiseModel::kD435);
  p.fatten_px = 0;
  p.grazing_start_deg = p.grazing_end_deg = 90.0;
  p.stereo_subpixel_px = 0;
  const NoiseResult noisy = apply_noise(view, p);
  // The analytic shadow: table pixels whose line of sight to the imager (+50 mm) or the
  // emitter (+25 mm) crosses the sphere (centre 4 cm above the table, camera frame).
  const Mat4 T_camera_world = rigid_inverse(view.camera.T_world_camera);
  const Vec3 centre = transform_point(T_camera_world, Vec3(0, 0, 0.04));
  std::size_t shadow = 0, agree = 0;
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.width() + u;
      if (view.label[i] != kLabelTable) continue;
      const Vec3 point = view.back_project(u, v, view.depth_m[i]);
      const bool dark = segment_hits_ball(point, Vec3(0.05, 0, 0), centre, 0.04) ||
                        segment_hits_ball(point, Vec3(0.025, 0, 0), centre, 0.04);
      shadow += dark;
      agree += dark == (noisy.depth_m[i] == 0.0);
    }
  }
  // The shadow is a crescent a few millimetres wide on the sphere's -x side: hundreds of
  // pixels. The image test rounds the line to pixels and the icosphere's facets stand up to
  // 0.2 mm inside the ball, so the two may differ on the crescent's border: at most a tenth.
  EXPECT_GT(shadow, 200u);
  const std::size_t table_pixels =
      static_cast<std::size_t>(std::count(view.label.begin(), view.label.end(), kLabelTable));
  EXPECT_GT(static_cast<double>(agree),
            static_cast<double>(table_pixels) - 0.1 * static_cast<double>(shadow));
  EXPECT_GT(noisy.dropped_occluded, shadow / 2);
}

TEST(Noise, D435FattensTheForegroundAcrossEdges) {
  const RenderedView view = sphere_view();
  // Fattening alone: no axial draw, no holes, no grazing loss.
  NoiseParams p = axial_only(NoiseModel::kD435);
  p.stereo_baseline_m = 0;
  p.axial_sigma_ref_m = 0;
  p.grazing_start_deg = p.grazing_end_deg = 90.0;
  const NoiseResult noisy = apply_noise(view, p);
  const int w = view.width();
  std::size_t moved = 0, table_moved = 0;
  for (std::size_t i = 0; i < view.depth_m.size(); ++i) {
    if (noisy.depth_m[i] == view.depth_m[i]) continue;
    ++moved;
    table_moved += view.label[i] == kLabelTable;
    // Toward the camera, across an edge, onto the depth of a neighbour within one pixel.
    EXPECT_LT(noisy.depth_m[i], view.depth_m[i] - p.edge_jump_m);
    bool from_neighbour = false;
    for (const std::ptrdiff_t d : {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1}) {
      from_neighbour = from_neighbour || view.depth_m[i + d] == noisy.depth_m[i];
    }
    EXPECT_TRUE(from_neighbour);
  }
  EXPECT_EQ(moved, noisy.fattened);
  EXPECT_GT(table_moved, 300u);  // a ring one pixel wide round a disc 120 pixels across
}

TEST(Noise, TofMultipathFollowsItsFormulaAndEveryEdgeFlies) {
  const RenderedView view = sphere_view();
  NoiseParams p = axial_only(NoiseModel::kTof);
  p.axial_sigma_ref_m = 0;
  p.flying_probability = 1.0;
  p.grazing_start_deg = p.grazing_end_deg = 90.0;
  const NoiseResult noisy = apply_noise(view, p);
  std::size_t checked = 0;
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.width() + u;
      if (view.label[i] != 1) continue;
      const double z = view.depth_m[i];
      const double height =
          transform_point(view.camera.T_world_camera, view.back_project(u, v, z)).z();
      const double bias =
          p.multipath_bias_m * std::exp(-std::max(0.0, height) / p.multipath_decay_m);
      // Sphere pixels off the edge keep their depth but for the bias (1e-12 m: rounding).
      if (largest_step_m(view, i) > p.edge_jump_m) continue;
      EXPECT_NEAR(noisy.depth_m[i] - z, bias, 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000u);
  // The sphere's top, 8 cm above the table, reads true; the table far away too.
  EXPECT_GT(noisy.multipath, 100u);
  // The image corner is table some 20 decay lengths from the sphere: a bias of e^-20 * 3 mm.
  const std::size_t corner = 0;
  EXPECT_NEAR(noisy.depth_m[corner], view.depth_m[corner], 1e-10);
  // Flying probability 1: every pixel on a depth edge flies.
  std::size_t edges = 0;
  const int w = view.width(), h = view.height();
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      edges += largest_step_m(view, i) > p.edge_jump_m;
    }
  }
  EXPECT_EQ(noisy.flying, edges);
}

}  // namespace
}  // namespace fruitmesh::rig
