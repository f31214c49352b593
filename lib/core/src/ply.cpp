// PLY (Stanford polygon file format), ascii and binary in both byte orders. Reads any element
// layout: the vertex element's x, y, z (plus normals and colours for clouds) and the face
// element's vertex_indices list; every other property and element is skipped, lists included.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "formats.hpp"
#include "parse_util.hpp"

namespace fruitmesh::detail {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ply_type_from_name(std::string_view name) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

/// What reading a type takes: its size and the decoder of one binary value of it.
struct PlyTypeTraits {
  PlyType type;
  std::size_t size;
  double (*load)(const char* bytes, bool swap);
};

template <typename T>
constexpr PlyTypeTraits traits_of(PlyType type) {
  return {type, sizeof(T), &load_binary<T>};
}

/// Every type's C++ counterpart, in the order of PlyType.
constexpr PlyTypeTraits kPlyTypes[] = {
    traits_of<std::int8_t>(PlyType::kInt8),   traits_of<std::uint8_t>(PlyType::kUint8),
    traits_of<std::int16_t>(PlyType::kInt16), traits_of<std::uint16_t>(PlyType::kUint16),
    traits_of<std::int32_t>(PlyType::kInt32), traits_of<std::uint32_t>(PlyType::kUint32),
    traits_of<float>(PlyType::kFloat32),      traits_of<double>(PlyType::kFloat64)};

static_assert(
    [] {
      for (std::size_t i = 0; i < std::size(kPlyTypes); ++i) {
        if (kPlyTypes[i].type != static_cast<PlyType>(i)) return false;
      }
      return std::size(kPlyTypes) == static_cast<std::size_t>(PlyType::kFloat64) + 1;
    }(),
    "kPlyTypes lists every PlyType in its order");

const PlyTypeTraits& traits(PlyType type) { return kPlyTypes[static_cast<std::size_t>(type)]; }

std::size_t ply_type_size(PlyType type) { return traits(type).size; }

bool ply_type_is_integer(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the value type (of the items, for a list)
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyEncoding { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
};

PlyHeader parse_header(std::string_view bytes, const std::string& name) {
  TextCursor text(bytes, name);
  if (text.next_line() != "ply") throw Error(name + ": not a PLY file (no 'ply' magic line)");
  PlyHeader header;
  bool have_format = false;
  while (true) {
    if (text.at_end()) throw Error(name + ": PLY header has no end_header line");
    std::string_view words[5];
    const std::size_t n = split_words(text.next_line(), words);
    if (n == 0) continue;
    const std::string_view keyword = words[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (n < 3) text.fail("PLY format line needs an encoding and a version");
      if (words[1] == "ascii") {
        header.encoding = PlyEncoding::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.encoding = PlyEncoding::kBinaryLittle;
      } else if (words[1] == "binary_big_endian") {
        header.encoding = PlyEncoding::kBinaryBig;
      } else {
        text.fail("unknown PLY encoding '" + TextCursor::printable(words[1]) + "'");
      }
      if (words[2] != "1.0") {
        text.fail("unsupported PLY version '" + TextCursor::printable(words[2]) + "'");
      }
      have_format = true;
    } else if (keyword == "element") {
      if (n != 3) text.fail("PLY element line needs a name and a count");
      PlyElement element;
      element.name = std::string(words[1]);
      element.count = text.parse_int<std::uint64_t>(words[2], "element count");
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) text.fail("PLY property before any element");
      PlyProperty property;
      std::optional<PlyType> type;
      if (n >= 2 && words[1] == "list") {
        if (n != 5) text.fail("PLY list property needs a count type, an item type and a name");
        const auto count_type = ply_type_from_name(words[2]);
        type = ply_type_from_name(words[3]);
        if (!count_type || !ply_type_is_integer(*count_type)) {
          text.fail("PLY list count type '" + TextCursor::printable(words[2]) +
                    "' is not an integer type");
        }
        property.is_list = true;
        property.count_type = *count_type;
        if (!type) text.fail("unknown PLY property type '" + TextCursor::printable(words[3]) + "'");
        property.name = std::string(words[4]);
      } else {
        if (n != 3) text.fail("PLY property line needs a type and a name");
        type = ply_type_from_name(words[1]);
        if (!type) text.fail("unknown PLY property type '" + TextCursor::printable(words[1]) + "'");
        property.name = std::string(words[2]);
      }
      property.type = *type;
      header.elements.back().properties.push_back(std::move(property));
    } else {
      text.fail("unknown PLY header line '" + TextCursor::printable(keyword) + "'");
    }
  }
  if (!have_format) throw Error(name + ": PLY header has no format line");
  header.body_offset = bytes.size() - text.remaining();
  return header;
}

/// The fewest bytes one record of `element` can take, so that counts can be checked against
/// the file size before anything is allocated.
std::uint64_t min_record_bytes(const PlyElement& element, PlyEncoding encoding) {
  std::uint64_t bytes = 0;
  for (const PlyProperty& property : element.properties) {
    if (encoding == PlyEncoding::kAscii) {
      bytes += 2;  // one digit and one separator; a list at least its count
    } else {
      bytes += property.is_list ? ply_type_size(property.count_type) : ply_type_size(property.type);
    }
  }
  return std::max<std::uint64_t>(bytes, 1);
}

/// Reads the values of one element's records, ascii or binary, as doubles.
class PlyBodyReader {
 public:
  PlyBodyReader(std::string_view body, const std::string& name, PlyEncoding encoding)
      : encoding_(encoding),
        text_(body, name),
        binary_(body, name, encoding == PlyEncoding::kBinaryBig) {}

