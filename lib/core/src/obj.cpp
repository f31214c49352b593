// Wavefront OBJ: `v x y z [w]` vertices and `f` faces whose corners are `i`, `i/t`, `i//n` or
// `i/t/n` (1-based, negative counts back from the last vertex). Texture coordinates, normals,
// groups, materials and smoothing groups are read past; polygons are returned whole. A line
// ending in a backslash goes on in the next one (the specification's line continuation, which
// exporters such as Rhino's use for long faces).

#include <string>
#include <vector>

#include "formats.hpp"
#include "parse_util.hpp"

namespace fruitmesh::detail {

PolygonMesh parse_obj(std::string_view bytes, const std::string& name) {
  require_text(bytes, name, "OBJ");
  TextCursor text(bytes, name);
  PolygonMesh mesh;
  std::vector<std::uint32_t> corners;
  std::string joined;  // a statement continued over several lines
  while (!text.at_end()) {
    std::string_view line = text.next_line();
    if (line.ends_with('\\')) {
      // The backslash stands for the line break: the parts are joined with a space. At the end
      // of the file the statement goes on into nothing.
      joined.clear();
      while (line.ends_with('\\')) {
        joined.append(line.substr(0, line.size() - 1));
        joined += ' ';
        line = text.next_line();
      }
      joined.append(line);
      line = joined;
    }
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    std::string_view first[1];  // the keyword alone: most lines need nothing more split
    if (split_words(line, first) == 0) continue;
    const std::string_view keyword = first[0];
    if (keyword == "v") {
      std::string_view words[4];
      if (split_words(line, words) < 4) text.fail("OBJ vertex needs three coordinates");
      mesh.vertices.emplace_back(text.parse_double(words[1], "x"), text.parse_double(words[2], "y"),
                                 text.parse_double(words[3], "z"));
    } else if (keyword == "f") {
      corners.clear();
      TextCursor face(line.substr(line.find('f') + 1), name);
      for (std::string_view corner = face.next_token(); !corner.empty();
           corner = face.next_token()) {
        const std::string_view index_text = corner.substr(0, corner.find('/'));
        const long long index = text.parse_int<long long>(index_text, "a face corner");
        const long long count = static_cast<long long>(mesh.vertices.size());
        // Negative indices count back from the latest vertex (OBJ spec).
        const long long zero_based = index > 0 ? index - 1 : count + index;
        if (index == 0 || zero_based < 0 || zero_based >= count) {
          text.fail("OBJ face refers to vertex " + std::to_string(index) + " of " +
                    std::to_string(count));
        }
        corners.push_back(static_cast<std::uint32_t>(zero_based));
      }
      if (corners.size() < 3) text.fail("OBJ face has fewer than three corners");
      mesh.polygons.add(corners.data(), corners.size());
    }
    // Every other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) carries nothing a
    // triangle mesh keeps.
  }
  return mesh;
}

std::string format_obj(const Mesh& mesh) {
  std::string out = "# fruitmesh\n";
  for (const Vec3& v : mesh.vertices) {
    out += "v ";
    for (int k = 0; k < 3; ++k) {
      append_number(out, v[k]);
      out += k < 2 ? ' ' : '\n';
    }
  }
  for (const Triangle& t : mesh.faces) {
    out += "f " + std::to_string(t[0] + 1) + ' ' + std::to_string(t[1] + 1) + ' ' +
           std::to_string(t[2] + 1) + '\n';
  }
  return out;
}

}  // namespace fruitmesh::detail
