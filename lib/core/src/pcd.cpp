// PCD, the Point Cloud Library's format (v0.7 and the older v0.6 header), in its three DATA
// encodings: ascii, binary (records packed point after point) and binary_compressed (LZF over
// the fields stored one after another). Fields used: x y z, normal_x normal_y normal_z, and rgb
// or rgba (packed 0x00RRGGBB, stored as float or unsigned bits); the rest are skipped.

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "formats.hpp"
#include "parse_util.hpp"

namespace fruitmesh::detail {
namespace {

struct PcdField {
  std::string name;
  std::size_t size = 4;
  char type = 'F';  // I signed, U unsigned, F float
  std::size_t count = 1;
  std::size_t offset = 0;  // byte offset within a packed record
};

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 0, points = 0;
  PcdData data = PcdData::kAscii;
  std::size_t record_bytes = 0;
  std::size_t body_offset = 0;
};

PcdHeader parse_header(std::string_view bytes, const std::string& name) {
  TextCursor text(bytes, name);
  PcdHeader header;
  std::vector<std::string_view> sizes, types, counts;
  bool have_points = false, have_width = false;
  while (true) {
    if (text.at_end()) throw Error(name + ": PCD header has no DATA line");
    const std::string_view line = text.next_line();
    std::string_view words[64];
    const std::size_t n = split_words(line, words);
    if (n == 0 || words[0].front() == '#') continue;
    const std::string_view key = words[0];
    const auto rest = [&] { return std::vector<std::string_view>(words + 1, words + n); };
    const auto count = [&](const char* what) {
      if (n != 2) text.fail(std::string("PCD ") + what + " needs one value");
      return text.parse_int<std::uint64_t>(words[1], what);
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t i = 1; i < n; ++i) header.fields.push_back({std::string(words[i])});
      if (header.fields.empty()) text.fail("PCD FIELDS line names no field");
      if (n == 64) text.fail("PCD header has more fields than fruitmesh reads (63)");
    } else if (key == "SIZE") {
      sizes = rest();
    } else if (key == "TYPE") {
      types = rest();
    } else if (key == "COUNT") {
      counts = rest();
    } else if (key == "WIDTH") {
      header.width = count("WIDTH");
      have_width = true;
    } else if (key == "HEIGHT") {
      header.height = count("HEIGHT");
    } else if (key == "POINTS") {
      header.points = count("POINTS");
      have_points = true;
    } else if (key == "DATA") {
      if (n != 2) text.fail("PCD DATA needs one encoding");
      if (words[1] == "ascii")
        header.data = PcdData::kAscii;
      else if (words[1] == "binary")
        header.data = PcdData::kBinary;
      else if (words[1] == "binary_compressed")
        header.data = PcdData::kBinaryCompressed;
      else
        text.fail("unknown PCD DATA encoding '" + TextCursor::printable(words[1]) + "'");
      break;
    } else {
      text.fail("unknown PCD header line '" + TextCursor::printable(key) + "'");
    }
  }
  header.body_offset = bytes.size() - text.remaining();

