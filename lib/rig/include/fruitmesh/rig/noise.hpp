#pragma once
/// \file
/// Depth-sensor noise applied to a rendered view. Each model is a preset of one set of
/// mechanisms (axial noise, quantisation, dropout, grazing loss, flying pixels, stereo
/// occlusion and edge fattening, time-of-flight multipath, working range):
/// - `none`: the exact render;
/// - `sr300`: a short-range coded-light camera like the Intel RealSense SR300;
/// - `d435`: active stereo like the RealSense D435 (sigma_z = z^2 sigma_d / (f b), holes where
///   the second imager or the emitter cannot see, foreground fattening at depth edges);
/// - `tof`: a continuous-wave time-of-flight camera like the Kinect v2 (multipath bias where the
///   fruit meets the table, flying pixels at every depth edge);
/// - `gauss`: Gaussian axial noise sigma_ref (z / 0.3 m)^p, 2% dropout, flying pixels on
///   silhouettes.
/// docs/rig.md gives every parameter's source or reasoning. Seeded: the same view and seed give
/// the same noise, bit for bit (one std::mt19937_64 stream per view, drawn in pixel order).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fruitmesh/rig/render.hpp"

namespace fruitmesh::rig {

enum class NoiseModel { kNone, kSr300, kD435, kTof, kGauss };

/// "none", "sr300", "d435", "tof" or "gauss"; Error for anything else.
NoiseModel parse_noise_model(std::string_view name);
std::string noise_model_name(NoiseModel model);
/// Every model but `none`, in the order of the enum: what `--domain random` draws from.
std::vector<NoiseModel> sensor_noise_models();

/// The mechanisms and their constants. The defaults are the sr300 model; noise_preset gives
/// every model's.
struct NoiseParams {
  NoiseModel model = NoiseModel::kSr300;  ///< kNone returns the render's depth unchanged
  std::uint64_t seed = 1;                 ///< seeds this view's noise
  /// Multiplies the axial sigma of every model (a sensor better or worse than the preset).
  double scale = 1.0;

  /// Axial noise sigma_z = scale * sigma_ref * (z / z_ref)^p. For sr300, p = 2: triangulation
  /// turns a constant disparity error into a depth error growing with z^2 (Khoshelham and
  /// Elberink, Sensors 2012); sigma_ref 0.72 mm at 0.3 m gives 0.5 mm at 0.25 m, 1.0 mm at
  /// 0.35 m and 1.6 mm at 0.45 m over the SR300's 0.2-0.5 m sweet spot, an assumption of this
  /// rig rather than a measured SR300 figure (docs/rig.md).
  double axial_sigma_ref_m = 0.00072;
  double axial_ref_depth_m = 0.3;  ///< z_ref, see axial_sigma_ref_m
  double axial_exponent = 2.0;     ///< p, see axial_sigma_ref_m
  /// Active stereo (d435): when the baseline b is positive, sigma_ref comes from the stereo
  /// law sigma_z = z^2 sigma_d / (f b) with f the view's focal length in pixels, and pixels
  /// whose surface point the second imager (at +b along camera x) or the emitter (at
  /// +emitter_offset along x) cannot see are holes.
  double stereo_baseline_m = 0.0;
  double stereo_subpixel_px = 0.08;  ///< sigma_d: the matcher's disparity error, pixels
  double emitter_offset_m = 0.0;     ///< 0 = no emitter shadow test
  /// Foreground fattening (stereo): a pixel within this many pixels of a nearer surface across
  /// a depth edge takes that surface's depth, as a matching window that straddles the edge
  /// locks onto the foreground. 0 = off.
  int fatten_px = 0;
  /// Depth quantisation step: the SR300 reports depth in units of 1/8 mm (Zabatani et al. 2020).
  double quantisation_m = 0.000125;
  /// Share of valid pixels lost at random (speckle, weak returns): a small, assumed figure.
  double dropout_probability = 0.002;
  /// Grazing incidence: little light returns from surfaces seen edge-on. Pixels whose angle
  /// between ray and normal exceeds `grazing_start_deg` drop with a probability that rises
  /// linearly to 1 at `grazing_end_deg` (assumed values; they thin a fruit's silhouette rim as
  /// real scans show). Both 90: off.
  double grazing_start_deg = 70.0;
  double grazing_end_deg = 85.0;  ///< see grazing_start_deg
  /// A 4-neighbour depth difference above this marks a depth edge (fruit against table: a
  /// step of a centimetre or more; noise on a smooth surface stays far below 5 mm).
  double edge_jump_m = 0.005;
  /// Chance that a pixel on a depth edge becomes a flying pixel: its depth moves a uniform
  /// random fraction of the way to its farthest-differing neighbour's, as a footprint that
  /// straddles the edge mixes both surfaces (assumed value).
  double flying_probability = 0.3;
  /// Time-of-flight multipath (tof): light that bounces off the table before the fruit (or off
  /// the fruit before the table) travels farther, so surfaces near the contact read deeper:
  /// bias = multipath_bias * exp(-d / multipath_decay), d the object point's height above the
  /// table or the table point's distance from the nearest object. 0 = off.
  double multipath_bias_m = 0.0;
  double multipath_decay_m = 0.01;  ///< see multipath_bias_m
  /// Working range (SR300: librealsense camera_specs.md, 0.2-1.5 m indoors); depth outside it
  /// is dropped.
  double min_range_m = 0.2;
  double max_range_m = 1.5;  ///< see min_range_m
};

/// A model's constants (docs/rig.md cites each); scale 1 and seed 1.
NoiseParams noise_preset(NoiseModel model);

/// Noisy depth plus what the noise did.
struct NoiseResult {
  std::vector<double> depth_m;       ///< width * height, 0 = no depth
  std::size_t flying = 0;            ///< pixels moved toward a neighbour across a depth edge
  std::size_t fattened = 0;          ///< pixels given a nearer neighbour's depth (stereo)
  std::size_t multipath = 0;         ///< pixels read deeper by more than a tenth of a millimetre
  std::size_t dropped_occluded = 0;  ///< unseen by the second imager or the emitter (stereo)
  std::size_t dropped_random = 0;    ///< lost at random
  std::size_t dropped_grazing = 0;   ///< lost to grazing incidence
  std::size_t dropped_range = 0;     ///< outside the working range
};

/// Axial noise sigma at depth z for these parameters (0 for the `none` model), metres;
/// `focal_px` is the camera's focal length, needed by the stereo law (Error if it is not
/// positive then).
double axial_sigma_m(double depth_m, const NoiseParams& params, double focal_px = 0.0);

/// Error for parameters out of range (negative sigma, scale, step or bias, probabilities
/// outside [0, 1], grazing angles not increasing within [0, 90], an empty working range).
void check_noise_params(const NoiseParams& params);

/// Applies the model to a rendered view's depth; Error as check_noise_params says. With a
/// `mask` (width * height, 0 = skip), only pixels with a non-zero entry get noise and draws,
/// the rest come back 0: a dataset noises only the pixels it keeps. The same view, parameters
/// and mask give the same result.
NoiseResult apply_noise(const RenderedView& view, const NoiseParams& params,
                        const std::vector<std::uint8_t>* mask = nullptr);

}  // namespace fruitmesh::rig