  double scalar(PlyType type) {
    if (encoding_ == PlyEncoding::kAscii) return text_.next_double("PLY property");
    const PlyTypeTraits& t = traits(type);
    return t.load(binary_.take(t.size, "PLY property").data(), binary_.swaps());
  }

  /// A list's length, checked to be a whole non-negative number whose items can still fit.
  std::size_t list_count(const PlyProperty& property, const std::string& name) {
    const double value = scalar(property.count_type);
    if (!(value >= 0) || value != std::floor(value)) {
      throw Error(name + ": PLY list '" + property.name + "' has an invalid length");
    }
    const std::uint64_t item_bytes =
        encoding_ == PlyEncoding::kAscii ? 2 : ply_type_size(property.type);
    // Compared as a double first: an ascii length such as 6e73 has no integer to cast to.
    if (value > static_cast<double>(remaining() / item_bytes)) {
      throw Error(name + ": truncated PLY list '" + property.name + "'");
    }
    const std::uint64_t count = static_cast<std::uint64_t>(value);
    if (count > remaining() / item_bytes) {
      throw Error(name + ": truncated PLY list '" + property.name + "'");
    }
    return static_cast<std::size_t>(count);
  }

  std::size_t remaining() const {
    return encoding_ == PlyEncoding::kAscii ? text_.remaining() : binary_.remaining();
  }

  /// Binary only: the next `bytes` bytes, and whether their values need a byte swap.
  std::string_view take_binary(std::size_t bytes) { return binary_.take(bytes, "PLY property"); }
  bool swaps() const { return binary_.swaps(); }

  /// Throws if ascii data goes on after the last element (a header count that lies low).
  void expect_end(const std::string& name) {
    if (encoding_ == PlyEncoding::kAscii && !text_.next_token().empty()) {
      throw Error(name + ": PLY body holds more values than the header declares");
    }
  }

