#pragma once
/// \file
/// PNG encoding and decoding in memory, with libpng (kept out of this header): 16-bit grey
/// depth images, 8-bit RGB colour images and textures, 8-bit grey label images. Nothing here
/// prints; every failure throws Error with one line.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fruitmesh {

/// An image as PNG stores it: rows top to bottom, pixels left to right, channels interleaved.
struct PngImage {
  int width = 0;      ///< pixels
  int height = 0;     ///< pixels
  int channels = 1;   ///< 1 grey or 3 RGB
  int bit_depth = 8;  ///< bits per sample, 8 or 16
  /// width * height * channels samples of bit_depth / 8 bytes each; a 16-bit sample is two
  /// bytes, most significant first, as in the PNG file itself.
  std::vector<std::uint8_t> bytes;
};

/// What decode_png delivers.
enum class PngLayout {
  /// The file must be 16-bit grey (colour type 0, bit depth 16); anything else is refused.
  /// Gives 1 channel of 16 bits.
  kGrey16Exact,
  /// Any PNG, converted to 3 channels of 8 bits: a palette is looked up, grey below 8 bits
  /// widened, grey copied to R, G and B, alpha and tRNS transparency dropped (not composited
  /// over a background), 16-bit samples keep their high byte. No gamma correction.
  kRgb8,
  /// The file must be grey, 8 or 16 bits (an instance label image as detectors write it);
  /// gives 1 channel at the file's own bit depth, values unchanged.
  kGreyLabels,
};

/// How encode_png compresses. The pixels decoded back never depend on it.
struct PngEncodeParams {
  /// zlib level for png_set_compression_level: 0 stores, 9 is smallest and slowest; 6 is
  /// zlib's default.
  int compression_level = 6;
  /// Filter every row with Sub and use zlib's run-length strategy (Z_RLE), as OpenCV does by
  /// default, instead of libpng's choice of filter per row and zlib's default strategy: faster
  /// and smaller on depth images (docs/results.md, "Measured choices in the code").
  bool sub_filter_rle = false;
};

/// True when `bytes` start with the 8-byte PNG signature.
bool has_png_signature(std::string_view bytes);

/// A PNG file of `image`, not interlaced, without ancillary chunks. Throws Error when the
/// image's fields disagree (channels, bit depth, size of `bytes`) or the level is not 0..9.
std::string encode_png(const PngImage& image, const PngEncodeParams& params = {});

/// Decodes a whole PNG file held in memory into `layout`. Refuses, before allocating the
/// pixels, a header claiming more than `max_side` pixels a side, or more pixels than the file's
/// bytes can hold at deflate's largest ratio. Every error, libpng's included, is an Error
/// "<name>: ..." and nothing is printed.
PngImage decode_png(std::string_view png, const std::string& name, PngLayout layout, int max_side);

}  // namespace fruitmesh
