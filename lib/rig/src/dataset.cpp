#include "fruitmesh/rig/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/rig/view_output.hpp"
#include "random.hpp"

namespace fruitmesh::rig {
namespace {

constexpr double kM3ToCm3 = 1e6;
/// Pile scenes draw their noise seeds from a separate range of scene indices.
constexpr std::uint64_t kPileSceneOffset = 1ull << 32;

/// Frame scenes draw their noise seeds from a third range of scene indices.
constexpr std::uint64_t kFrameSceneOffset = 2ull << 32;

/// A belt's later frames draw their noise from scene indices this far on: a new frame has new
/// noise (its camera and light are the first frame's).
constexpr std::uint64_t kTimeStepOffset = 1ull << 40;

/// A scene ready to render: what is in it, where the camera looks, what is kept.
struct PlannedScene {
  std::string id;                 ///< fruit id or pile id: the stem of its file names
  std::uint64_t noise_index = 0;  ///< mixed into each view's noise seed
  Scene scene;
  std::vector<std::size_t> fruit_of_object;  ///< which dataset fruit each object is
  Vec3 target = Vec3::Zero();                ///< the optical axis passes through it
  CropDisc crop;
  double top_z = 0;                              ///< highest point of the scene
  std::vector<std::pair<double, double>> views;  ///< (height, roll) pairs
  double tilt_deg = 0, azimuth_deg = 0;          ///< camera tilt (frames)
  /// Per object, its truth mesh file relative to the dataset folder (a fruit's, or a
  /// distractor's own), in the order of scene.objects.
  std::vector<std::string> object_meshes;
  std::vector<std::shared_ptr<const FruitModel>> distractors;  ///< written as meshes/<id>_*.ply
  double mass_g = 0;
  double volume_cm3 = 0;
  std::vector<double> times_s{0.0};  ///< times the scene is seen at (a belt: two)
  Vec3 belt_m_s = Vec3::Zero();      ///< every object's velocity, world frame

