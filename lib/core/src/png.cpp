// PNG through libpng's C API. libpng reports errors by calling an error function that must not
// return; ours records the message and longjmps back to the setjmp in one of the small
// "protected" functions below. Those functions, and the callbacks libpng calls, hold no C++
// object with a destructor, so the jump skips nothing; no C++ exception ever crosses a libpng
// frame. Warnings are dropped: lib/ never prints.

#include "fruitmesh/core/png.hpp"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

/// Deflate's largest expansion (zlib's technical notes: 1032 to 1): a file of N bytes decodes
/// to at most this many times N bytes of rows, so a header claiming more is lying.
constexpr double kMaxDeflateRatio = 1032.0;

/// Chunks other than the pixel data (text, ICC profiles) are buffered whole: one larger than
/// this is refused before it is allocated. libpng's usual build default is 8000000; set here so
/// that the limit does not depend on how libpng was built.
constexpr png_alloc_size_t kMaxChunkBytes = 8u << 20;

/// Shared with libpng's callbacks through its error and I/O pointers: plain data only.
struct PngContext {
  char message[200] = {};             ///< what libpng last reported as an error
  const unsigned char* in = nullptr;  ///< decoding: the file
  std::size_t in_size = 0;            ///< decoding: its bytes
  std::size_t in_at = 0;              ///< decoding: bytes handed to libpng so far
  std::string* out = nullptr;         ///< encoding: the file being written
};

PngContext& error_context(png_structp png) {
  return *static_cast<PngContext*>(png_get_error_ptr(png));
}

PngContext& io_context(png_structp png) { return *static_cast<PngContext*>(png_get_io_ptr(png)); }

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  PngContext& context = error_context(png);
  std::snprintf(context.message, sizeof context.message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void read_from_memory(png_structp png, png_bytep out, png_size_t size) {
  PngContext& context = io_context(png);
  if (size > context.in_size - context.in_at) png_error(png, "file ends early");
  std::memcpy(out, context.in + context.in_at, size);
  context.in_at += size;
}

void write_to_memory(png_structp png, png_bytep data, png_size_t size) {
  PngContext& context = io_context(png);
  bool failed = false;
  try {
    context.out->append(reinterpret_cast<const char*>(data), size);
  } catch (...) {  // bad_alloc or length_error: reported through libpng, after the handler
    failed = true;
  }
  if (failed) png_error(png, "out of memory");
}

void flush_nothing(png_structp) {}

std::uint32_t read_be32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

/// The file's header as libpng read it.
struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
  std::size_t row_bytes = 0;  ///< one row as stored, before any transform
};

bool read_header(png_structp png, png_infop info, PngContext* context, int max_side,
                 PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, context, read_from_memory);
  png_set_user_limits(png, static_cast<png_uint_32>(max_side), static_cast<png_uint_32>(max_side));
  png_set_chunk_malloc_max(png, kMaxChunkBytes);
  // libpng's "benign" read errors become errors: among them a wrong Adler-32 checksum that
  // arrives after the last row, which libpng would only warn about, handing out the changed
  // pixels (test_png's kStoredBadChecksum).
  png_set_benign_errors(png, 0);
  png_read_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->bit_depth = png_get_bit_depth(png, info);
  header->colour_type = png_get_color_type(png, info);
  header->row_bytes = png_get_rowbytes(png, info);
  return true;
}

