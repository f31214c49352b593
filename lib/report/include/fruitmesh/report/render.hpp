#pragma once
/// \file
/// A closed mesh drawn as a small shaded picture for a report: a z-buffer rasteriser on the
/// CPU (orthographic, Lambert shading under a light at the eye), encoded as PNG and wrapped in
/// an inline SVG element, so a page stays one self-contained file whatever the mesh's size.

#include <string>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh::report {

/// How a mesh is looked at.
struct RenderParams {
  int size_px = 160;  ///< the picture is size_px x size_px
  /// The camera frame turned about its x axis by this much before projecting along z, so the
  /// side the camera never saw (where the strategies differ most) shows; 0 is the camera's view.
  double tilt_deg = 50;
};

/// The mesh's picture as an 8-bit grey PNG file: background white, faces grey by the cosine
/// between their normal and the view direction, faces seen from behind (an open mesh's inside)
/// drawn darker. Every face is drawn whatever its winding. Error when the mesh has no face or a
/// vertex that is not finite.
std::string render_mesh_png(const Mesh& mesh, const RenderParams& params = {});

/// `png` as an inline SVG element of its own size (an <image> with a base64 data URI) with the
/// accessible title `title`.
std::string png_svg(const std::string& png, int size_px, const std::string& title);

}  // namespace fruitmesh::report