  /// The scene at time step `step`: every object moved by the belt.
  Scene at_step(std::size_t step) const {
    Scene moved = scene;
    const Vec3 shift = belt_m_s * times_s[step];
    if (step > 0) {
      for (SceneObject& o : moved.objects) o.T_world_model.topRightCorner<3, 1>() += shift;
    }
    return moved;
  }
  /// How many of the objects are fruit (fruit_of_object names a dataset fruit).
  std::size_t fruit_count(std::size_t fruits) const {
    return static_cast<std::size_t>(std::count_if(fruit_of_object.begin(), fruit_of_object.end(),
                                                  [fruits](std::size_t i) { return i < fruits; }));
  }
};

/// Per-fruit facts the plan needs, computed once.
struct FruitFacts {
  MassProperties mass;
  LyingPose pose;
  double reach_m = 0;     ///< largest horizontal distance of a vertex from the centroid, lying
  std::string mesh_file;  ///< truth mesh, relative to the dataset folder
};

/// x with at least `min_decimals` decimals and at most 6, trailing zeros beyond the minimum
/// dropped ("0.25", "0.255"); the integer part zero-padded to `int_width` digits.
std::string decimal_name(double x, int min_decimals, int int_width) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6f", std::abs(x));
  std::string text = buffer;
  const std::size_t dot = text.find('.');
  std::size_t end = text.size();
  while (end > dot + 1 + static_cast<std::size_t>(min_decimals) && text[end - 1] == '0') --end;
  if (end == dot + 1) --end;  // no decimals left: drop the dot too
  text.resize(end);
  const std::size_t int_digits = text.find('.') == std::string::npos ? text.size() : text.find('.');
  if (int_digits < static_cast<std::size_t>(int_width)) {
    text.insert(0, static_cast<std::size_t>(int_width) - int_digits, '0');
  }
  return (x < 0 ? "-" : "") + text;
}

std::string view_stem(const std::string& id, double height_m, double roll_deg) {
  return id + "_h" + decimal_name(height_m, 2, 1) + "_r" + decimal_name(roll_deg, 0, 3);
}

std::string number(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", x);
  return buffer;
}

bool usable_as_file_name(const std::string& id) {
  if (id.empty() || id.size() > 100) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

}  // namespace

void check_fruits(const std::vector<DatasetFruit>& fruits) {
  if (fruits.empty()) throw Error("scan: no fruit to scan");
  std::set<std::string> ids;
  for (const DatasetFruit& fruit : fruits) {
    if (!usable_as_file_name(fruit.fruit_id)) {
      throw Error(fruit.source + ": fruit id '" + fruit.fruit_id +
                  "' must be 1-100 letters, digits, '_' or '-'");
    }
    if (!ids.insert(fruit.fruit_id).second) {
      throw Error(fruit.source + ": fruit id '" + fruit.fruit_id + "' is used twice");
    }
    if (!fruit.model) throw Error(fruit.source + ": no model");
    if (!(fruit.density_g_cm3 > 0.0 && std::isfinite(fruit.density_g_cm3))) {
      throw Error(fruit.source + ": density must be a positive number of g/cm^3");
    }
  }
}

namespace {

void check_params(const ScanParams& p) {
  if (p.heights_m.empty() || p.rolls_deg.empty()) {
    throw Error("scan: needs at least one camera height and one roll");
  }
  if (p.intrinsics.width <= 0 || p.intrinsics.height <= 0 || !(p.intrinsics.fx > 0) ||
      !(p.intrinsics.fy > 0) || !(p.intrinsics.metres_per_unit > 0)) {
    throw Error("scan: camera intrinsics need a positive size, focal lengths and depth unit");
  }
  // Seen from straight above, the level table is at depth h in every pixel and nothing kept is
  // farther: h must fit the 16-bit depth image, with 1% to spare for noise.
  const double deepest = 0.99 * 65535.0 * p.intrinsics.metres_per_unit;
  std::set<std::string> names;
  for (const double h : p.heights_m) {
    if (!(h > 0.0 && h <= deepest)) {
      throw Error("scan: camera height " + number(h) + " m is not in (0, " + number(deepest) +
                  "], the range of a 16-bit depth image at this depth unit");
    }
    if (!names.insert(decimal_name(h, 2, 1)).second) {
      throw Error("scan: camera height " + number(h) + " m is given twice");
    }
  }
  names.clear();
  for (const double r : p.rolls_deg) {
    if (!std::isfinite(r) || std::abs(r) > 3600.0) {
      throw Error("scan: roll " + number(r) + " deg is not a finite angle within 3600");
    }
    if (!names.insert(decimal_name(r, 0, 3)).second) {
      throw Error("scan: roll " + number(r) + " deg is given twice");
    }
  }
  if (!(p.crop_margin_factor >= 0.0 && std::isfinite(p.crop_margin_factor))) {
    throw Error("scan: crop margin factor must be a non-negative number");
  }
  if (p.pile_copies < 0 || p.pile_scenes < 1) {
    throw Error("scan: pile copies must be >= 0 and pile scenes >= 1");
  }
  if (p.frame_scenes < 0 || p.frame_fruits_min < 1 || p.frame_fruits_max < p.frame_fruits_min ||
      p.frame_distractors_min < 0 || p.frame_distractors_max < p.frame_distractors_min ||
      p.frame_fruits_max + p.frame_distractors_max > 253 ||
      !(p.frame_tilt_max_deg >= 0.0 && p.frame_tilt_max_deg < 90.0) || !(p.frame_gap_m >= 0.0)) {
    throw Error(
        "scan: frames need 1 <= fruit min <= max, 0 <= distractors min <= max, at most 253 "
        "objects, a tilt in [0, 90) degrees and a non-negative gap");
  }
  if (p.frame_scenes > 0 && p.pile_copies > 0)
    throw Error("scan: --frames and --pile exclude each other");
  check_noise_params(p.noise);
  if (!(p.view_tilt_deg >= 0.0 && p.view_tilt_deg < 90.0) ||
      !(p.domain_tilt_max_deg >= 0.0 && p.domain_tilt_max_deg < 90.0) ||
      !(p.domain_scale_min >= 0.0 && p.domain_scale_min <= p.domain_scale_max &&
        std::isfinite(p.domain_scale_max))) {
    throw Error("scan: tilts must be in [0, 90) degrees and the noise scale range 0 <= min <= max");
  }
  if (p.domain_random && p.domain_scale_min <= 0.0) {
    throw Error("scan: a random domain's noise scale must be positive (log-uniform)");
  }
  if (!(p.light_jitter >= 0.0 && p.light_jitter < 1.0)) {
    throw Error("scan: the light's brightness jitter must be in [0, 1)");
  }
  if (!p.belt_velocity_m_s.allFinite() || !std::isfinite(p.frame_interval_s)) {
    throw Error("scan: the belt's velocity and frame interval must be finite numbers");
  }
  const bool belt = p.frame_interval_s != 0.0 || !p.belt_velocity_m_s.isZero(0.0);
  if (belt && !(p.frame_interval_s > 0.0)) {
    throw Error("scan: a belt needs a positive frame interval");
  }
  if (belt && p.pile_copies == 0) throw Error("scan: a belt moves piles (or rows): give --pile N");
}

/// Rethrows a stage's Error with the fruit's source in front.
template <typename F>
auto for_fruit(const DatasetFruit& fruit, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    throw Error(fruit.source + ": " + e.what());
  }
}

std::vector<FruitFacts> fruit_facts(const std::vector<DatasetFruit>& fruits,
                                    const ScanParams& params) {
  check_fruits(fruits);
  std::vector<FruitFacts> facts;
  for (const DatasetFruit& fruit : fruits) {
    FruitFacts f;
    f.mass = for_fruit(fruit, [&] { return mass_properties(fruit.model->mesh); });
    f.pose = for_fruit(fruit, [&] { return lying_pose(fruit.model->mesh, params.lying); });
    for (const Vec3& v : fruit.model->mesh.vertices) {
      const Vec3 p = f.pose.R_world_model * (v - f.mass.centroid);
      f.reach_m = std::max(f.reach_m, std::hypot(p.x(), p.y()));
    }
    f.mesh_file = "meshes/" + fruit.fruit_id + ".ply";
    facts.push_back(std::move(f));
  }
  return facts;
}

/// Largest horizontal distance of the scene's vertices from (x, y), and the highest z.
std::pair<double, double> reach_and_top(const Scene& scene, double x, double y) {
  double reach = 0.0, top = 0.0;
  for (const SceneObject& object : scene.objects) {
    for (const Vec3& v : object.model->mesh.vertices) {
      const Vec3 p = transform_point(object.T_world_model, v);
      reach = std::max(reach, std::hypot(p.x() - x, p.y() - y));
      top = std::max(top, p.z());
    }
  }
  return {reach, top};
}

std::vector<PlannedScene> single_fruit_scenes(const std::vector<DatasetFruit>& fruits,
                                              const std::vector<FruitFacts>& facts,
                                              const ScanParams& params) {
  std::vector<PlannedScene> scenes;
  for (std::size_t i = 0; i < fruits.size(); ++i) {
    detail::Random rng(
        detail::mix_seed(params.seed, static_cast<std::uint64_t>(detail::Stream::kYaw), i));
    const double yaw = 2.0 * std::numbers::pi * rng.uniform();
    PlannedScene s;
    s.id = fruits[i].fruit_id;
    s.noise_index = i;
    const Mat4 T = place_on_table(fruits[i].model->mesh, facts[i].mass.centroid,
                                  facts[i].pose.R_world_model, yaw, 0.0, 0.0);
    s.scene.objects.push_back({fruits[i].model, T});
    s.fruit_of_object.push_back(i);
    s.target = transform_point(T, facts[i].mass.centroid);
    const auto [reach, top] = reach_and_top(s.scene, s.target.x(), s.target.y());
    s.crop = {s.target.x(), s.target.y(), reach + params.crop_margin_factor * reach};
    s.top_z = top;
    for (const double h : params.heights_m) {
      for (const double r : params.rolls_deg) s.views.emplace_back(h, r);
    }
    s.volume_cm3 = facts[i].mass.volume_m3 * kM3ToCm3;
    s.mass_g = fruits[i].density_g_cm3 * s.volume_cm3;
    scenes.push_back(std::move(s));
  }
  return scenes;
}

std::vector<PlannedScene> pile_scenes(const std::vector<DatasetFruit>& fruits,
                                      const std::vector<FruitFacts>& facts,
                                      const ScanParams& params) {
  std::vector<const Mesh*> meshes;
  std::vector<std::size_t> fruit_of_object;
  double largest_reach = 0.0;
  for (std::size_t i = 0; i < fruits.size(); ++i) {
    largest_reach = std::max(largest_reach, facts[i].reach_m);
    for (int c = 0; c < params.pile_copies; ++c) {
      meshes.push_back(&fruits[i].model->mesh);
      fruit_of_object.push_back(i);
    }
  }
  if (meshes.size() > 253) throw Error("scan: a pile holds at most 253 fruits");
  const int digits = params.pile_scenes >= 100 ? 3 : 2;
  std::vector<PlannedScene> scenes;
  for (int k = 0; k < params.pile_scenes; ++k) {
    PileParams pile = params.pile;
    pile.seed = detail::mix_seed(params.seed, static_cast<std::uint64_t>(detail::Stream::kPile),
                                 static_cast<std::uint64_t>(k));
    pile.lying = params.lying;
    pile.threads = params.render.threads;
    const PileResult built = build_pile(meshes, pile);
    PlannedScene s;
    char id[32];
    std::snprintf(id, sizeof id, "pile%0*d", digits, k + 1);
    s.id = id;
    s.noise_index = kPileSceneOffset + static_cast<std::uint64_t>(k);
    s.fruit_of_object = fruit_of_object;
    Eigen::AlignedBox3d box;
    for (std::size_t j = 0; j < meshes.size(); ++j) {
      s.scene.objects.push_back({fruits[fruit_of_object[j]].model, built.T_world_model[j]});
      for (const Vec3& v : meshes[j]->vertices)
        box.extend(transform_point(built.T_world_model[j], v));
      s.volume_cm3 += facts[fruit_of_object[j]].mass.volume_m3 * kM3ToCm3;
      s.mass_g += fruits[fruit_of_object[j]].density_g_cm3 *
                  facts[fruit_of_object[j]].mass.volume_m3 * kM3ToCm3;
    }
    s.target = Vec3(box.center().x(), box.center().y(), 0.0);
    auto [reach, top] = reach_and_top(s.scene, s.target.x(), s.target.y());
    if (params.frame_interval_s > 0.0) {
      // The pile passes under the camera: it looks at the middle of the path, and the disc
      // kept reaches the pile at either end of it.
      s.times_s = {0.0, params.frame_interval_s};
      s.belt_m_s = Vec3(params.belt_velocity_m_s.x(), params.belt_velocity_m_s.y(), 0.0);
      const Vec3 half_path = 0.5 * params.frame_interval_s * s.belt_m_s;
      s.target += half_path;
      reach += half_path.norm();
    }
    s.crop = {s.target.x(), s.target.y(), reach + params.crop_margin_factor * largest_reach};
    s.top_z = top;
    s.views.emplace_back(params.heights_m.front(), params.rolls_deg.front());
    scenes.push_back(std::move(s));
  }
  return scenes;
}

/// A distractor: a box or an upright cylinder of grey card, drawn from `rng`.
std::shared_ptr<const FruitModel> make_distractor(detail::Random& rng) {
  auto model = std::make_shared<FruitModel>();
  if (rng.uniform() < 0.5) {
    model->mesh =
        make_box(rng.uniform(0.03, 0.06), rng.uniform(0.03, 0.06), rng.uniform(0.02, 0.05));
  } else {
    model->mesh = make_cylinder(rng.uniform(0.015, 0.03), rng.uniform(0.03, 0.08), 48, 8);
  }
  model->appearance.albedo = {150, 150, 140};
  return model;
}

/// Frames: fruit drawn from `fruits` and distractors, each lying (fruit) or standing
/// (distractors) at a place drawn so that no two footprints come within frame_gap_m, the
/// camera tilted toward a drawn azimuth.
std::vector<PlannedScene> frame_scenes(const std::vector<DatasetFruit>& fruits,
                                       const std::vector<FruitFacts>& facts,
                                       const ScanParams& params) {
  const int digits = params.frame_scenes >= 100 ? 3 : 2;
  std::vector<PlannedScene> scenes;
  for (int k = 0; k < params.frame_scenes; ++k) {
    detail::Random rng(detail::mix_seed(params.seed,
                                        static_cast<std::uint64_t>(detail::Stream::kFrame),
                                        static_cast<std::uint64_t>(k)));
    PlannedScene s;
    char id[32];
    std::snprintf(id, sizeof id, "frame%0*d", digits, k + 1);
    s.id = id;
    s.noise_index = kFrameSceneOffset + static_cast<std::uint64_t>(k);
    const auto count = [&](int lo, int hi) {
      return lo + static_cast<int>(rng.uniform() * (hi - lo + 1) * (1 - 1e-12));
    };
    const int n_fruit = count(params.frame_fruits_min, params.frame_fruits_max);
    const int n_distractors = count(params.frame_distractors_min, params.frame_distractors_max);
    // Each object: model, its centroid and lying rotation, footprint radius.
    struct Item {
      std::shared_ptr<const FruitModel> model;
      Vec3 centroid;
      Mat3 R = Mat3::Identity();
      double reach = 0;
      std::string mesh;
      int fruit = -1;
    };
    std::vector<Item> items;
    for (int f = 0; f < n_fruit; ++f) {
      const auto i = static_cast<std::size_t>(rng.uniform() * static_cast<double>(fruits.size()) *
                                              (1 - 1e-12));
      items.push_back({fruits[i].model, facts[i].mass.centroid, facts[i].pose.R_world_model,
                       facts[i].reach_m, facts[i].mesh_file, static_cast<int>(i)});
    }
    for (int d = 0; d < n_distractors; ++d) {
      Item item;
      item.model = make_distractor(rng);
      item.centroid = mass_properties(item.model->mesh).centroid;
      for (const Vec3& v : item.model->mesh.vertices) {
        item.reach =
            std::max(item.reach, std::hypot(v.x() - item.centroid.x(), v.y() - item.centroid.y()));
      }
      item.mesh = "meshes/" + s.id + "_distractor" + std::to_string(d + 1) + ".ply";
      s.distractors.push_back(item.model);
      items.push_back(std::move(item));
    }
    // Places by rejection in a square that grows until every object fits.
    double area = 0;
    for (const Item& item : items) area += std::pow(2 * item.reach + params.frame_gap_m, 2);
    double half = 0.6 * std::sqrt(area);
    std::vector<Vec3> places;
    for (int attempt = 0; places.size() < items.size(); ++attempt) {
      if (attempt > 0 && attempt % 2000 == 0) {
        half *= 1.1;
        places.clear();
      }
      const std::size_t next = places.size();
      const Vec3 p(rng.uniform(-half, half), rng.uniform(-half, half), 0.0);
      bool clear = true;
      for (std::size_t j = 0; j < next && clear; ++j) {
        clear = (p - places[j]).norm() >= items[next].reach + items[j].reach + params.frame_gap_m;
      }
      if (clear) places.push_back(p);
    }
    for (std::size_t j = 0; j < items.size(); ++j) {
      const Mat4 T =
          place_on_table(items[j].model->mesh, items[j].centroid, items[j].R,
                         2.0 * std::numbers::pi * rng.uniform(), places[j].x(), places[j].y());
      s.scene.objects.push_back({items[j].model, T});
      s.object_meshes.push_back(items[j].mesh);
      s.fruit_of_object.push_back(items[j].fruit < 0 ? fruits.size()
                                                     : static_cast<std::size_t>(items[j].fruit));
      if (items[j].fruit >= 0) {
        const std::size_t i = static_cast<std::size_t>(items[j].fruit);
        s.volume_cm3 += facts[i].mass.volume_m3 * kM3ToCm3;
        s.mass_g += fruits[i].density_g_cm3 * facts[i].mass.volume_m3 * kM3ToCm3;
      }
    }
    s.target = Vec3::Zero();
    s.top_z = reach_and_top(s.scene, 0.0, 0.0).second;
    s.tilt_deg = rng.uniform(0.0, params.frame_tilt_max_deg);
    s.azimuth_deg = rng.uniform(0.0, 360.0);
    s.views.emplace_back(params.heights_m.front(), params.rolls_deg.front());
    scenes.push_back(std::move(s));
  }
  return scenes;
}

std::size_t write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  write_file_atomically(path, bytes);
  return bytes.size();
}

