#pragma once
/// \file
/// Scanned datasets with ground truth: paper 000 Sec. III's protocol (each fruit lying on the
/// table, the camera straight above it at 0.25, 0.35 and 0.45 m and rolled 0 to 90 degrees in
/// 15 degree steps: 21 views a fruit), or piles. write_scan lays out a folder as docs/rig.md
/// describes: manifest.csv (docs/cli.md's columns), poses.json, the truth meshes, and for every
/// view a cloud (binary PLY, camera frame), a depth PNG with its intrinsics JSON, an RGB PNG and
/// a label PNG.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/maturity.hpp"
#include "fruitmesh/rig/model.hpp"
#include "fruitmesh/rig/noise.hpp"
#include "fruitmesh/rig/pile.hpp"
#include "fruitmesh/rig/render.hpp"
#include "fruitmesh/rig/scene.hpp"

namespace fruitmesh::rig {

/// Density of ripe strawberries, g/cm^3: close to water (unripe berries float, ripe ones
/// sink), 0.95 as the project's documented default; never a value fitted to the hollow YCB
/// replicas (0.23-0.39 g/cm^3).
inline constexpr double kStrawberryDensityGCm3 = 0.95;
/// Density of pears, g/cm^3: their flesh holds far less air than an apple's; about water.
inline constexpr double kPearDensityGCm3 = 1.0;

/// One fruit of a dataset.
struct DatasetFruit {
  std::string fruit_id;  ///< names its files and manifest rows ("fruit03")
  std::string source;    ///< where it came from (a path, "synthetic pear 3"): error messages name
                         ///< it, and it chooses the maturity colours (colour_kind_of_path)
  std::shared_ptr<const FruitModel> model;        ///< must be a closed mesh
  double density_g_cm3 = kStrawberryDensityGCm3;  ///< mass = density * true volume
};

/// The light of a scan's views: `random` draws each view's light (neutral or warm) and its
/// brightness from the seed.
enum class Lighting { kNeutral, kWarm, kRandom };

/// "neutral", "warm" or "random"; Error for anything else.
Lighting parse_lighting(std::string_view name);
std::string lighting_name(Lighting lighting);

/// The model scaled uniformly about its centroid so that density * volume = mass_g.
/// Error for an open mesh or non-positive values.
FruitModel scale_to_mass(const FruitModel& model, double density_g_cm3, double mass_g);

/// The model stretched about its centroid by `factors` along its own x, y and z axes: a new
/// shape of the same kind (a YCB scan made longer, flatter or wider). Error unless every factor
/// is a positive number.
FruitModel stretch_model(const FruitModel& model, const Vec3& factors);

/// Seeded per-axis stretch factors for fruit `index`, each uniform in [1 - amount, 1 + amount];
/// independent of other fruits. Error unless 0 <= amount < 1.
Vec3 draw_stretch(std::uint64_t seed, int index, double amount);

/// A seeded mass for fruit `index`, uniform in [min_g, max_g]; independent of other fruits.
double draw_mass_g(std::uint64_t seed, int index, double min_g, double max_g);

struct ScanParams {
  std::vector<double> heights_m{0.25, 0.35, 0.45};           ///< camera above the table, paper
                                                             ///< 000 Sec. III
  std::vector<double> rolls_deg{0, 15, 30, 45, 60, 75, 90};  ///< turns about the optical axis,
                                                             ///< paper 000 Sec. III
  NoiseParams noise;  ///< model and constants; its seed is replaced by one per view
  /// Views of single fruit and piles: the camera tilted this far from the table normal about
  /// the point below the target, toward an azimuth drawn per view, at the view's height as its
  /// distance (a tilted table seen by a level camera is the same view). 0: straight down.
  double view_tilt_deg = 0.0;
  /// Domain randomisation: every view draws its sensor from noise_preset's models
  /// (sensor_noise_models, uniformly), its noise scale log-uniformly in [domain_scale_min,
  /// domain_scale_max] and its tilt uniformly in [0, domain_tilt_max_deg]; `noise` and
  /// `view_tilt_deg` are then unused.
  bool domain_random = false;
  double domain_scale_min = 0.5;                     ///< see domain_random
  double domain_scale_max = 2.0;                     ///< see domain_random
  double domain_tilt_max_deg = 20.0;                 ///< see domain_random
  std::uint64_t seed = 1;                            ///< seeds yaws, noise and piles
  Intrinsics intrinsics = sr300_depth_intrinsics();  ///< the depth camera
  RenderParams render;                               ///< threads and shading
  LyingPoseParams lying;                             ///< how a fruit lies on the table
  /// Table kept around a fruit (or pile): a disc of radius r + factor * r_max, with r the
  /// fruit's (pile's) largest horizontal reach from the optical axis and r_max the largest
  /// fruit's. 1 makes the disc 2 fruit widths across for one fruit, a ring of table one fruit
  /// radius wide: three times the fruit's area, ample for a RANSAC plane, and views of about
  /// 4,000 to 15,000 points, the size of the crops paper 000's pipeline works on.
  double crop_margin_factor = 1.0;
  bool cloud_colours = false;  ///< per-point RGB in the cloud PLY: 25% larger files, and the
                               ///< RGB PNG already holds the same colours pixel for pixel
  int pile_copies = 0;         ///< 0: one fruit per scene; N: N copies of every fruit in each pile
  int pile_scenes = 1;         ///< piles to make (with pile_copies > 0); one view each, the first
                               ///< height and the first roll, above the pile's centre
  PileParams pile;             ///< dropping; its seed is replaced by one per scene
  /// Frames: several fruit apart on the table among distractors, as a grading line's camera
  /// sees them. 0: off; K: K frames, one view each at the first height (the camera's distance
  /// to the group's centre) and the first roll, tilted and uncropped.
  int frame_scenes = 0;
  int frame_fruits_min = 3, frame_fruits_max = 6;  ///< fruit a frame, drawn from the fruits
  int frame_distractors_min = 2, frame_distractors_max = 4;  ///< boxes and cylinders a frame
  double frame_tilt_max_deg = 40.0;  ///< camera tilt from the table normal, uniform in [0, max]
  double frame_gap_m = 0.01;         ///< least gap between two objects' footprints
  /// Maturity: every fruit of every view gets a stage, balanced over all (fruit, view) pairs
  /// in a seeded order (balanced_stages), and is rendered in that stage's colours (recolour,
  /// with each fruit's own variation and spots drawn from the seed and its index; a
  /// strawberry's colours when the fruit's source names one, colour_kind_of_path).
  bool maturity = false;
  /// The views' light; empty: `render.light` (neutral unless changed), not recorded.
  std::optional<Lighting> lighting;
  double light_jitter = 0.15;  ///< random lighting: brightness x a factor in [1 - j, 1 + j]
  /// A belt under piles: with frame_interval_s > 0 every pile is seen twice by the same camera,
  /// at t = 0 and at t = frame_interval_s, every fruit moved by belt_velocity_m_s * t (world x
  /// and y, in the table plane). The camera looks at the middle of the pile's path, and the
  /// kept disc of table covers the pile at both times.
  Eigen::Vector2d belt_velocity_m_s = Eigen::Vector2d::Zero();
  double frame_interval_s = 0.0;  ///< 0: no belt
};

/// An object in a view, as poses.json records it.
struct ViewObject {
  std::string mesh;                        ///< truth mesh, relative to the dataset folder
  Mat4 T_camera_model = Mat4::Identity();  ///< model coordinates (of that file) to camera
  std::string maturity;                    ///< its stage's name; empty: none (or a distractor)
};

/// One view written.
struct ScanView {
  std::string file;       ///< the cloud, relative to the dataset folder
  double mass_g = 0;      ///< the fruit's (a pile's: all its fruits') true mass
  double volume_cm3 = 0;  ///< true volume, likewise
  std::string fruit_id;   ///< the fruit's id, or the pile's ("pile02")
  double height_m = 0;    ///< camera above the table
  double roll_deg = 0;    ///< camera roll
  Mat4 T_camera_world = Mat4::Identity();
  std::vector<ViewObject> objects;
  std::size_t points = 0;        ///< in the cloud
  std::size_t fruit_points = 0;  ///< of them, on fruit (by the noise-free label)
  NoiseResult noise;             ///< what the noise did (depth not kept)
  std::string noise_model;       ///< the sensor of this view (noise_model_name)
  double noise_scale = 1.0;      ///< its axial-noise scale
  double tilt_deg = 0.0;         ///< the camera's tilt from the table normal
  /// The manifest's maturity cell, with ScanParams::maturity: the stage of a view of one
  /// fruit; empty for a view of several (their stages are the objects').
  std::optional<std::string> maturity;
  std::optional<std::string> light;      ///< the view's light (neutral, warm), with lighting
  double light_intensity = 1.0;          ///< its brightness factor
  std::optional<double> t_s;             ///< belt: the view's time, 0 or the frame interval
  Vec3 belt_mm_s_camera = Vec3::Zero();  ///< belt: its velocity in the view's camera frame
};

struct ScanResult {
  std::vector<ScanView> views;
  std::size_t bytes_written = 0;  ///< every file of the folder
  double render_ms = 0;           ///< ray casting, summed over views
  double noise_ms = 0;            ///< noise, crop and cloud, summed
  double write_ms = 0;            ///< encoding and writing, summed
  double pile_ms = 0;             ///< building piles
};

/// Checks everything first (fruits closed, ids unique and usable as file names, parameters in
/// range, every camera above its scene's top, `out` not a file) and throws Error before
/// writing anything; then writes the folder (each file atomically; manifest.csv and poses.json
/// last, so a folder without them is incomplete).
ScanResult write_scan(const std::vector<DatasetFruit>& fruits, const std::filesystem::path& out,
                      const ScanParams& params = {});

/// Error (one line, naming the fruit's source) unless there is a fruit, and each has a model,
/// a positive density and an id usable as a file name that no other fruit has.
void check_fruits(const std::vector<DatasetFruit>& fruits);

/// The manifest.csv text of these views (docs/cli.md's columns: file, mass_g, then volume_cm3,
/// fruit_id, height_m, roll_deg; then `maturity` when any view has one, and `light` when any
/// view has one).
std::string format_manifest(const std::vector<ScanView>& views);

/// The poses.json text: for every view, keyed by its `file` (as the manifest has it),
/// {"T_camera_world": 4x4, "objects": [{"mesh": file, "T_camera_model": 4x4}], "noise":
/// {"model": name, "scale": s}, "tilt_deg": t}, rows first; an object with a stage also has
/// "maturity": name; a view with a light has "light": {"model": name, "intensity": f}; a belt
/// view has "t_s": t and "belt_mm_s_camera": [x, y, z].
std::string format_poses(const std::vector<ScanView>& views);

}  // namespace fruitmesh::rig