 private:
  PlyEncoding encoding_;
  TextCursor text_;
  ByteCursor binary_;
};

/// The slots of the vertex element's properties that fruitmesh uses; -1 when absent.
struct VertexSlots {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, red = -1, green = -1, blue = -1;
  bool color_is_float = false;
};

VertexSlots find_vertex_slots(const PlyElement& element, const std::string& name) {
  VertexSlots slots;
  for (int i = 0; i < static_cast<int>(element.properties.size()); ++i) {
    const PlyProperty& p = element.properties[i];
    if (p.is_list) continue;
    const std::string& n = p.name;
    if (n == "x")
      slots.x = i;
    else if (n == "y")
      slots.y = i;
    else if (n == "z")
      slots.z = i;
    else if (n == "nx" || n == "normal_x")
      slots.nx = i;
    else if (n == "ny" || n == "normal_y")
      slots.ny = i;
    else if (n == "nz" || n == "normal_z")
      slots.nz = i;
    else if (n == "red" || n == "diffuse_red" || n == "r")
      slots.red = i;
    else if (n == "green" || n == "diffuse_green" || n == "g")
      slots.green = i;
    else if (n == "blue" || n == "diffuse_blue" || n == "b")
      slots.blue = i;
  }
  if (slots.x < 0 || slots.y < 0 || slots.z < 0) {
    throw Error(name + ": PLY vertex element lacks an x, y or z property");
  }
  if (slots.red >= 0 && !ply_type_is_integer(element.properties[slots.red].type)) {
    slots.color_is_float = true;
  }
  return slots;
}

std::uint8_t to_color_byte(double value, bool is_float) {
  const double scaled = is_float ? value * 255.0 : value;
  if (!(scaled >= 0)) return 0;  // also maps NaN to 0
  return static_cast<std::uint8_t>(std::lround(std::min(scaled, 255.0)));
}

/// Where each property starts in a binary record of an element without lists, whose records
/// then all have one size; nullopt for an element with a list.
struct FixedLayout {
  std::vector<std::size_t> offsets;
  std::size_t record_bytes = 0;
};

std::optional<FixedLayout> fixed_layout(const PlyElement& element) {
  FixedLayout layout;
  for (const PlyProperty& property : element.properties) {
    if (property.is_list) return std::nullopt;
    layout.offsets.push_back(layout.record_bytes);
    layout.record_bytes += ply_type_size(property.type);
  }
  return layout;
}

double load_binary_scalar(const char* bytes, PlyType type, bool swap) {
  return traits(type).load(bytes, swap);
}

/// Appends the triple (a, b, c) of every binary record in `records`: positions or normals.
/// Three properties of one type, the common case, decode without a switch per value.
template <typename T>
void append_triples_of(std::string_view records, std::size_t record_bytes,
                       const std::array<std::size_t, 3>& offsets, bool swap,
                       std::vector<Vec3>& out) {
  for (std::size_t start = 0; start < records.size(); start += record_bytes) {
    const char* record = records.data() + start;
    out.emplace_back(load_binary<T>(record + offsets[0], swap),
                     load_binary<T>(record + offsets[1], swap),
                     load_binary<T>(record + offsets[2], swap));
  }
}

void append_triples(std::string_view records, const PlyElement& element, const FixedLayout& layout,
                    const std::array<int, 3>& slots, bool swap, std::vector<Vec3>& out) {
  std::array<std::size_t, 3> offsets{};
  std::array<PlyType, 3> types{};
  for (int i = 0; i < 3; ++i) {
    offsets[i] = layout.offsets[slots[i]];
    types[i] = element.properties[slots[i]].type;
  }
  const bool one_type = types[1] == types[0] && types[2] == types[0];
  if (one_type && types[0] == PlyType::kFloat32) {
    append_triples_of<float>(records, layout.record_bytes, offsets, swap, out);
  } else if (one_type && types[0] == PlyType::kFloat64) {
    append_triples_of<double>(records, layout.record_bytes, offsets, swap, out);
  } else {
    for (std::size_t start = 0; start < records.size(); start += layout.record_bytes) {
      const char* record = records.data() + start;
      out.emplace_back(load_binary_scalar(record + offsets[0], types[0], swap),
                       load_binary_scalar(record + offsets[1], types[1], swap),
                       load_binary_scalar(record + offsets[2], types[2], swap));
    }
  }
}

/// The binary vertex records in `records`, decoded by fixed offsets: the same values as the
/// property-by-property reader, without its per-value bounds checks (the caller checked once).
void append_vertex_records(std::string_view records, const PlyElement& element,
                           const FixedLayout& layout, const VertexSlots& slots, bool swap,
                           PointCloud& cloud) {
  append_triples(records, element, layout, {slots.x, slots.y, slots.z}, swap, cloud.points);
  if (slots.nx >= 0 && slots.ny >= 0 && slots.nz >= 0) {
    append_triples(records, element, layout, {slots.nx, slots.ny, slots.nz}, swap, cloud.normals);
  }
  if (slots.red >= 0 && slots.green >= 0 && slots.blue >= 0) {
    const auto channel = [&](const char* record, int slot) {
      return to_color_byte(
          load_binary_scalar(record + layout.offsets[slot], element.properties[slot].type, swap),
          slots.color_is_float);
    };
    for (std::size_t start = 0; start < records.size(); start += layout.record_bytes) {
      const char* record = records.data() + start;
      cloud.colors.push_back(
          {channel(record, slots.red), channel(record, slots.green), channel(record, slots.blue)});
    }
  }
}

struct PlyContent {
  PointCloud cloud;
  Polygons polygons;
  bool have_vertices = false;
};

PlyContent parse_ply(std::string_view bytes, const std::string& name, bool read_faces) {
  const PlyHeader header = parse_header(bytes, name);
  const std::string_view body = bytes.substr(header.body_offset);

  // Every count is checked against the body size before anything is reserved.
  std::uint64_t min_total = 0;
  for (const PlyElement& element : header.elements) {
    const std::uint64_t record = min_record_bytes(element, header.encoding);
    check_count_fits(element.count, record, body.size(), name,
                     ("PLY '" + element.name + "' records").c_str());
    min_total += element.count * record;
    if (min_total > body.size()) {
      throw Error(name + ": PLY header declares more data than the file holds (" +
                  std::to_string(body.size()) + " bytes after the header)");
    }
  }

  PlyContent content;
  PlyBodyReader reader(body, name, header.encoding);
  std::vector<double> values;
  std::vector<std::uint32_t> corners;
  for (const PlyElement& element : header.elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = read_faces && element.name == "face";
    VertexSlots slots;
    int face_slot = -1;
    if (is_vertex) {
      if (content.have_vertices) throw Error(name + ": PLY file has two vertex elements");
      slots = find_vertex_slots(element, name);
      content.have_vertices = true;
      content.cloud.points.reserve(element.count);
      if (slots.nx >= 0 && slots.ny >= 0 && slots.nz >= 0)
        content.cloud.normals.reserve(element.count);
      if (slots.red >= 0 && slots.green >= 0 && slots.blue >= 0)
        content.cloud.colors.reserve(element.count);
    }
    if (is_face) {
      for (int i = 0; i < static_cast<int>(element.properties.size()); ++i) {
        const PlyProperty& p = element.properties[i];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) face_slot = i;
      }
      if (face_slot < 0) throw Error(name + ": PLY face element has no vertex_indices list");
      if (!ply_type_is_integer(element.properties[face_slot].type)) {
        throw Error(name + ": PLY vertex_indices must have an integer type");
      }
      content.polygons.offsets.reserve(element.count + 1);
    }
    // Fast path: binary records of fixed size that fit in the body are decoded in one block;
    // records that run past the end take the general path, which names the truncation.
    if (header.encoding != PlyEncoding::kAscii) {
      const std::optional<FixedLayout> layout = fixed_layout(element);
      if (layout && (layout->record_bytes == 0 ||
                     element.count <= reader.remaining() / layout->record_bytes)) {
        const std::string_view records =
            reader.take_binary(static_cast<std::size_t>(element.count) * layout->record_bytes);
        if (is_vertex && layout->record_bytes > 0) {
          append_vertex_records(records, element, *layout, slots, reader.swaps(), content.cloud);
        }
        continue;
      }
    }
    values.assign(element.properties.size(), 0.0);
    for (std::uint64_t r = 0; r < element.count; ++r) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        const PlyProperty& property = element.properties[i];
        if (!property.is_list) {
          values[i] = reader.scalar(property.type);
          continue;
        }
        const std::size_t count = reader.list_count(property, name);
        const bool keep = is_face && static_cast<int>(i) == face_slot;
        corners.clear();
        for (std::size_t k = 0; k < count; ++k) {
          const double index = reader.scalar(property.type);
          if (!keep) continue;
          if (!(index >= 0) || index > double(UINT32_MAX - 1) || index != std::floor(index)) {
            throw Error(name + ": PLY face " + std::to_string(r) + " has an invalid vertex index");
          }
          corners.push_back(static_cast<std::uint32_t>(index));
        }
        if (keep) content.polygons.add(corners.data(), corners.size());
      }
      if (is_vertex) {
        content.cloud.points.emplace_back(values[slots.x], values[slots.y], values[slots.z]);
        if (slots.nx >= 0 && slots.ny >= 0 && slots.nz >= 0) {
          content.cloud.normals.emplace_back(values[slots.nx], values[slots.ny], values[slots.nz]);
        }
        if (slots.red >= 0 && slots.green >= 0 && slots.blue >= 0) {
          content.cloud.colors.push_back({to_color_byte(values[slots.red], slots.color_is_float),
                                          to_color_byte(values[slots.green], slots.color_is_float),
                                          to_color_byte(values[slots.blue], slots.color_is_float)});
        }
      }
    }
  }
  reader.expect_end(name);
  if (!content.have_vertices) throw Error(name + ": PLY file has no vertex element");
  return content;
}