nlohmann::ordered_json matrix_json(const Mat4& T) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// A view's sensor and camera tilt: the scan's, or with domain randomisation drawn from the
/// view's own stream.
struct ViewDomain {
  NoiseParams noise;
  double tilt_deg = 0.0, azimuth_deg = 0.0;
};

ViewDomain view_domain(const ScanParams& params, const PlannedScene& s, std::size_t view) {
  detail::Random rng(detail::mix_seed(
      params.seed, static_cast<std::uint64_t>(detail::Stream::kDomain), s.noise_index, view));
  ViewDomain d;
  d.azimuth_deg = rng.uniform(0.0, 360.0);
  if (!params.domain_random) {
    d.noise = params.noise;
    d.tilt_deg = params.view_tilt_deg;
    return d;
  }
  const std::vector<NoiseModel> models = sensor_noise_models();
  const auto pick =
      std::min(models.size() - 1,
               static_cast<std::size_t>(rng.uniform() * static_cast<double>(models.size())));
  d.noise = noise_preset(models[pick]);
  d.noise.scale = params.domain_scale_min *
                  std::pow(params.domain_scale_max / params.domain_scale_min, rng.uniform());
  d.tilt_deg = rng.uniform(0.0, params.domain_tilt_max_deg);
  return d;
}

