#pragma once
/// \file
/// A template mesh prepared for finding its instances in a scene (pile.hpp): surface samples,
/// descriptors, the point-pair model, its rests on a table and the sizes every detection
/// parameter is derived from.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/register/features.hpp"
#include "fruitmesh/register/registration.hpp"

namespace fruitmesh {

struct TemplateParams {
  double dense_spacing_factor = 0.01;    ///< ICP target samples are this share of the diameter
                                         ///< apart (1.4 mm for the YCB pear's 137 mm): about
                                         ///< the pixel pitch at 0.6 m, far below the noise
  double feature_spacing_factor = 0.04;  ///< descriptor voxel, share of the diameter (5.5 mm
                                         ///< for the pear): ~12 voxels across the fruit's width
  double pair_spacing_factor = 0.08;     ///< point-pair voting samples, share of the diameter
                                         ///< (11 mm for the pear). Measured: 0.06 voted twice
                                         ///< as long and found no more pears, 0.10 found fewer
  double fpfh_radius_factor = 5.0;       ///< FPFH radius in feature voxels (Open3D's and PCL's
                                         ///< usual 5): wide enough to see the fruit's bend
  std::size_t normal_k = 16;             ///< neighbours for scene normals (eqs. 1-2): about a 2
                                         ///< voxel radius, wide against the noise
  std::uint64_t seed = 1;                ///< surface sampling seed
  int rest_starts = 200;                 ///< descents seeking the template's rests on a table
                                         ///< (core/rest.hpp): ~14 degrees apart, finer than
                                         ///< any rest's basin on a fruit
  bool fpfh = true;  ///< compute the template's FPFH: the FPFH detect methods need it, point-pair
                     ///< voting does not and skips its cost
  bool solid_volume = false;  ///< measure the closed mesh's volume (solid_volume_m3): a topology
                              ///< pass that `sort` needs for its picks and detection does not
};

/// A template mesh prepared for matching: dense surface samples with normals (the ICP target),
/// a voxel-averaged feature cloud with FPFH, and the sizes every detection parameter is
/// derived from. Building it costs more than a detection (docs/registration.md): build once,
/// detect in many scenes.
class PoseTemplate {
 public:
  /// Throws Error for a mesh without faces, with a face index out of range, a non-finite
  /// vertex, or zero area.
  explicit PoseTemplate(const Mesh& mesh, const TemplateParams& params = {});

  const KdTree& dense() const { return dense_; }                             ///< template frame
  const std::vector<Vec3>& dense_normals() const { return dense_normals_; }  ///< outward
  const std::vector<Vec3>& feature_points() const { return coarse_.points(); }
  /// The feature points' kd-tree: the ICP target while a pose is still rough.
  const KdTree& coarse() const { return coarse_; }
  const std::vector<Vec3>& feature_normals() const { return feature_normals_; }  ///< outward
  const std::vector<Fpfh>& features() const { return features_; }  ///< empty unless params.fpfh
  const PpfModel& pairs() const { return *ppf_; }  ///< point-pair model of the feature points
  const TemplateParams& params() const { return params_; }
  double diameter_m() const { return diameter_m_; }  ///< bounding-box diagonal
  double feature_spacing_m() const { return feature_spacing_m_; }
  double pair_spacing_m() const { return pair_spacing_m_; }
  double dense_spacing_m() const { return dense_spacing_m_; }
  double area_m2() const { return area_m2_; }
  double radius_m() const { return radius_m_; }    ///< farthest surface point from the centroid
  Vec3 centroid() const { return centroid_; }      ///< of the solid (of the surface if open)
  Vec3 long_axis() const { return axes_.col(0); }  ///< unit first principal axis of the surface
  Mat3 axes() const { return axes_; }              ///< principal axes, columns, long first
  Vec3 extents_m() const { return extents_m_; }    ///< surface extent along each of them
  /// The down directions (template frame, unit) of every rest on a level table, lowest
  /// centroid first: how the fruit can lie when nothing but the table holds it.
  const std::vector<Vec3>& rest_directions() const { return rest_directions_; }
  /// The centroid's height above the table in each rest (core/rest.hpp's h), same order.
  const std::vector<double>& rest_heights_m() const { return rest_heights_m_; }
  /// The solid's volume when params().solid_volume asked for it and the mesh is closed
  /// (mesh_topology.hpp), else empty.
  std::optional<double> solid_volume_m3() const {
    return solid_volume_m3_ >= 0 ? std::optional<double>(solid_volume_m3_) : std::nullopt;
  }

 private:
  friend void write_template_cache(const PoseTemplate&, std::uint64_t,
                                   const std::filesystem::path&);
  friend PoseTemplate parse_template_cache(std::string_view, std::uint64_t, const TemplateParams&,
                                           const std::filesystem::path&);
  PoseTemplate() : dense_({}), coarse_({}) {}
  /// The search structures over the samples: the two kd-trees and the point-pair model (built
  /// on the feature samples voxelized again at the pair spacing).
  /// The sample spacings, shares of the diameter (TemplateParams).
  void derive_spacings();
  void index(std::vector<Vec3> dense_points, std::vector<Vec3> dense_normals,
             std::vector<Vec3> feature_points);

  TemplateParams params_;
  KdTree dense_;
  std::vector<Vec3> dense_normals_;
  KdTree coarse_;
  std::vector<Vec3> feature_normals_;
  std::vector<Fpfh> features_;
  std::unique_ptr<PpfModel> ppf_;
  double diameter_m_ = 0, feature_spacing_m_ = 0, pair_spacing_m_ = 0, dense_spacing_m_ = 0,
         area_m2_ = 0;
  Vec3 centroid_ = Vec3::Zero();
  Mat3 axes_ = Mat3::Identity();
  Vec3 extents_m_ = Vec3::Zero();
  double radius_m_ = 0.0;
  std::vector<Vec3> rest_directions_;
  std::vector<double> rest_heights_m_;
  double solid_volume_m3_ = -1;  ///< negative: the mesh is open
};

/// The template cache (`register --template-cache`): a prepared template written once and read
/// back in later processes instead of prepared again, which costs more than reading it
/// (docs/registration.md, "Speed"). The file holds the cache format's version, `mesh_hash`
/// (file_hash of the mesh file the template was prepared from) and the TemplateParams, then
/// the samples, descriptors and rests; the search structures are rebuilt on reading, the same
/// ones the preparation built. Written atomically; Error naming the file when it cannot be.
void write_template_cache(const PoseTemplate& model, std::uint64_t mesh_hash,
                          const std::filesystem::path& file);
/// The template cached in `file`. Error naming the file when it is not a template cache, is
/// truncated or malformed, or is stale: written by another version of the format, from another
/// mesh (mesh_hash differs) or with other params.
PoseTemplate read_template_cache(const std::filesystem::path& file, std::uint64_t mesh_hash,
                                 const TemplateParams& params);
/// The same on the file's bytes, `name` standing for the file in errors.
PoseTemplate parse_template_cache(std::string_view bytes, std::uint64_t mesh_hash,
                                  const TemplateParams& params, const std::filesystem::path& name);
/// The template of the mesh file `mesh_file` (read as read_mesh reads it) with `params`: read
/// from `cache` when that file exists (Error when it is stale), else prepared and written there.
PoseTemplate cached_template(const std::filesystem::path& mesh_file,
                             const std::filesystem::path& cache, const TemplateParams& params);

}  // namespace fruitmesh