void append_ply_scalar(std::string& out, double value, bool is_float64, Encoding encoding) {
  if (encoding == Encoding::kAscii) {
    append_number(out, is_float64 ? value : round_to_float(value));
  } else if (is_float64) {
    append_binary(out, value, encoding == Encoding::kBinaryBigEndian);
  } else {
    append_binary(out, static_cast<float>(value), encoding == Encoding::kBinaryBigEndian);
  }
}

}  // namespace

PointCloud parse_ply_cloud(std::string_view bytes, const std::string& name) {
  return std::move(parse_ply(bytes, name, false).cloud);
}

PolygonMesh parse_ply_mesh(std::string_view bytes, const std::string& name) {
  PlyContent content = parse_ply(bytes, name, true);
  return {std::move(content.cloud.points), std::move(content.polygons)};
}

std::string format_ply(const PointCloud& cloud, const std::vector<Triangle>* faces,
                       const WriteOptions& options) {
  const bool f64 = options.scalar == ScalarType::kFloat64;
  const char* scalar_name = f64 ? "double" : "float";
  const Encoding encoding = options.encoding;
  std::string out = "ply\nformat ";
  out += encoding == Encoding::kAscii             ? "ascii"
         : encoding == Encoding::kBinaryBigEndian ? "binary_big_endian"
                                                  : "binary_little_endian";
  out += " 1.0\ncomment fruitmesh\nelement vertex " + std::to_string(cloud.size()) + "\n";
  for (const char* axis : {"x", "y", "z"})
    out += std::string("property ") + scalar_name + " " + axis + "\n";
  if (cloud.has_normals()) {
    for (const char* axis : {"nx", "ny", "nz"})
      out += std::string("property ") + scalar_name + " " + axis + "\n";
  }
  if (cloud.has_colors()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (faces)
    out += "element face " + std::to_string(faces->size()) +
           "\nproperty list uchar uint vertex_indices\n";
  out += "end_header\n";

  const bool big = encoding == Encoding::kBinaryBigEndian;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto scalar = [&](double v) {
      append_ply_scalar(out, v, f64, encoding);
      if (encoding == Encoding::kAscii) out += ' ';
    };
    for (int k = 0; k < 3; ++k) scalar(cloud.points[i][k]);
    if (cloud.has_normals()) {
      for (int k = 0; k < 3; ++k) scalar(cloud.normals[i][k]);
    }
    if (cloud.has_colors()) {
      const Rgb8 c = cloud.colors[i];
      if (encoding == Encoding::kAscii) {
        out += std::to_string(c.r) + ' ' + std::to_string(c.g) + ' ' + std::to_string(c.b) + ' ';
      } else {
        out += static_cast<char>(c.r);
        out += static_cast<char>(c.g);
        out += static_cast<char>(c.b);
      }
    }
    if (encoding == Encoding::kAscii) out.back() = '\n';
  }
  if (faces) {
    for (const Triangle& t : *faces) {
      if (encoding == Encoding::kAscii) {
        out += "3 " + std::to_string(t[0]) + ' ' + std::to_string(t[1]) + ' ' +
               std::to_string(t[2]) + '\n';
      } else {
        out += static_cast<char>(3);
        for (std::uint32_t index : t) append_binary(out, index, big);
      }
    }
  }
  return out;
}

}  // namespace fruitmesh::detail