/// A view's light: the scan's render light, a preset, or with random lighting drawn from the
/// view's own stream (shared by a belt's frames: one camera, one light).
struct ViewLight {
  Light light;
  std::string name;  ///< empty without ScanParams::lighting
  double intensity = 1.0;
};

ViewLight view_light(const ScanParams& params, const PlannedScene& s, std::size_t view) {
  ViewLight out{params.render.light, "", 1.0};
  if (!params.lighting) return out;
  Lighting kind = *params.lighting;
  if (kind == Lighting::kRandom) {
    detail::Random rng(detail::mix_seed(
        params.seed, static_cast<std::uint64_t>(detail::Stream::kLight), s.noise_index, view));
    kind = rng.uniform() < 0.5 ? Lighting::kNeutral : Lighting::kWarm;
    out.intensity = rng.uniform(1.0 - params.light_jitter, 1.0 + params.light_jitter);
  }
  out.light = kind == Lighting::kWarm ? warm_light() : Light{};
  for (double& channel : out.light.rgb) channel *= out.intensity;
  out.name = lighting_name(kind);
  return out;
}

/// Maturity stages of every fruit of every view, balanced over the whole scan, and the
/// recoloured looks they need, made once per fruit and stage.
class StagePlan {
 public:
  StagePlan(const std::vector<DatasetFruit>& fruits, const std::vector<PlannedScene>& scenes,
            const ScanParams& params)
      : fruits_(fruits), seed_(params.seed) {
    if (!params.maturity) return;
    std::size_t slots = 0;
    for (const PlannedScene& s : scenes) {
      base_.push_back(slots);
      slots += s.views.size() * s.fruit_count(fruits.size());
    }
    stages_ = balanced_stages(slots, params.seed);
  }