  const std::size_t nf = header.fields.size();
  if (nf == 0) throw Error(name + ": PCD header has no FIELDS line");
  if (sizes.size() != nf || types.size() != nf) {
    throw Error(name + ": PCD SIZE and TYPE must list one entry per field");
  }
  if (!counts.empty() && counts.size() != nf) {
    throw Error(name + ": PCD COUNT must list one entry per field");
  }
  for (std::size_t i = 0; i < nf; ++i) {
    PcdField& f = header.fields[i];
    f.size = text.parse_int<std::size_t>(sizes[i], "SIZE");
    if (types[i].size() != 1 || (types[i][0] != 'F' && types[i][0] != 'I' && types[i][0] != 'U')) {
      throw Error(name + ": PCD TYPE '" + TextCursor::printable(types[i]) + "' is not F, I or U");
    }
    f.type = types[i][0];
    const bool valid_size = f.type == 'F'
                                ? (f.size == 4 || f.size == 8)
                                : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if (!valid_size) throw Error(name + ": PCD field '" + f.name + "' has an invalid SIZE");
    f.count = counts.empty() ? 1 : text.parse_int<std::size_t>(counts[i], "COUNT");
    if (f.count == 0 || f.count > 1u << 20) {
      throw Error(name + ": PCD field '" + f.name + "' has an invalid COUNT");
    }
    f.offset = header.record_bytes;
    header.record_bytes += f.size * f.count;
  }
  if (!have_width) throw Error(name + ": PCD header has no WIDTH line");
  if (header.height == 0) header.height = 1;
  if (!have_points) header.points = header.width * header.height;
  if (header.width != 0 && header.points / header.width != header.height) {
    throw Error(name + ": PCD POINTS (" + std::to_string(header.points) +
                ") is not WIDTH x HEIGHT");
  }
  return header;
}

/// An integer of `size` bytes (1, 2, 4 or 8), decoded as the type of that size given.
template <typename Int8, typename Int16, typename Int32, typename Int64>
double decode_integer(const char* p, std::size_t size) {
  switch (size) {
    case 1:
      return load_binary<Int8>(p, false);
    case 2:
      return load_binary<Int16>(p, false);
    case 4:
      return load_binary<Int32>(p, false);
    default:
      return load_binary<Int64>(p, false);
  }
}

/// Decodes one scalar of a field from little-endian bytes (PCL writes host order, and every
/// machine PCL runs on is little endian).
double decode_scalar(const char* p, const PcdField& f) {
  switch (f.type) {
    case 'F':
      return f.size == 4 ? load_binary<float>(p, false) : load_binary<double>(p, false);
    case 'I':
      return decode_integer<std::int8_t, std::int16_t, std::int32_t, std::int64_t>(p, f.size);
    default:
      return decode_integer<std::uint8_t, std::uint16_t, std::uint32_t, std::uint64_t>(p, f.size);
  }
}

/// PCL's rgb is the float (or uint32) whose bits are 0x00RRGGBB.
Rgb8 unpack_rgb(std::uint32_t bits) {
  return {static_cast<std::uint8_t>(bits >> 16), static_cast<std::uint8_t>(bits >> 8),
          static_cast<std::uint8_t>(bits)};
}

/// The packed bits of an ascii rgb value: PCL prints a float rgb as that float, an unsigned
/// one as the integer. Values no such field can hold (out of range, NaN) give black.
std::uint32_t rgb_bits_from_text(double v, char type) {
  if (type == 'F') {
    if (!(std::abs(v) <= std::numeric_limits<float>::max())) return 0;
    return std::bit_cast<std::uint32_t>(static_cast<float>(v));
  }
  if (!(v >= 0 && v <= std::numeric_limits<std::uint32_t>::max())) return 0;
  return static_cast<std::uint32_t>(v);
}

/// LZF decompression (Marc Lehmann's format, as PCL's lzfDecompress): literal runs
/// "000LLLLL" + L+1 bytes, and back references "LLLooooo oooooooo" with length L+2 (L = 7 adds
/// the next byte) and offset o+1. Every read and write is bounds-checked.
std::vector<char> lzf_decompress(std::string_view in, std::size_t out_size,
                                 const std::string& name) {
  std::vector<char> out(out_size);
  std::size_t ip = 0, op = 0;
  const auto fail = [&] { throw Error(name + ": corrupt PCD binary_compressed data"); };
  while (ip < in.size()) {
    const unsigned ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (ip + len > in.size() || op + len > out_size) fail();
      std::memcpy(out.data() + op, in.data() + ip, len);
      ip += len;
      op += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in.size()) fail();
        len += static_cast<unsigned char>(in[ip++]);
      }
      len += 2;
      if (ip >= in.size()) fail();
      const std::size_t back = ((ctrl & 0x1f) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
      if (back > op || op + len > out_size) fail();
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // may overlap
    }
  }
  if (op != out_size) fail();
  return out;
}