bool read_pixels(png_structp png, png_infop info, PngLayout layout, std::size_t row_bytes,
                 png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (layout == PngLayout::kRgb8) {
    png_set_expand(png);  // palette to RGB, grey below 8 bits to 8, tRNS to alpha
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    png_set_gray_to_rgb(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unexpected decoded row size");
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

bool write_image(png_structp png, png_infop info, PngContext* context, const PngImage* image,
                 const PngEncodeParams* params, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, context, write_to_memory, flush_nothing);
  png_set_compression_level(png, params->compression_level);
  if (params->sub_filter_rle) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_strategy(png, Z_RLE);
  }
  png_set_IHDR(png, info, static_cast<png_uint_32>(image->width),
               static_cast<png_uint_32>(image->height), image->bit_depth,
               image->channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

enum class PngDirection { kRead, kWrite };

/// Owns libpng's read or write structures.
template <PngDirection Direction>
class PngStructs {
 public:
  explicit PngStructs(PngContext* context)
      : png_(Direction == PngDirection::kRead
                 ? png_create_read_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning)
                 : png_create_write_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning)),
        info_(png_ ? png_create_info_struct(png_) : nullptr) {}
  ~PngStructs() {
    if constexpr (Direction == PngDirection::kRead) {
      png_destroy_read_struct(&png_, &info_, nullptr);
    } else {
      png_destroy_write_struct(&png_, &info_);
    }
  }
  PngStructs(const PngStructs&) = delete;
  PngStructs& operator=(const PngStructs&) = delete;
  bool ok() const { return png_ && info_; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

using ReadStructs = PngStructs<PngDirection::kRead>;
using WriteStructs = PngStructs<PngDirection::kWrite>;

std::string size_text(std::uint64_t width, std::uint64_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

bool has_png_signature(std::string_view bytes) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kSignature, 8) == 0;
}

std::string encode_png(const PngImage& image, const PngEncodeParams& params) {
  if (image.width <= 0 || image.height <= 0) {
    throw Error("png: cannot encode a " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " image");
  }
  if ((image.channels != 1 && image.channels != 3) ||
      (image.bit_depth != 8 && image.bit_depth != 16)) {
    throw Error("png: images have 1 or 3 channels of 8 or 16 bits, not " +
                std::to_string(image.channels) + " of " + std::to_string(image.bit_depth));
  }
  if (params.compression_level < 0 || params.compression_level > 9) {
    throw Error("png: compression level " + std::to_string(params.compression_level) +
                " is not in 0..9");
  }
  const std::size_t row_bytes =
      static_cast<std::size_t>(image.width) * image.channels * (image.bit_depth / 8);
  if (image.bytes.size() != row_bytes * image.height) {
    throw Error("png: a " + size_text(image.width, image.height) + " image of " +
                std::to_string(image.channels) + " channels at " + std::to_string(image.bit_depth) +
                " bits needs " + std::to_string(row_bytes * image.height) + " bytes, not " +
                std::to_string(image.bytes.size()));
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (std::size_t y = 0; y < rows.size(); ++y) {
    // libpng copies each row before filtering it: the image is only read.
    rows[y] = const_cast<png_bytep>(image.bytes.data() + y * row_bytes);
  }
  std::string out;
  PngContext context;
  context.out = &out;
  const WriteStructs structs(&context);
  if (!structs.ok()) throw Error("png: out of memory");
  if (!write_image(structs.png(), structs.info(), &context, &image, &params, rows.data())) {
    throw Error("png: cannot encode a " + size_text(image.width, image.height) + " image (" +
                context.message + ")");
  }
  return out;
}

PngImage decode_png(std::string_view png, const std::string& name, PngLayout layout, int max_side) {
  if (!has_png_signature(png)) throw Error(name + ": not a PNG file");
  // The header's size, checked before libpng sees it for a message that says what is wrong
  // (libpng's own limit, set below as well, says only "Invalid IHDR data").
  if (png.size() >= 24 && png.substr(12, 4) == "IHDR") {
    const std::uint32_t width = read_be32(png, 16), height = read_be32(png, 20);
    const auto limit = static_cast<std::uint32_t>(max_side);
    if (width == 0 || height == 0 || width > limit || height > limit) {
      throw Error(name + ": PNG header claims " + size_text(width, height) + " pixels");
    }
  }
  PngContext context;
  context.in = reinterpret_cast<const unsigned char*>(png.data());
  context.in_size = png.size();
  const ReadStructs structs(&context);
  if (!structs.ok()) throw Error(name + ": out of memory for the PNG decoder");
  const auto corrupt = [&] {
    return Error(name + ": corrupt or truncated PNG (" + context.message + ")");
  };
  PngHeader header;
  if (!read_header(structs.png(), structs.info(), &context, max_side, &header)) throw corrupt();
  if (layout == PngLayout::kGrey16Exact &&
      (header.bit_depth != 16 || header.colour_type != PNG_COLOR_TYPE_GRAY)) {
    throw Error(name + ": PNG is " + std::to_string(header.bit_depth) + "-bit colour type " +
                std::to_string(header.colour_type) + ", not 16-bit grey");
  }
  if (layout == PngLayout::kGreyLabels && (header.colour_type != PNG_COLOR_TYPE_GRAY ||
                                           (header.bit_depth != 8 && header.bit_depth != 16))) {
    throw Error(name + ": PNG is " + std::to_string(header.bit_depth) + "-bit colour type " +
                std::to_string(header.colour_type) + ", not an 8- or 16-bit grey label image");
  }
  if (static_cast<double>(header.row_bytes) * header.height >
      kMaxDeflateRatio * static_cast<double>(png.size())) {
    throw Error(name + ": corrupt or truncated PNG (" + size_text(header.width, header.height) +
                " pixels cannot fit in " + std::to_string(png.size()) + " bytes)");
  }
  PngImage image;
  image.width = static_cast<int>(header.width);
  image.height = static_cast<int>(header.height);
  image.channels = layout == PngLayout::kRgb8 ? 3 : 1;
  image.bit_depth = layout == PngLayout::kRgb8         ? 8
                    : layout == PngLayout::kGreyLabels ? static_cast<int>(header.bit_depth)
                                                       : 16;
  const std::size_t row_bytes =
      static_cast<std::size_t>(image.width) * image.channels * (image.bit_depth / 8);
  image.bytes.resize(row_bytes * header.height);
  std::vector<png_bytep> rows(header.height);
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = image.bytes.data() + y * row_bytes;
  if (!read_pixels(structs.png(), structs.info(), layout, row_bytes, rows.data())) {
    throw corrupt();
  }
  return image;
}

}  // namespace fruitmesh