  bool on() const { return !base_.empty(); }

  /// The stage of the `rank`-th fruit object of view `view` of scene `scene`.
  Maturity stage(std::size_t scene, std::size_t view, std::size_t fruits_in_view,
                 std::size_t rank) const {
    return stages_[base_[scene] + view * fruits_in_view + rank];
  }

  /// Fruit `fruit` in `stage`.
  std::shared_ptr<const Appearance> look(std::size_t fruit, Maturity stage) {
    auto& slot = looks_[{fruit, stage}];
    if (!slot) {
      const DatasetFruit& f = fruits_[fruit];
      slot = std::make_shared<const Appearance>(for_fruit(f, [&] {
        return recolour(
            *f.model, stage, colour_kind_of_path(f.source),
            detail::mix_seed(seed_, static_cast<std::uint64_t>(detail::Stream::kMaturity), fruit));
      }));
    }
    return slot;
  }

  /// Forget the looks made so far (a single fruit's scene is done: the next has other fruit).
  void forget() { looks_.clear(); }

 private:
  const std::vector<DatasetFruit>& fruits_;
  std::uint64_t seed_ = 0;
  std::vector<std::size_t> base_;  ///< per scene, its first slot in stages_
  std::vector<Maturity> stages_;
  std::map<std::pair<std::size_t, Maturity>, std::shared_ptr<const Appearance>> looks_;
};

