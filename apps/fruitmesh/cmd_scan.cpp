// fruitmesh scan MESH... --out DIR: the virtual RGB-D rig. Paper 000 Sec. III's protocol (each
// fruit lying on the table, the camera above it at three heights and seven rolls), or piles,
// from meshes or from the built-in strawberry and pear generator; see docs/rig.md.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/rig/all_sides.hpp"
#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/dataset.hpp"
#include "fruitmesh/rig/synthetic.hpp"

namespace fruitmesh::cli {
namespace {

/// Most views a roll range may ask for (a 0.1 degree step over a full turn).
constexpr double kMaxRolls = 3600;

struct ScanOptions {
  std::vector<std::string> meshes;
  std::string out;
  std::string heights = "0.25,0.35,0.45";
  std::string rolls = "0:90:15";
  std::string noise = "sr300";
  double noise_scale = 1.0;
  double gauss_sigma_mm = 0.5;
  double gauss_exponent = 2.0;
  std::string domain = "fixed";
  double tilt_deg = 0;
  std::uint64_t seed = 1;
  double density = 0;  // unless given: the fruit kind's documented default
  std::string synthetic;
  int count = 0;
  int pile = 0;
  int scenes = 1;
  double row_gap_mm = 0;
  std::string mass_range;
  double stretch = 0;
  int threads = 1;
  int frames = 0;
  std::string fruits_per_frame = "3:6";
  std::string distractors = "2:4";
  double tilt_max_deg = 40;
  std::string resolution;
  bool maturity = false;
  std::string light;      // empty: not given
  std::string belt_mm_s;  // empty: not given
  double frame_interval_ms = 0;
  bool frame_interval_given = false;
  int all_sides = 0;  // > 0: clouds of this many points from all sides instead of views
  double all_sides_sigma_mm = 0.5;
  bool json = false;
  bool scenes_given = false;
  bool pile_given = false;
  bool density_given = false;
};

double parse_number(const std::string& text, const std::string& option) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw Error(option + ": '" + text + "' is not a number");
  }
  return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t at = text.find(separator); at != std::string::npos;
       at = text.find(separator, start)) {
    parts.push_back(text.substr(start, at - start));
    start = at + 1;
  }
  parts.push_back(text.substr(start));
  return parts;
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  for (const std::string& part : split(text, ',')) values.push_back(parse_number(part, option));
  return values;
}

/// "A:B:S" (A to B inclusive in steps of S > 0) or a comma-separated list.
std::vector<double> parse_rolls(const std::string& text) {
  if (text.find(':') == std::string::npos) return parse_list(text, "--rolls");
  const std::vector<std::string> parts = split(text, ':');
  if (parts.size() != 3) throw Error("--rolls: expected START:STOP:STEP, got '" + text + "'");
  const double start = parse_number(parts[0], "--rolls"), stop = parse_number(parts[1], "--rolls"),
               step = parse_number(parts[2], "--rolls");
  if (!(step > 0)) throw Error("--rolls: step must be positive, got '" + parts[2] + "'");
  if (stop < start) throw Error("--rolls: stop " + parts[1] + " is below start " + parts[0]);
  // A step that lands on STOP up to rounding still includes it.
  const double steps = std::floor((stop - start) / step + 1e-9);
  if (steps + 1 > kMaxRolls) throw Error("--rolls: more than 3600 rolls");
  std::vector<double> rolls;
  for (int i = 0; i <= static_cast<int>(steps); ++i) rolls.push_back(start + i * step);
  return rolls;
}

std::pair<double, double> parse_mass_range(const std::string& text) {
  const std::vector<std::string> parts = split(text, ':');
  if (parts.size() != 2) throw Error("--mass-range: expected MIN:MAX grams, got '" + text + "'");
  const double lo = parse_number(parts[0], "--mass-range"),
               hi = parse_number(parts[1], "--mass-range");
  if (!(lo > 0 && lo <= hi)) throw Error("--mass-range: needs 0 < MIN <= MAX, got '" + text + "'");
  return {lo, hi};
}

