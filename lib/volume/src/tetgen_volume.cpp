#include "fruitmesh/volume/tetgen_volume.hpp"

#include <tetgen.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "face_cleanup.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"

namespace fruitmesh {
namespace {

constexpr const char* kFixedSwitches = "pzQM";
constexpr const char* kAllowedSwitchChars = "qaYOSTM0123456789./e-";

/// TetGen's terminatetetgen() codes (tetgen.h 1.5, "Terminate TetGen with a given exit code").
std::string tetgen_failure(int code) {
  switch (code) {
    case 1:
      return "TetGen ran out of memory";
    case 2:
      return "TetGen hit an internal error";
    case 3:
      return "TetGen found self-intersecting facets";
    case 4:
      return "TetGen found a feature below its tolerance (very small input feature size)";
    case 5:
      return "TetGen found two nearly coincident facets";
    case 10:
      return "TetGen refused the input (for example duplicated or degenerate facets)";
    default:
      return "TetGen failed with code " + std::to_string(code);
  }
}

/// Neumaier's compensated sum: the result is within about one rounding of the exact sum of the
/// rounded tetrahedron volumes, however many there are.
class CompensatedSum {
 public:
  void add(double term) {
    const double next = sum_ + term;
    compensation_ += std::abs(sum_) >= std::abs(term) ? (sum_ - next) + term : (term - next) + sum_;
    sum_ = next;
  }
  double value() const { return sum_ + compensation_; }

 private:
  double sum_ = 0, compensation_ = 0;
};

}  // namespace

TetgenResult tetgen_volume(const Mesh& mesh, const TetgenParams& params) {
  const MeshTopology topology = analyze_topology(mesh);
  if (!topology.closed) {
    throw Error("TetGen needs a closed surface (" + std::to_string(topology.boundary_edges) +
                " boundary edges)");
  }
  if (params.quality_switches.find_first_not_of(kAllowedSwitchChars) != std::string::npos) {
    throw Error("TetGen switches '" + params.quality_switches +
                "': only q, a, Y, O, S, T, M and numbers are accepted");
  }

  // Vertices at one position are one point (TetGen would merge them too); the faces that then
  // bound nothing (degenerate faces, opposite pairs) go, which changes no volume and spares
  // TetGen its "duplicated facets" refusal.
  const WeldResult welded = weld_coincident_vertices(mesh);
  std::vector<Triangle> faces = detail::clean_faces(welded.mesh.faces, true).faces;
  if (faces.empty()) throw Error("TetGen input: no face is left after welding");
  // libtet 1.5.0 frees its memory pools twice when it gives up (terminatetetgen() frees them,
  // then ~tetgenmesh() does again during unwinding), so its refusal of a self-intersecting
  // surface would be a crash, not an exception: that case is caught before TetGen runs.
  Mesh clean{welded.mesh.vertices, faces};
  if (self_intersects(clean)) {
    throw Error("TetGen needs a surface free of self-intersections (this one has some)");
  }

  // Only referenced vertices go in: a loose vertex inside would become a Steiner point.
  std::vector<int> index(clean.vertices.size(), -1);
  std::vector<Vec3> used;
  for (const Triangle& t : clean.faces) {
    for (const std::uint32_t v : t) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(used.size());
        used.push_back(clean.vertices[v]);
      }
    }
  }

  tetgenio in;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(used.size());
  in.pointlist = new REAL[3 * used.size()];
  for (std::size_t i = 0; i < used.size(); ++i) {
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = used[i][k];
  }
  in.numberoffacets = static_cast<int>(clean.faces.size());
  in.facetlist = new tetgenio::facet[clean.faces.size()];
  for (std::size_t i = 0; i < clean.faces.size(); ++i) {
    tetgenio::facet& facet = in.facetlist[i];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(facet.polygonlist);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = index[clean.faces[i][k]];
  }

  std::string switches = kFixedSwitches + params.quality_switches;
  tetgenbehavior behavior;
  if (!behavior.parse_commandline(switches.data())) {
    throw Error("TetGen switches '" + params.quality_switches + "' are not valid");
  }
  tetgenio out;
  try {
    tetrahedralize(&behavior, &in, &out);
  } catch (const int code) {
    // Reached only where TetGen gives up before its pools exist; later refusals hit the
    // double free described above.
    throw Error(tetgen_failure(code));
  }
  if (out.numberoftetrahedra <= 0 || out.numberofcorners < 4) {
    throw Error("TetGen produced no tetrahedra");
  }

  TetgenResult result;
  result.nodes = static_cast<std::size_t>(out.numberofpoints);
  result.tets = static_cast<std::size_t>(out.numberoftetrahedra);
  result.steiner_points = result.nodes > used.size() ? result.nodes - used.size() : 0;
  auto node = [&out](int i) {
    return Vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  };
  CompensatedSum sum;
  if (params.keep_tets) {
    result.mesh.nodes.reserve(result.nodes);
    for (int i = 0; i < out.numberofpoints; ++i) result.mesh.nodes.push_back(node(i));
    result.mesh.tets.reserve(result.tets);
  }
  const int corners = out.numberofcorners;
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    const int* c = out.tetrahedronlist + static_cast<std::ptrdiff_t>(corners) * t;
    const Vec3 o = node(c[0]);
    const double det = (node(c[1]) - o).dot((node(c[2]) - o).cross(node(c[3]) - o));
    sum.add(std::abs(det));
    if (params.keep_tets) {
      Tetrahedron tet{static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                      static_cast<std::uint32_t>(c[2]), static_cast<std::uint32_t>(c[3])};
      if (det < 0) std::swap(tet[2], tet[3]);
      result.mesh.tets.push_back(tet);
    }
  }
  result.volume_m3 = sum.value() / 6.0;
  return result;
}

std::string format_tets_medit(const TetMesh& tets) {
  std::ostringstream out;
  out.precision(17);
  out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << tets.nodes.size() << "\n";
  for (const Vec3& p : tets.nodes) out << p.x() << ' ' << p.y() << ' ' << p.z() << " 0\n";
  out << "Tetrahedra\n" << tets.tets.size() << "\n";
  for (const Tetrahedron& t : tets.tets) {
    out << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << ' ' << t[3] + 1 << " 0\n";
  }
  out << "End\n";
  return out.str();
}

std::string format_tets_vtk(const TetMesh& tets) {
  std::ostringstream out;
  out.precision(17);
  out << "# vtk DataFile Version 3.0\nfruitmesh tetrahedra\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      << "POINTS " << tets.nodes.size() << " double\n";
  for (const Vec3& p : tets.nodes) out << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  out << "CELLS " << tets.tets.size() << ' ' << 5 * tets.tets.size() << "\n";
  for (const Tetrahedron& t : tets.tets) {
    out << "4 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << t[3] << "\n";
  }
  out << "CELL_TYPES " << tets.tets.size() << "\n";
  for (std::size_t i = 0; i < tets.tets.size(); ++i) out << "10\n";
  return out.str();
}

void write_tets(const std::filesystem::path& path, const TetMesh& tets) {
  const std::string ext = lowercase_extension(path);
  if (ext == "mesh") {
    write_file_atomically(path, format_tets_medit(tets));
  } else if (ext == "vtk") {
    write_file_atomically(path, format_tets_vtk(tets));
  } else {
    throw_file_error(path, "tetrahedra are written as .mesh (MEDIT) or .vtk (legacy VTK)");
  }
}

}  // namespace fruitmesh