/// The camera of one view: a frame's own tilt toward its target, or the view's tilt about the
/// point of the table below the target.
Camera view_camera(const ScanParams& params, const PlannedScene& s, double height, double roll,
                   const ViewDomain& domain) {
  if (s.tilt_deg != 0.0) {
    return {params.intrinsics,
            tilted_camera_pose(s.target, height, roll, s.tilt_deg, s.azimuth_deg)};
  }
  if (domain.tilt_deg != 0.0) {
    return {params.intrinsics, tilted_camera_pose(Vec3(s.target.x(), s.target.y(), 0.0), height,
                                                  roll, domain.tilt_deg, domain.azimuth_deg)};
  }
  return {params.intrinsics, top_down_camera_pose(s.target, height, roll)};
}

}  // namespace

FruitModel scale_to_mass(const FruitModel& model, double density_g_cm3, double mass_g) {
  if (!(density_g_cm3 > 0.0 && std::isfinite(density_g_cm3)) ||
      !(mass_g > 0.0 && std::isfinite(mass_g))) {
    throw Error("rig: density and mass must be positive numbers");
  }
  const MassProperties mass = mass_properties(model.mesh);
  const double factor = std::cbrt(mass_g / (density_g_cm3 * mass.volume_m3 * kM3ToCm3));
  FruitModel scaled = model;
  for (Vec3& v : scaled.mesh.vertices) v = mass.centroid + factor * (v - mass.centroid);
  return scaled;
}

FruitModel stretch_model(const FruitModel& model, const Vec3& factors) {
  if (!factors.allFinite() || !(factors.minCoeff() > 0.0)) {
    throw Error("rig: stretch factors must be positive numbers");
  }
  const Vec3 centroid = mass_properties(model.mesh).centroid;
  FruitModel stretched = model;
  for (Vec3& v : stretched.mesh.vertices) v = centroid + (v - centroid).cwiseProduct(factors);
  return stretched;
}

Vec3 draw_stretch(std::uint64_t seed, int index, double amount) {
  if (!(amount >= 0.0 && amount < 1.0)) throw Error("rig: stretch must be in [0, 1)");
  detail::Random rng(detail::mix_seed(seed, static_cast<std::uint64_t>(detail::Stream::kStretch),
                                      static_cast<std::uint64_t>(index)));
  Vec3 factors;
  for (int k = 0; k < 3; ++k) factors[k] = rng.uniform(1.0 - amount, 1.0 + amount);
  return factors;
}

double draw_mass_g(std::uint64_t seed, int index, double min_g, double max_g) {
  if (!(min_g > 0.0 && min_g <= max_g && std::isfinite(max_g))) {
    throw Error("rig: mass range needs 0 < min <= max grams");
  }
  detail::Random rng(detail::mix_seed(seed, static_cast<std::uint64_t>(detail::Stream::kMass),
                                      static_cast<std::uint64_t>(index)));
  return rng.uniform(min_g, max_g);
}

Lighting parse_lighting(std::string_view name) {
  for (const Lighting l : {Lighting::kNeutral, Lighting::kWarm, Lighting::kRandom}) {
    if (name == lighting_name(l)) return l;
  }
  throw Error("unknown lighting '" + std::string(name) + "' (expected neutral, warm or random)");
}