/// "A:B" with whole numbers 0 <= A <= B.
std::pair<int, int> parse_int_range(const std::string& text, const std::string& option) {
  const std::vector<std::string> parts = split(text, ':');
  const double lo = parse_number(parts.front(), option), hi = parse_number(parts.back(), option);
  if (parts.size() > 2 || lo != std::floor(lo) || hi != std::floor(hi) || lo < 0 || hi < lo ||
      hi > 253) {
    throw Error(option + ": expected MIN:MAX whole numbers 0 <= MIN <= MAX <= 253, got '" + text +
                "'");
  }
  return {static_cast<int>(lo), static_cast<int>(hi)};
}

/// "WxH": the depth camera at that size with a RealSense D435's 87 x 58 degree depth field of
/// view (librealsense doc/camera_specs.md) and millimetre depth, as the D400 series writes it.
Intrinsics parse_resolution(const std::string& text) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) throw Error("--resolution: expected WxH, got '" + text + "'");
  const double w = parse_number(text.substr(0, x), "--resolution");
  const double h = parse_number(text.substr(x + 1), "--resolution");
  if (w != std::floor(w) || h != std::floor(h) || w < 16 || h < 16 || w > 4096 || h > 4096) {
    throw Error("--resolution: width and height must be whole numbers in 16..4096");
  }
  return rig::intrinsics_from_fov(static_cast<int>(w), static_cast<int>(h), 87.0, 58.0, 0.001);
}

std::string fruit_id(int index, int count) {
  const int width = count >= 1000 ? 4 : count >= 100 ? 3 : 2;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "fruit%0*d", width, index + 1);
  return buffer;
}

std::vector<rig::DatasetFruit> make_fruits(const ScanOptions& o) {
  const bool ranged = !o.mass_range.empty();
  const std::pair<double, double> range =
      ranged ? parse_mass_range(o.mass_range) : std::pair<double, double>{0, 0};
  std::vector<rig::DatasetFruit> fruits;
  const auto add = [&](rig::FruitModel model, std::string source, double density) {
    const int index = static_cast<int>(fruits.size());
    try {
      if (o.stretch > 0) {
        model = rig::stretch_model(model, rig::draw_stretch(o.seed, index, o.stretch));
      }
      if (ranged) {
        model = rig::scale_to_mass(model, density,
                                   rig::draw_mass_g(o.seed, index, range.first, range.second));
      }
    } catch (const Error& e) {
      throw Error(source + ": " + e.what());
    }
    const int total = o.synthetic.empty() ? static_cast<int>(o.meshes.size()) : o.count;
    fruits.push_back({fruit_id(index, total), std::move(source),
                      std::make_shared<const rig::FruitModel>(std::move(model)), density});
  };
  if (!o.synthetic.empty()) {
    const rig::FruitKind kind = rig::parse_fruit_kind(o.synthetic);
    const double density =
        o.density_given
            ? o.density
            : (kind == rig::FruitKind::kPear ? rig::kPearDensityGCm3 : rig::kStrawberryDensityGCm3);
    for (int i = 0; i < o.count; ++i) {
      rig::SyntheticParams params;
      params.kind = kind;
      params.seed = o.seed;
      params.index = i;
      add(rig::make_synthetic_fruit(params).model,
          "synthetic " + o.synthetic + " " + std::to_string(i + 1), density);
    }
  } else {
    const double density = o.density_given ? o.density : rig::kStrawberryDensityGCm3;
    for (const std::string& path : o.meshes) add(rig::load_fruit_model(path), path, density);
  }
  return fruits;
}

