// Mesh readers and writers: every format and encoding round-trips exactly; OBJ variants
// (vt/vn corners, negative indices, polygons) and STL welding read right; YCB meshes load.

#include <gtest/gtest.h>

#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

/// An ellipsoid moved off the origin: coordinates with full double mantissas.
Mesh sample_mesh() {
  Mesh mesh = make_ellipsoid(0.031, 0.027, 0.019, 2);
  for (Vec3& v : mesh.vertices) v += Vec3(0.1, -0.2, 0.35);
  return mesh;
}

/// The float nearest v. Out of line: GCC 12 at -O3 folds a vectorised pair of
/// double -> float -> double conversions away (lib/core/src/parse_util.hpp says more).
[[gnu::noinline]] double float_rounded(double v) { return static_cast<float>(v); }

/// Binary STL stores float32: the expected mesh is the float-rounded one.
Mesh rounded_to_float(Mesh mesh) {
  for (Vec3& v : mesh.vertices)
    v = Vec3(float_rounded(v.x()), float_rounded(v.y()), float_rounded(v.z()));
  return mesh;
}

void expect_same_mesh(const Mesh& expected, const Mesh& actual) {
  ASSERT_EQ(expected.vertices, actual.vertices);
  ASSERT_EQ(expected.faces, actual.faces);
}

struct MeshCase {
  MeshFormat format;
  Encoding encoding;
  ScalarType scalar;
};

class MeshRoundTrip : public ::testing::TestWithParam<MeshCase> {};

TEST_P(MeshRoundTrip, WriteThenReadGivesTheSameMesh) {
  const MeshCase c = GetParam();
  const bool float_file = c.scalar == ScalarType::kFloat32 ||
                          (c.format == MeshFormat::kStl && c.encoding != Encoding::kAscii);
  const Mesh mesh = float_file ? rounded_to_float(sample_mesh()) : sample_mesh();
  const std::string bytes = format_mesh(mesh, c.format, {c.encoding, c.scalar});
  const LoadedMesh loaded = parse_mesh(bytes, c.format, "roundtrip");
  // STL keeps no vertex order of its own: welding numbers vertices by first use, which is the
  // order of this mesh only if its faces first use vertices in index order. Compare
  // geometry face by face instead.
  if (c.format == MeshFormat::kStl) {
    ASSERT_EQ(loaded.mesh.num_faces(), mesh.num_faces());
    ASSERT_EQ(loaded.mesh.num_vertices(), mesh.num_vertices());
    for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(loaded.mesh.vertices[loaded.mesh.faces[f][k]], mesh.vertices[mesh.faces[f][k]]);
      }
    }
  } else {
    expect_same_mesh(mesh, loaded.mesh);
  }
}

std::string mesh_case_name(const ::testing::TestParamInfo<MeshCase>& info) {
  const char* formats[] = {"ply", "obj", "off", "stl"};
  const char* encodings[] = {"ascii", "le", "be"};
  return std::string(formats[static_cast<int>(info.param.format)]) + "_" +
         encodings[static_cast<int>(info.param.encoding)] + "_" +
         (info.param.scalar == ScalarType::kFloat32 ? "float" : "double");
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, MeshRoundTrip,
    ::testing::Values(
        MeshCase{MeshFormat::kPly, Encoding::kAscii, ScalarType::kFloat64},
        MeshCase{MeshFormat::kPly, Encoding::kBinaryLittleEndian, ScalarType::kFloat64},
        MeshCase{MeshFormat::kPly, Encoding::kBinaryBigEndian, ScalarType::kFloat64},
        MeshCase{MeshFormat::kPly, Encoding::kBinaryLittleEndian, ScalarType::kFloat32},
        MeshCase{MeshFormat::kPly, Encoding::kBinaryBigEndian, ScalarType::kFloat32},
        MeshCase{MeshFormat::kObj, Encoding::kAscii, ScalarType::kFloat64},
        MeshCase{MeshFormat::kOff, Encoding::kAscii, ScalarType::kFloat64},
        MeshCase{MeshFormat::kStl, Encoding::kAscii, ScalarType::kFloat64},
        MeshCase{MeshFormat::kStl, Encoding::kBinaryLittleEndian, ScalarType::kFloat32}),
    mesh_case_name);