std::string lighting_name(Lighting lighting) {
  return lighting == Lighting::kNeutral ? "neutral"
         : lighting == Lighting::kWarm  ? "warm"
                                        : "random";
}

std::string format_manifest(const std::vector<ScanView>& views) {
  const bool maturity = std::any_of(views.begin(), views.end(),
                                    [](const ScanView& v) { return v.maturity.has_value(); });
  const bool light = std::any_of(views.begin(), views.end(),
                                 [](const ScanView& v) { return v.light.has_value(); });
  CsvTable table;
  table.header = {"file", "mass_g", "volume_cm3", "fruit_id", "height_m", "roll_deg"};
  if (maturity) table.header.push_back("maturity");
  if (light) table.header.push_back("light");
  for (const ScanView& v : views) {
    table.rows.push_back({v.file, number(v.mass_g), number(v.volume_cm3), v.fruit_id,
                          number(v.height_m), number(v.roll_deg)});
    if (maturity) table.rows.back().push_back(v.maturity.value_or(""));
    if (light) table.rows.back().push_back(v.light.value_or(""));
  }
  return format_csv(table);
}

std::string format_poses(const std::vector<ScanView>& views) {
  nlohmann::ordered_json json = nlohmann::ordered_json::object();
  for (const ScanView& v : views) {
    nlohmann::ordered_json entry;
    entry["T_camera_world"] = matrix_json(v.T_camera_world);
    entry["objects"] = nlohmann::ordered_json::array();
    for (const ViewObject& o : v.objects) {
      entry["objects"].push_back(
          {{"mesh", o.mesh}, {"T_camera_model", matrix_json(o.T_camera_model)}});
      if (!o.maturity.empty()) entry["objects"].back()["maturity"] = o.maturity;
    }
    entry["noise"] = {{"model", v.noise_model}, {"scale", v.noise_scale}};
    entry["tilt_deg"] = v.tilt_deg;
    if (v.light) entry["light"] = {{"model", *v.light}, {"intensity", v.light_intensity}};
    if (v.t_s) {
      entry["t_s"] = *v.t_s;
      entry["belt_mm_s_camera"] = {v.belt_mm_s_camera.x(), v.belt_mm_s_camera.y(),
                                   v.belt_mm_s_camera.z()};
    }
    json[v.file] = std::move(entry);
  }
  return json.dump(1) + "\n";
}