void check_usage(const ScanOptions& o) {
  if (o.synthetic.empty() == o.meshes.empty()) {
    throw Error("scan: give either MESH files or --synthetic strawberry|pear, not both");
  }
  if (!o.synthetic.empty() && o.count < 1) throw Error("scan: --synthetic needs --count N >= 1");
  if (o.synthetic.empty() && o.count != 0) throw Error("scan: --count goes with --synthetic");
  if (o.pile_given && o.pile < 1) throw Error("scan: --pile must be at least 1");
  if (o.scenes < 1) throw Error("scan: --scenes must be at least 1");
  if (o.scenes_given && o.pile == 0) throw Error("scan: --scenes goes with --pile N");
  if (o.row_gap_mm != 0 && o.pile == 0) throw Error("scan: --row-gap-mm goes with --pile N");
  if (!(o.row_gap_mm >= 0 && std::isfinite(o.row_gap_mm))) {
    throw Error("scan: --row-gap-mm must be a non-negative number of millimetres");
  }
  if (o.density_given && !(o.density > 0 && std::isfinite(o.density))) {
    throw Error("scan: --density must be a positive number of g/cm^3");
  }
  if (o.threads < 1) throw Error("scan: --threads must be at least 1");
  if (!(o.stretch >= 0 && o.stretch < 1)) throw Error("scan: --stretch must be in [0, 1)");
  if (o.frames < 0) throw Error("scan: --frames must be at least 0");
  if (!(o.noise_scale >= 0 && std::isfinite(o.noise_scale))) {
    throw Error("scan: --noise-scale must be a non-negative number");
  }
  if (!(o.gauss_sigma_mm >= 0 && std::isfinite(o.gauss_sigma_mm)) ||
      !(o.gauss_exponent >= 0 && std::isfinite(o.gauss_exponent))) {
    throw Error("scan: --gauss-sigma-mm and --gauss-exponent must be non-negative numbers");
  }
  if (!(o.tilt_deg >= 0 && o.tilt_deg < 90)) throw Error("scan: --tilt must be in [0, 90) degrees");
  if (o.tilt_deg != 0 && o.frames > 0) {
    throw Error("scan: --tilt is for views and piles; frames draw theirs up to --tilt-max");
  }
  if ((o.gauss_sigma_mm != 0.5 || o.gauss_exponent != 2.0) && o.noise != "gauss") {
    throw Error("scan: --gauss-sigma-mm and --gauss-exponent go with --noise gauss");
  }
  if (!o.belt_mm_s.empty() && o.pile == 0) throw Error("scan: --belt-mm-s goes with --pile N");
  if (!o.belt_mm_s.empty() && !o.frame_interval_given) {
    throw Error("scan: --belt-mm-s needs --frame-interval-ms DT");
  }
  if (o.frame_interval_given && o.belt_mm_s.empty()) {
    throw Error("scan: --frame-interval-ms goes with --belt-mm-s VX,VY");
  }
  if (o.frame_interval_given && !(o.frame_interval_ms > 0 && std::isfinite(o.frame_interval_ms))) {
    throw Error("scan: --frame-interval-ms must be a positive number of milliseconds");
  }
  if (o.domain == "random" && (o.noise != "sr300" || o.noise_scale != 1.0 || o.tilt_deg != 0)) {
    throw Error(
        "scan: --domain random draws the noise, its scale and the tilt per view; "
        "leave out --noise, --noise-scale and --tilt");
  }
}

/// scan --all-sides N: one cloud from all sides a fruit (rig/all_sides.hpp).
void run_all_sides(const ScanOptions& o, const Stopwatch& total) {
  if (o.all_sides < 1) throw Error("scan: --all-sides needs at least one point a cloud");
  if (o.pile_given || o.frames > 0 || o.maturity || !o.light.empty() || !o.belt_mm_s.empty() ||
      o.tilt_deg != 0 || o.domain != "fixed" || !o.resolution.empty()) {
    throw Error(
        "scan: --all-sides makes clouds, not camera views: it takes no --pile, --frames, "
        "--maturity, --light, --belt-mm-s, --tilt, --domain or --resolution");
  }
  rig::AllSidesParams params;
  params.points = static_cast<std::size_t>(o.all_sides);
  params.sigma_m = o.all_sides_sigma_mm * 1e-3;
  params.seed = o.seed;
  const std::vector<rig::DatasetFruit> fruits = make_fruits(o);
  const rig::ScanResult result = rig::write_all_sides(fruits, o.out, params);
  if (!o.json) {
    std::cout << o.out << ": " << result.views.size() << " clouds from all sides, " << params.points
              << " points each (noise " << o.all_sides_sigma_mm << " mm), "
              << static_cast<double>(result.bytes_written) / 1e6 << " MB, "
              << total.elapsed_ms() / 1000 << " s\n";
    return;
  }
  Json j;
  j["out"] = o.out;
  j["clouds"] = result.views.size();
  j["points"] = params.points;
  j["sigma_mm"] = o.all_sides_sigma_mm;
  j["bytes"] = result.bytes_written;
  j["manifest"] = (std::filesystem::path(o.out) / "manifest.csv").string();
  j["timings_ms"] = {{"total", total.elapsed_ms()}};
  print_json(j);
}