struct Slots {
  const PcdField* x = nullptr;
  const PcdField* y = nullptr;
  const PcdField* z = nullptr;
  const PcdField* nx = nullptr;
  const PcdField* ny = nullptr;
  const PcdField* nz = nullptr;
  const PcdField* rgb = nullptr;
};

Slots find_slots(const PcdHeader& header, const std::string& name) {
  Slots s;
  for (const PcdField& f : header.fields) {
    if (f.name == "x")
      s.x = &f;
    else if (f.name == "y")
      s.y = &f;
    else if (f.name == "z")
      s.z = &f;
    else if (f.name == "normal_x")
      s.nx = &f;
    else if (f.name == "normal_y")
      s.ny = &f;
    else if (f.name == "normal_z")
      s.nz = &f;
    else if ((f.name == "rgb" || f.name == "rgba") && f.size == 4)
      s.rgb = &f;
  }
  if (!s.x || !s.y || !s.z) throw Error(name + ": PCD file lacks an x, y or z field");
  if (!(s.nx && s.ny && s.nz)) s.nx = s.ny = s.nz = nullptr;
  return s;
}

}  // namespace

PointCloud parse_pcd(std::string_view bytes, const std::string& name) {
  const PcdHeader header = parse_header(bytes, name);
  const Slots slots = find_slots(header, name);
  const std::string_view body = bytes.substr(header.body_offset);

  // Each point is decoded from a packed little-endian record; ascii values are packed first.
  std::vector<char> unpacked;  // binary_compressed: SoA after decompression
  std::string_view records;
  std::uint64_t ascii_values_per_point = 0;
  switch (header.data) {
    case PcdData::kBinary:
      check_count_fits(header.points, header.record_bytes, body.size(), name, "PCD points");
      records = body;
      break;
    case PcdData::kBinaryCompressed: {
      ByteCursor cursor(body, name, false);
      const std::uint32_t compressed = cursor.read<std::uint32_t>("PCD compressed size");
      const std::uint32_t uncompressed = cursor.read<std::uint32_t>("PCD uncompressed size");
      if (uncompressed != header.points * header.record_bytes) {
        throw Error(name + ": PCD uncompressed size does not match POINTS x record size");
      }
      cursor.require(compressed, "PCD compressed data");
      // LZF expands at most 33 output bytes per 2 input bytes (a 264-byte back reference per
      // 3 bytes is the densest): a larger claimed size is a lie, refused before allocating.
      if (uncompressed / 90 > compressed)
        throw Error(name + ": PCD uncompressed size is implausible");
      unpacked = lzf_decompress(body.substr(8, compressed), uncompressed, name);
      break;
    }
    case PcdData::kAscii:
      for (const PcdField& f : header.fields) ascii_values_per_point += f.count;
      check_count_fits(header.points, 2 * ascii_values_per_point, body.size(), name, "PCD points");
      break;
  }

  const std::size_t n = static_cast<std::size_t>(header.points);
  PointCloud cloud;
  cloud.points.reserve(n);
  if (slots.nx) cloud.normals.reserve(n);
  if (slots.rgb) cloud.colors.reserve(n);

  // Ascii values of one point, field after field; a field's first value is at first_value[f].
  std::vector<double> ascii_values(ascii_values_per_point);
  std::vector<std::size_t> first_value(header.fields.size());
  for (std::size_t f = 1; f < header.fields.size(); ++f) {
    first_value[f] = first_value[f - 1] + header.fields[f - 1].count;
  }
  const auto field_index = [&](const PcdField* f) { return std::size_t(f - header.fields.data()); };

  std::vector<char> record(header.record_bytes);
  TextCursor text(body, name);
  for (std::size_t i = 0; i < n; ++i) {
    if (header.data == PcdData::kAscii) {
      for (double& v : ascii_values) {
        const std::string_view token = text.next_token();
        if (token.empty()) throw Error(name + ": truncated PCD ascii data");
        v = text.parse_double(token, "PCD value");
      }
      const auto value = [&](const PcdField* f) {
        return ascii_values[first_value[field_index(f)]];
      };
      cloud.points.emplace_back(value(slots.x), value(slots.y), value(slots.z));
      if (slots.nx) cloud.normals.emplace_back(value(slots.nx), value(slots.ny), value(slots.nz));
      if (slots.rgb) {
        cloud.colors.push_back(unpack_rgb(rgb_bits_from_text(value(slots.rgb), slots.rgb->type)));
      }
      continue;
    }
    const char* rec = record.data();
    if (header.data == PcdData::kBinary) {
      rec = records.data() + i * header.record_bytes;
    } else {
      // binary_compressed stores each field for all points, one field after another.
      for (const PcdField& f : header.fields) {
        const std::size_t bytes_per_point = f.size * f.count;
        std::memcpy(record.data() + f.offset, unpacked.data() + f.offset * n + i * bytes_per_point,
                    bytes_per_point);
      }
    }
    const auto value = [&](const PcdField* f) { return decode_scalar(rec + f->offset, *f); };
    cloud.points.emplace_back(value(slots.x), value(slots.y), value(slots.z));
    if (slots.nx) cloud.normals.emplace_back(value(slots.nx), value(slots.ny), value(slots.nz));
    if (slots.rgb) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, rec + slots.rgb->offset, 4);
      cloud.colors.push_back(unpack_rgb(bits));
    }
  }
  if (header.data == PcdData::kAscii && !text.next_token().empty()) {
    throw Error(name + ": PCD ascii data holds more values than POINTS declares");
  }
  return cloud;
}