TEST(ObjReader, ReadsCornerVariantsNegativeIndicesAndTriangulatesPolygons) {
  const std::string file =
      "mtllib fruit.mtl\no square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
      "vn 0 0 1\nusemtl skin\ns off\nf 1/1/1 2/2/1 3//1 4\nv 0 0 1\nf -1 -4 -5\n";
  const LoadedMesh loaded = parse_mesh(file, MeshFormat::kObj, "a.obj");
  ASSERT_EQ(loaded.mesh.num_vertices(), 5u);
  ASSERT_EQ(loaded.mesh.num_faces(), 3u);
  EXPECT_EQ(loaded.polygons_triangulated, 1u);
  EXPECT_EQ(loaded.mesh.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(loaded.mesh.faces[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(loaded.mesh.faces[2], (Triangle{4, 1, 0}));
}

// The OBJ specification lets a backslash at the end of a line continue the statement on the
// next line; Rhino's exporter writes long faces that way, with CRLF line ends.
/// The message of the Error that parsing `text` throws (empty when it parses).
std::string error_of(const std::string& text, MeshFormat format) {
  try {
    parse_mesh(text, format, "m");
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(TextReaders, ErrorsNameTheLineOfTheBadToken) {
  // Line 4 holds the bad token in each (the cursor is a line past a line it has read).
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", MeshFormat::kObj),
            "m: line 4: expected an integer for a face corner, found 'x'");
  EXPECT_EQ(error_of("OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", MeshFormat::kOff),
            "m: line 4: expected a number for z, found 'x'");
  // A statement continued over lines 2 and 3: the face is line 4.
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 \\\n0\nf 1 2 x\n", MeshFormat::kObj),
            "m: line 4: expected an integer for a face corner, found 'x'");
}

TEST(ObjReader, JoinsALineEndingInABackslashWithTheNext) {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n3\n";
  LoadedMesh loaded = parse_mesh(triangle, MeshFormat::kObj, "continued.obj");
  ASSERT_EQ(loaded.mesh.num_faces(), 1u);
  EXPECT_EQ(loaded.mesh.faces[0], (Triangle{0, 1, 2}));

  // A square over three lines with CRLF, the corners with texture and normal indices, and a
  // backslash on the last line of the file, which continues into nothing.
  const std::string square =
      "v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nvn 0 0 1\r\n"
      "f 1//1 2//1 \\\r\n3//1 \\\r\n4//1\r\nf 1 3 4 \\";
  loaded = parse_mesh(square, MeshFormat::kObj, "continued.obj");
  ASSERT_EQ(loaded.mesh.num_faces(), 3u);
  EXPECT_EQ(loaded.polygons_triangulated, 1u);
  EXPECT_EQ(loaded.mesh.faces[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(loaded.mesh.faces[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(loaded.mesh.faces[2], (Triangle{0, 2, 3}));

  // A backslash anywhere else is no continuation, and still no face corner.
  EXPECT_THROW(parse_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\ 2 3\n", MeshFormat::kObj, "b.obj"),
               Error);
}

TEST(OffReader, ReadsCountsOnTheMagicLineCommentsAndPolygons) {
  const std::string file = "OFF 4 1 0\n# a square\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n";
  const LoadedMesh loaded = parse_mesh(file, MeshFormat::kOff, "a.off");
  ASSERT_EQ(loaded.mesh.num_faces(), 2u);
  EXPECT_EQ(loaded.polygons_triangulated, 1u);
}

TEST(StlReader, WeldsCornersIntoAClosedMesh) {
  const Mesh box = make_box(0.02, 0.03, 0.04);
  for (bool binary : {false, true}) {
    const LoadedMesh loaded =
        parse_mesh(format_mesh(box, MeshFormat::kStl,
                               {binary ? Encoding::kBinaryLittleEndian : Encoding::kAscii}),
                   MeshFormat::kStl, "box.stl");
    EXPECT_EQ(loaded.mesh.num_vertices(), 8u);
    EXPECT_TRUE(analyze_topology(loaded.mesh).closed);
  }
}

TEST(StlReader, BinaryFileWhoseHeaderStartsWithSolidIsStillBinary) {
  Mesh box = make_box(0.5, 0.25, 2.0);  // float-exact coordinates
  std::string bytes = format_mesh(box, MeshFormat::kStl, {Encoding::kBinaryLittleEndian});
  bytes.replace(0, 11, "solid trick");
  const LoadedMesh loaded = parse_mesh(bytes, MeshFormat::kStl, "trick.stl");
  EXPECT_EQ(loaded.mesh.num_faces(), 12u);
}

TEST(MeshReaders, DropNonFiniteVerticesWithTheirFaces) {
  const std::string file = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 0\nf 1 2 3\nf 1 2 4\n";
  const LoadedMesh loaded = parse_mesh(file, MeshFormat::kObj, "nan.obj");
  EXPECT_EQ(loaded.dropped_nonfinite, 1u);
  EXPECT_EQ(loaded.mesh.num_vertices(), 3u);
  EXPECT_EQ(loaded.mesh.num_faces(), 1u);
}

TEST(MeshReaders, ReadTheYcbMeshesWithTheirOwnVertexIndexing) {
  for (const auto& path : test::ycb_meshes()) {
    const LoadedMesh loaded = read_mesh(path);
    // data/ycb/README.md: 8,194 vertices and 16,384 triangles each.
    EXPECT_EQ(loaded.mesh.num_vertices(), 8194u) << path;
    EXPECT_EQ(loaded.mesh.num_faces(), 16384u) << path;
  }
}

TEST(MeshIo, WriteFailsCleanlyOnUnknownExtension) {
  test::TempDir dir;
  EXPECT_THROW(write_mesh(dir / "mesh.3ds", make_box(1, 1, 1)), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace fruitmesh