ScanResult write_scan(const std::vector<DatasetFruit>& fruits, const std::filesystem::path& out,
                      const ScanParams& params) {
  // Everything that can fail on bad input happens before the first file is written.
  check_params(params);
  const std::vector<FruitFacts> facts = fruit_facts(fruits, params);
  ScanResult result;
  const Stopwatch pile_clock;
  const std::vector<PlannedScene> scenes =
      params.frame_scenes > 0  ? frame_scenes(fruits, facts, params)
      : params.pile_copies > 0 ? pile_scenes(fruits, facts, params)
                               : single_fruit_scenes(fruits, facts, params);
  result.pile_ms = params.pile_copies > 0 ? pile_clock.elapsed_ms() : 0.0;
  for (const PlannedScene& s : scenes) {
    for (const auto& [height, roll] : s.views) {
      if (!(height > s.top_z)) {
        throw Error("scan: camera height " + number(height) + " m is not above " + s.id +
                    ", whose top is at " + number(s.top_z) + " m");
      }
    }
  }
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw_file_error(out, "exists and is not a folder");
  }

  for (const char* folder : {"meshes", "clouds", "depth", "rgb", "labels"}) {
    std::filesystem::create_directories(out / folder);
  }
  for (std::size_t i = 0; i < fruits.size(); ++i) {
    write_mesh(out / facts[i].mesh_file, fruits[i].model->mesh);
    result.bytes_written += std::filesystem::file_size(out / facts[i].mesh_file);
  }
  for (const PlannedScene& s : scenes) {
    for (std::size_t d = 0; d < s.distractors.size(); ++d) {
      const std::filesystem::path mesh =
          out / "meshes" / (s.id + "_distractor" + std::to_string(d + 1) + ".ply");
      write_mesh(mesh, s.distractors[d]->mesh);
      result.bytes_written += std::filesystem::file_size(mesh);
    }
  }
  const WriteOptions cloud_encoding{Encoding::kBinaryLittleEndian, ScalarType::kFloat32};
  StagePlan stages(fruits, scenes, params);
  const bool single_fruit_scenes = params.frame_scenes == 0 && params.pile_copies == 0;
  RenderedView view;  // reused: fresh 6 MB buffers per view would cost page faults
  for (std::size_t scene_index = 0; scene_index < scenes.size(); ++scene_index) {
    const PlannedScene& s = scenes[scene_index];
    const std::size_t fruits_in_view = s.fruit_count(fruits.size());
    const bool belt = s.times_s.size() > 1;
    for (std::size_t step = 0; step < s.times_s.size(); ++step) {
      const Scene scene = s.at_step(step);
      Renderer renderer(scene, params.render);
      for (std::size_t k = 0; k < s.views.size(); ++k) {
        const auto [height, roll] = s.views[k];
        const ViewDomain domain = view_domain(params, s, k);
        const Camera camera = view_camera(params, s, height, roll, domain);
        const ViewLight light = view_light(params, s, k);
        if (params.lighting) renderer.set_light(light.light);
        ScanView record;
        record.T_camera_world = rigid_inverse(camera.T_world_camera);
        for (std::size_t j = 0, rank = 0; j < scene.objects.size(); ++j) {
          const std::string& mesh =
              s.object_meshes.empty() ? facts[s.fruit_of_object[j]].mesh_file : s.object_meshes[j];
          record.objects.push_back(
              {mesh, record.T_camera_world * scene.objects[j].T_world_model, ""});
          if (!stages.on() || s.fruit_of_object[j] >= fruits.size()) continue;
          const Maturity stage = stages.stage(scene_index, k, fruits_in_view, rank++);
          renderer.set_appearance(j, stages.look(s.fruit_of_object[j], stage));
          record.objects.back().maturity = maturity_name(stage);
          record.maturity = fruits_in_view == 1 ? record.objects.back().maturity : "";
        }
        Stopwatch clock;
        renderer.render(camera, view);
        result.render_ms += clock.elapsed_ms();

        clock.restart();
        NoiseParams noise = domain.noise;
        noise.seed =
            detail::mix_seed(params.seed, static_cast<std::uint64_t>(detail::Stream::kNoise),
                             s.noise_index + step * kTimeStepOffset, k);
        const std::vector<std::uint8_t> mask = crop_mask(view, s.crop);
        NoiseResult noisy = apply_noise(view, noise, &mask);
        PointCloud cloud = view_cloud(view, noisy.depth_m, mask);
        if (!params.cloud_colours) cloud.colors.clear();
        const DepthImage depth = view_depth_image(view, noisy.depth_m, mask);
        for (std::size_t i = 0; i < mask.size(); ++i) {
          if (mask[i] != 0 && noisy.depth_m[i] > 0.0 && view.label[i] > kLabelTable) {
            ++record.fruit_points;
          }
        }
        result.noise_ms += clock.elapsed_ms();

        clock.restart();
        const std::string stem =
            view_stem(s.id, height, roll) + (belt ? "_t" + std::to_string(step) : "");
        record.file = "clouds/" + stem + ".ply";
        result.bytes_written +=
            write_bytes(out / record.file, format_cloud(cloud, CloudFormat::kPly, cloud_encoding));
        const std::filesystem::path png = out / "depth" / (stem + ".png");
        const std::filesystem::path json = out / "depth" / (stem + ".json");
        write_depth_image(png, json, depth);
        result.bytes_written += std::filesystem::file_size(png) + std::filesystem::file_size(json);
        result.bytes_written += write_bytes(out / "rgb" / (stem + ".png"), encode_rgb_png(view));
        result.bytes_written +=
            write_bytes(out / "labels" / (stem + ".png"), encode_label_png(view, mask));
        result.write_ms += clock.elapsed_ms();

        record.mass_g = s.mass_g;
        record.volume_cm3 = s.volume_cm3;
        record.fruit_id = s.id;
        record.height_m = height;
        record.roll_deg = roll;
        record.noise_model = noise_model_name(noise.model);
        record.noise_scale = noise.scale;
        record.tilt_deg = s.tilt_deg != 0.0 ? s.tilt_deg : domain.tilt_deg;
        if (params.lighting) {
          record.light = light.name;
          record.light_intensity = light.intensity;
        }
        if (belt) {
          record.t_s = s.times_s[step];
          record.belt_mm_s_camera =
              1e3 * (record.T_camera_world.topLeftCorner<3, 3>() * s.belt_m_s);
        }
        record.points = cloud.size();
        // Keep the counts only: 420 views' depth would hold a gigabyte.
        std::vector<double>().swap(noisy.depth_m);
        record.noise = std::move(noisy);
        result.views.push_back(std::move(record));
      }
    }
    // A single fruit's looks are needed by its own scene only.
    if (single_fruit_scenes) stages.forget();
  }
  result.bytes_written += write_bytes(out / "poses.json", format_poses(result.views));
  result.bytes_written += write_bytes(out / "manifest.csv", format_manifest(result.views));
  return result;
}

}  // namespace fruitmesh::rig