std::string format_pcd(const PointCloud& cloud, const WriteOptions& options) {
  const bool f64 = options.scalar == ScalarType::kFloat64;
  const bool ascii = options.encoding == Encoding::kAscii;
  if (options.encoding == Encoding::kBinaryBigEndian) {
    throw Error("PCD has no big-endian encoding (PCL writes host order)");
  }
  const std::string size = f64 ? "8" : "4";
  std::string fields = "x y z", sizes = size + " " + size + " " + size, types = "F F F";
  if (cloud.has_normals()) {
    fields += " normal_x normal_y normal_z";
    sizes += " " + size + " " + size + " " + size;
    types += " F F F";
  }
  if (cloud.has_colors()) {
    fields += " rgb";
    sizes += " 4";
    types += " U";
  }
  const std::size_t n_values = 3 + (cloud.has_normals() ? 3 : 0) + (cloud.has_colors() ? 1 : 0);
  std::string counts = "1";
  for (std::size_t i = 1; i < n_values; ++i) counts += " 1";
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields +
                    "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " +
                    std::to_string(cloud.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                    std::to_string(cloud.size()) + "\nDATA " + (ascii ? "ascii" : "binary") + "\n";
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto scalar = [&](double v) {
      if (ascii) {
        append_number(out, f64 ? v : round_to_float(v));
        out += ' ';
      } else if (f64) {
        append_binary(out, v, false);
      } else {
        append_binary(out, static_cast<float>(v), false);
      }
    };
    for (int k = 0; k < 3; ++k) scalar(cloud.points[i][k]);
    if (cloud.has_normals()) {
      for (int k = 0; k < 3; ++k) scalar(cloud.normals[i][k]);
    }
    if (cloud.has_colors()) {
      const Rgb8 c = cloud.colors[i];
      const std::uint32_t bits = (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b;
      if (ascii)
        out += std::to_string(bits) + ' ';
      else
        append_binary(out, bits, false);
    }
    if (ascii) out.back() = '\n';
  }
  return out;
}

}  // namespace fruitmesh::detail