void run_scan(const ScanOptions& o) {
  Stopwatch total;
  check_usage(o);
  if (o.all_sides != 0) {
    run_all_sides(o, total);
    return;
  }
  rig::ScanParams params;
  params.heights_m = parse_list(o.heights, "--heights");
  params.rolls_deg = parse_rolls(o.rolls);
  params.noise = rig::noise_preset(rig::parse_noise_model(o.noise));
  params.noise.scale = o.noise_scale;
  if (params.noise.model == rig::NoiseModel::kGauss) {
    params.noise.axial_sigma_ref_m = o.gauss_sigma_mm * 1e-3;
    params.noise.axial_exponent = o.gauss_exponent;
  }
  params.domain_random = o.domain == "random";
  params.view_tilt_deg = o.tilt_deg;
  params.seed = o.seed;
  params.render.threads = o.threads;
  params.pile_copies = o.pile;
  params.pile_scenes = o.scenes;
  params.pile.row_gap_m = o.row_gap_mm * 1e-3;
  params.frame_scenes = o.frames;
  std::tie(params.frame_fruits_min, params.frame_fruits_max) =
      parse_int_range(o.fruits_per_frame, "--fruits-per-frame");
  std::tie(params.frame_distractors_min, params.frame_distractors_max) =
      parse_int_range(o.distractors, "--distractors");
  params.frame_tilt_max_deg = o.tilt_max_deg;
  if (!o.resolution.empty()) params.intrinsics = parse_resolution(o.resolution);
  params.maturity = o.maturity;
  if (!o.light.empty()) params.lighting = rig::parse_lighting(o.light);
  if (!o.belt_mm_s.empty()) {
    const std::vector<double> v = parse_list(o.belt_mm_s, "--belt-mm-s");
    if (v.size() != 2) throw Error("--belt-mm-s: expected VX,VY millimetres per second");
    params.belt_velocity_m_s = Eigen::Vector2d(v[0], v[1]) * 1e-3;
    params.frame_interval_s = o.frame_interval_ms * 1e-3;
  }
  const std::vector<rig::DatasetFruit> fruits = make_fruits(o);
  const rig::ScanResult result = rig::write_scan(fruits, o.out, params);

  const double views = static_cast<double>(result.views.size());
  if (!o.json) {
    std::cout << o.out << ": " << result.views.size() << " views of " << fruits.size() << " fruit"
              << (fruits.size() == 1 ? "" : "s") << " (noise "
              << (o.domain == "random" ? "random" : o.noise) << "), "
              << static_cast<double>(result.bytes_written) / 1e6 << " MB; render "
              << result.render_ms / views << " ms/view, total " << total.elapsed_ms() / 1000
              << " s\n";
    return;
  }
  Json j;
  j["out"] = o.out;
  j["views"] = result.views.size();
  j["fruits"] = fruits.size();
  j["noise"] = o.domain == "random" ? "random" : o.noise;
  j["bytes"] = result.bytes_written;
  j["manifest"] = (std::filesystem::path(o.out) / "manifest.csv").string();
  j["poses"] = (std::filesystem::path(o.out) / "poses.json").string();
  j["timings_ms"] = {{"render", result.render_ms},
                     {"noise", result.noise_ms},
                     {"write", result.write_ms},
                     {"pile", result.pile_ms},
                     {"total", total.elapsed_ms()}};
  print_json(j);
}

}  // namespace

void register_scan(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "scan",
      "Virtual RGB-D rig: render depth, RGB and clouds of fruit lying on a table (paper 000's "
      "21-view protocol) or of piles, with ground-truth volume, mass and poses",
      run_scan);
  cmd->add_option("MESH", o->meshes,
                  "Closed fruit meshes (.ply .obj .off .stl; OBJ textures "
                  "are used for the RGB image)");
  cmd->add_option("--out", o->out, "Dataset folder to write")->required();
  cmd->add_option("--heights", o->heights, "Camera heights above the table, m (comma list)")
      ->capture_default_str();
  cmd->add_option("--rolls", o->rolls, "Camera rolls, deg: START:STOP:STEP or a comma list")
      ->capture_default_str();
  cmd->add_option("--noise", o->noise, "Sensor noise model")
      ->check(CLI::IsMember({"sr300", "d435", "tof", "gauss", "none"}))
      ->capture_default_str();
  cmd->add_option("--noise-scale", o->noise_scale,
                  "Multiply the noise model's axial sigma by this factor")
      ->capture_default_str();
  cmd->add_option("--gauss-sigma-mm", o->gauss_sigma_mm,
                  "--noise gauss: axial sigma at 0.3 m, millimetres")
      ->capture_default_str();
  cmd->add_option("--gauss-exponent", o->gauss_exponent,
                  "--noise gauss: sigma grows as (z / 0.3 m)^EXPONENT")
      ->capture_default_str();
  cmd->add_option("--tilt", o->tilt_deg,
                  "Views and piles: camera tilt from the table normal, degrees, toward a "
                  "seeded azimuth per view")
      ->capture_default_str();
  cmd->add_option("--domain", o->domain,
                  "random: draw each view's noise model, scale (0.5-2) and tilt (0-20 deg) "
                  "from the seed")
      ->check(CLI::IsMember({"fixed", "random"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of yaws, shapes, masses, noise and piles")
      ->capture_default_str();
  cmd->add_option("--density", o->density,
                  "Fruit density, g/cm^3 (default 0.95; 1.0 for --synthetic pear)")
      ->each(mark_given(o->density_given));
  cmd->add_option("--synthetic", o->synthetic, "Generate fruit instead of reading meshes")
      ->check(CLI::IsMember({"strawberry", "pear"}));
  cmd->add_option("--count", o->count, "Number of synthetic fruits");
  cmd->add_option("--mass-range", o->mass_range,
                  "Scale each fruit to a seeded random mass in MIN:MAX grams");
  cmd->add_option("--stretch", o->stretch,
                  "Stretch each fruit along its own axes by seeded factors in [1 - S, 1 + S]: "
                  "new shapes from a few meshes (give one MESH several times)");
  cmd->add_option("--pile", o->pile, "Drop N copies of every fruit into one pile per scene")
      ->each(mark_given(o->pile_given));
  cmd->add_option("--scenes", o->scenes, "Number of pile scenes (with --pile)")
      ->each(mark_given(o->scenes_given));
  cmd->add_option("--row-gap-mm", o->row_gap_mm,
                  "With --pile: lay the fruits in a row on the table, each with a seeded yaw, "
                  "this many millimetres apart (along the row) instead of dropping them");
  cmd->add_option("--frames", o->frames,
                  "Frames: K scenes of several fruit apart on the table among boxes and "
                  "cylinders, seen by a tilted camera from the first height (docs/rig.md)");
  cmd->add_option("--fruits-per-frame", o->fruits_per_frame, "MIN:MAX fruit a frame")
      ->capture_default_str();
  cmd->add_option("--distractors", o->distractors, "MIN:MAX boxes and cylinders a frame")
      ->capture_default_str();
  cmd->add_option("--tilt-max", o->tilt_max_deg,
                  "Frames: camera tilt from the table normal, uniform in [0, MAX] degrees")
      ->capture_default_str();
  cmd->add_option("--resolution", o->resolution,
                  "WxH depth camera with a D435's 87 x 58 degree field of view, mm depth "
                  "(default: the SR300's 640x480)");
  cmd->add_flag("--maturity", o->maturity,
                "Give every fruit of every view a maturity stage (unmature, mature, overmature; "
                "a third each, seeded) and render it in that stage's colours");
  cmd->add_option("--light", o->light,
                  "RGB light: neutral (the default's), warm (tungsten tint, dimmer) or random "
                  "(either per view, brightness +-15%); recorded in the manifest")
      ->check(CLI::IsMember({"neutral", "warm", "random"}));
  cmd->add_option("--belt-mm-s", o->belt_mm_s,
                  "With --pile: a belt moving the fruit at VX,VY mm/s (world x, y on the table); "
                  "every pile is seen at t = 0 and t = --frame-interval-ms");
  cmd->add_option("--frame-interval-ms", o->frame_interval_ms,
                  "With --belt-mm-s: time between a pile's two frames, milliseconds")
      ->each(mark_given(o->frame_interval_given));
  cmd->add_option("--all-sides", o->all_sides,
                  "Instead of views: one cloud of N points over each fruit's whole surface, as a "
                  "turntable or photogrammetry fuses it (docs/rig.md)");
  cmd->add_option("--all-sides-sigma-mm", o->all_sides_sigma_mm,
                  "--all-sides: Gaussian noise per axis, millimetres")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Rendering threads")->capture_default_str();
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
