// PNG encoding and decoding: exact round trips of every layout we write, files from an
// independent encoder read pixel by pixel, and bad input refused with an Error and silence.
// PNG is lossless, so every comparison here is exact equality: there is no tolerance.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/png.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

// Made once with Python's zlib and struct only (no PNG library): chunks are length, type,
// body, zlib.crc32(type + body); IDAT is zlib.compress(filtered rows, 9) unless said otherwise.
// Open3D's reader gave back exactly the values stated for the first four.
//
// kGrey16: 3x2, 16-bit grey, rows {0, 1, 65535} (filter None) and {256, 0x1234, 32768}
// (filter Sub).
// kPalette2Bit: 2x2, 2-bit palette {(255,0,0), (0,128,255), (10,20,30)}, tRNS {0, 200},
// indices {0, 1} and {2, 0}.
// kRgba8: 2x2, 8-bit RGBA {(1,2,3,0), (250,251,252,128)} and {(0,0,0,255), (100,150,200,7)}.
// kAdam7Grey16: 3x3, 16-bit grey, Adam7-interlaced, pixel (x, y) = 1000 * (3y + x) + 7.
// kStoredBadChecksum: 2x2, 16-bit grey {1, 2, 3, 4} deflated with zlib.compress(rows, 0)
// (stored, so the pixel bytes appear as they are) and split into two IDAT chunks, the Adler-32
// checksum alone in the second; then the last pixel's low byte changed to 5, checksum kept.
const std::vector<std::uint8_t> kGrey16 = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x02, 0x10, 0x00, 0x00, 0x00, 0x00, 0xe8, 0x8f, 0xe5,
    0x85, 0x00, 0x00, 0x00, 0x16, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60, 0x60, 0x60, 0x60,
    0xfc, 0xff, 0x9f, 0x91, 0x91, 0x41, 0xd0, 0x24, 0xef, 0x0c, 0x00, 0x13, 0x9c, 0x03, 0x81, 0x11,
    0x22, 0xd3, 0x24, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

const std::vector<std::uint8_t> kPalette2Bit = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x02, 0x03, 0x00, 0x00, 0x00, 0x0f,
    0xd8, 0xe5, 0xb7, 0x00, 0x00, 0x00, 0x09, 0x50, 0x4c, 0x54, 0x45, 0xff, 0x00, 0x00, 0x00,
    0x80, 0xff, 0x0a, 0x14, 0x1e, 0x7c, 0xf9, 0x3c, 0x08, 0x00, 0x00, 0x00, 0x02, 0x74, 0x52,
    0x4e, 0x53, 0x00, 0xc8, 0xe3, 0x2c, 0x87, 0xba, 0x00, 0x00, 0x00, 0x0c, 0x49, 0x44, 0x41,
    0x54, 0x78, 0xda, 0x63, 0x10, 0x60, 0x68, 0x00, 0x00, 0x00, 0xb4, 0x00, 0x91, 0x3e, 0xf7,
    0x0b, 0x1f, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

const std::vector<std::uint8_t> kRgba8 = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
    0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x06, 0x00, 0x00,
    0x00, 0x72, 0xb6, 0x0d, 0x24, 0x00, 0x00, 0x00, 0x19, 0x49, 0x44, 0x41, 0x54, 0x78,
    0xda, 0x63, 0x60, 0x64, 0x62, 0x66, 0xf8, 0xf5, 0xfb, 0x4f, 0x03, 0x03, 0x10, 0xfc,
    0x4f, 0x99, 0x76, 0x82, 0x1d, 0x00, 0x32, 0x9e, 0x06, 0x40, 0x7f, 0x1e, 0x79, 0xa7,
    0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

const std::vector<std::uint8_t> kAdam7Grey16 = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x03, 0x10, 0x00, 0x00, 0x00, 0x01, 0x54,
    0xd4, 0x06, 0xb6, 0x00, 0x00, 0x00, 0x20, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60,
    0x60, 0x67, 0x60, 0xbf, 0xce, 0x20, 0x5e, 0x2e, 0xef, 0xce, 0xc0, 0xfc, 0x9e, 0x41, 0x3a,
    0x9e, 0x81, 0x7b, 0x3f, 0xff, 0x72, 0xe1, 0x7e, 0x00, 0x35, 0x14, 0x05, 0x68, 0x20, 0x05,
    0x8c, 0xcb, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

const std::vector<std::uint8_t> kStoredBadChecksum = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x10, 0x00, 0x00, 0x00, 0x00, 0x07,
    0x4d, 0x8e, 0xbb, 0x00, 0x00, 0x00, 0x11, 0x49, 0x44, 0x41, 0x54, 0x78, 0x01, 0x01, 0x0a,
    0x00, 0xf5, 0xff, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x00, 0x03, 0x00, 0x05, 0x03, 0xef,
    0x2e, 0x31, 0x00, 0x00, 0x00, 0x04, 0x49, 0x44, 0x41, 0x54, 0x00, 0x2b, 0x00, 0x0b, 0x49,
    0xe9, 0x97, 0x8e, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

std::string_view view_of(const std::vector<std::uint8_t>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

/// The 16-bit samples of a decoded image (two bytes each, most significant first).
std::vector<std::uint16_t> samples16(const PngImage& image) {
  std::vector<std::uint16_t> out(image.bytes.size() / 2);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<std::uint16_t>(image.bytes[2 * i] << 8 | image.bytes[2 * i + 1]);
  }
  return out;
}

PngImage grey16_image(int width, int height, const std::vector<std::uint16_t>& samples) {
  PngImage image;
  image.width = width;
  image.height = height;
  image.bit_depth = 16;
  for (const std::uint16_t s : samples) {
    image.bytes.push_back(static_cast<std::uint8_t>(s >> 8));
    image.bytes.push_back(static_cast<std::uint8_t>(s & 0xff));
  }
  return image;
}

/// Seeded bytes; mt19937's raw output is the same on every platform.
std::vector<std::uint8_t> random_bytes(std::size_t count, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::vector<std::uint8_t> bytes(count);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(random() >> 24);
  return bytes;
}

/// CRC-32 as PNG defines it, bit by bit: for test files whose chunk bodies were altered.
std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (const unsigned char byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

constexpr int kMaxSide = 16384;  ///< what depth images and textures allow

TEST(Png, SixteenBitGreyRoundTripsExactly) {
  // zlib levels and the Sub + RLE setting.
  const std::pair<int, bool> encodings[] = {{0, false}, {1, false}, {6, false},
                                            {9, false}, {1, true},  {9, true}};
  for (const int width : {1, 3, 7, 640}) {
    for (const auto& [level, sub_filter_rle] : encodings) {
      const int height = 5;
      std::vector<std::uint16_t> samples(static_cast<std::size_t>(width) * height);
      std::mt19937 random(static_cast<std::uint32_t>(width * 100 + level * 2 + sub_filter_rle));
      for (auto& s : samples) s = static_cast<std::uint16_t>(random() >> 16);
      samples[0] = 0;
      samples[samples.size() / 2] = 1;
      samples.back() = 65535;
      const std::string png =
          encode_png(grey16_image(width, height, samples),
                     {.compression_level = level, .sub_filter_rle = sub_filter_rle});
      // A standard 16-bit grey file: IHDR's bit depth and colour type.
      ASSERT_GT(png.size(), 26u);
      EXPECT_EQ(static_cast<unsigned char>(png[24]), 16);
      EXPECT_EQ(static_cast<unsigned char>(png[25]), 0);
      const PngImage back = decode_png(png, "g.png", PngLayout::kGrey16Exact, kMaxSide);
      EXPECT_EQ(back.width, width);
      EXPECT_EQ(back.height, height);
      EXPECT_EQ(back.channels, 1);
      EXPECT_EQ(back.bit_depth, 16);
      EXPECT_EQ(samples16(back), samples)
          << width << " wide, level " << level << (sub_filter_rle ? ", Sub + RLE" : "");
    }
  }
}

TEST(Png, EightBitRgbRoundTripsExactly) {
  for (const int width : {1, 5, 33}) {
    PngImage image;
    image.width = width;
    image.height = 3;
    image.channels = 3;
    image.bytes = random_bytes(static_cast<std::size_t>(width) * 3 * 3, 7);
    image.bytes[0] = 0;
    image.bytes[1] = 255;
    const std::string png = encode_png(image, {.compression_level = 3});
    EXPECT_EQ(static_cast<unsigned char>(png[24]), 8);
    EXPECT_EQ(static_cast<unsigned char>(png[25]), 2);  // RGB
    const PngImage back = decode_png(png, "c.png", PngLayout::kRgb8, kMaxSide);
    EXPECT_EQ(back.width, width);
    EXPECT_EQ(back.height, 3);
    EXPECT_EQ(back.channels, 3);
    EXPECT_EQ(back.bit_depth, 8);
    EXPECT_EQ(back.bytes, image.bytes);
  }
}

TEST(Png, EightBitGreyIsWrittenAsGreyAndReadBackIntoEqualChannels) {
  PngImage image;
  image.width = 3;
  image.height = 2;
  image.bytes = {0, 1, 2, 128, 254, 255};
  const std::string png = encode_png(image, {.compression_level = 3});
  EXPECT_EQ(static_cast<unsigned char>(png[24]), 8);
  EXPECT_EQ(static_cast<unsigned char>(png[25]), 0);  // grey
  const PngImage back = decode_png(png, "l.png", PngLayout::kRgb8, kMaxSide);
  ASSERT_EQ(back.bytes.size(), 18u);
  for (std::size_t i = 0; i < image.bytes.size(); ++i) {
    EXPECT_EQ(back.bytes[3 * i], image.bytes[i]);
    EXPECT_EQ(back.bytes[3 * i + 1], image.bytes[i]);
    EXPECT_EQ(back.bytes[3 * i + 2], image.bytes[i]);
  }
}

TEST(Png, SixteenBitSamplesKeepTheirHighByteAsRgb) {
  const PngImage grey = grey16_image(3, 1, {0x00ff, 0x1234, 0xff00});
  const PngImage back = decode_png(encode_png(grey), "g.png", PngLayout::kRgb8, kMaxSide);
  EXPECT_EQ(back.bytes, (std::vector<std::uint8_t>{0, 0, 0, 0x12, 0x12, 0x12, 0xff, 0xff, 0xff}));
  PngImage rgb = grey16_image(1, 1, {0xabcd, 0x0102, 0xfffe});
  rgb.channels = 3;
  const PngImage rgb_back = decode_png(encode_png(rgb), "c.png", PngLayout::kRgb8, kMaxSide);
  EXPECT_EQ(rgb_back.bytes, (std::vector<std::uint8_t>{0xab, 0x01, 0xff}));
}

TEST(Png, ReadsFilesFromAnIndependentEncoderPixelByPixel) {
  const PngImage grey = decode_png(view_of(kGrey16), "grey16", PngLayout::kGrey16Exact, kMaxSide);
  EXPECT_EQ(grey.width, 3);
  EXPECT_EQ(grey.height, 2);
  EXPECT_EQ(samples16(grey), (std::vector<std::uint16_t>{0, 1, 65535, 256, 0x1234, 32768}));

  const PngImage adam7 =
      decode_png(view_of(kAdam7Grey16), "adam7", PngLayout::kGrey16Exact, kMaxSide);
  ASSERT_EQ(adam7.width, 3);
  ASSERT_EQ(adam7.height, 3);
  const std::vector<std::uint16_t> adam7_samples = samples16(adam7);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_EQ(adam7_samples[3 * y + x], 1000 * (3 * y + x) + 7);
  }

  // Palette looked up, transparency dropped without compositing.
  const PngImage palette = decode_png(view_of(kPalette2Bit), "palette", PngLayout::kRgb8, kMaxSide);
  EXPECT_EQ(palette.width, 2);
  EXPECT_EQ(palette.height, 2);
  EXPECT_EQ(palette.bytes,
            (std::vector<std::uint8_t>{255, 0, 0, 0, 128, 255, 10, 20, 30, 255, 0, 0}));

  const PngImage rgba = decode_png(view_of(kRgba8), "rgba", PngLayout::kRgb8, kMaxSide);
  EXPECT_EQ(rgba.bytes,
            (std::vector<std::uint8_t>{1, 2, 3, 250, 251, 252, 0, 0, 0, 100, 150, 200}));

  // The depth reader goes through the same decoder.
  const DepthImage depth =
      decode_depth_png(view_of(kGrey16), test::pinhole(0, 0, 500, 500, 1, 1, 0.001), "grey16");
  EXPECT_EQ(depth.intrinsics.width, 3);
  EXPECT_EQ(depth.pixels, (std::vector<std::uint16_t>{0, 1, 65535, 256, 0x1234, 32768}));
}

TEST(Png, SixteenBitGreyExactRefusesOtherFormats) {
  for (const auto* file : {&kPalette2Bit, &kRgba8}) {
    try {
      decode_png(view_of(*file), "x.png", PngLayout::kGrey16Exact, kMaxSide);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("x.png: PNG is "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not 16-bit grey"), std::string::npos) << e.what();
    }
  }
}

TEST(Png, TruncatedOrCorruptFilesThrowAndPrintNothing) {
  const std::string good = encode_png(
      grey16_image(7, 4, {0, 1, 2, 3,  4,  5,  6,  65535, 100, 200, 300,   400, 500, 600,
                          7, 8, 9, 10, 11, 12, 13, 1000,  0,   0,   65535, 1,   1,   1}));
  const PngImage original = decode_png(good, "good.png", PngLayout::kGrey16Exact, kMaxSide);
  testing::internal::CaptureStderr();
  // Every truncation is refused.
  for (std::size_t n = 0; n < good.size(); ++n) {
    try {
      decode_png(good.substr(0, n), "cut.png", PngLayout::kGrey16Exact, kMaxSide);
      ADD_FAILURE() << "accepted the first " << n << " bytes";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.png: ", 0), 0u) << e.what();
    }
  }
  // Every single-byte change after the signature is refused (the chunk CRCs) or, if it keeps
  // the file valid, gives the same pixels.
  for (std::size_t at = 8; at < good.size(); ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    try {
      EXPECT_EQ(decode_png(bad, "flip.png", PngLayout::kGrey16Exact, kMaxSide).bytes,
                original.bytes)
          << "byte " << at;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("flip.png: ", 0), 0u) << e.what();
    }
  }
  // Changes inside the compressed data with the CRC fixed, so that zlib itself sees them:
  // refused by inflate, by the row count or by the Adler-32 checksum, or the same pixels.
  const std::size_t idat = good.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  const std::size_t length = static_cast<unsigned char>(good[idat - 1]);  // under 256 bytes
  for (std::size_t at = idat + 4; at < idat + 4 + length; ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0xff);
    const std::uint32_t crc = crc32(std::string_view(bad).substr(idat, 4 + length));
    for (int k = 0; k < 4; ++k) {
      bad[idat + 4 + length + k] = static_cast<char>(crc >> (24 - 8 * k));
    }
    try {
      EXPECT_EQ(decode_png(bad, "zlib.png", PngLayout::kGrey16Exact, kMaxSide).bytes,
                original.bytes)
          << "byte " << at;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("zlib.png: corrupt or truncated PNG (", 0), 0u)
          << e.what();
    }
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(Png, RefusesPixelsWhoseChecksumIsWrong) {
  // libpng by default only warns when the checksum arrives after the last row, and hands out
  // the changed pixel; here that is an error.
  testing::internal::CaptureStderr();
  try {
    decode_png(view_of(kStoredBadChecksum), "sum.png", PngLayout::kGrey16Exact, kMaxSide);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("sum.png: corrupt or truncated PNG (", 0), 0u)
        << e.what();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(Png, RefusesLyingHeadersBeforeAllocating) {
  // IHDR claiming 16384x16384 16-bit pixels (512 MB) over 20-odd bytes of data.
  std::string lying(view_of(kGrey16));
  for (const std::size_t at : {16u, 20u}) {
    lying[at] = 0;
    lying[at + 1] = 0;
    lying[at + 2] = 0x40;
    lying[at + 3] = 0;
  }
  const std::uint32_t crc = crc32(std::string_view(lying).substr(12, 17));
  for (int k = 0; k < 4; ++k) lying[29 + k] = static_cast<char>(crc >> (24 - 8 * k));
  try {
    decode_png(lying, "big.png", PngLayout::kGrey16Exact, kMaxSide);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.png: corrupt or truncated PNG (16384x16384 pixels"),
              std::string::npos)
        << e.what();
  }
  // Above the caller's limit: refused from the header alone.
  try {
    decode_png(view_of(kGrey16), "small.png", PngLayout::kGrey16Exact, 2);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "small.png: PNG header claims 3x2 pixels");
  }
  try {
    decode_png("GIF89a", "a.gif", PngLayout::kRgb8, kMaxSide);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "a.gif: not a PNG file");
  }
}

TEST(Png, EncoderRefusesInconsistentImages) {
  PngImage image = grey16_image(2, 2, {1, 2, 3, 4});
  EXPECT_NO_THROW(encode_png(image));
  PngImage short_bytes = image;
  short_bytes.bytes.pop_back();
  EXPECT_THROW(encode_png(short_bytes), Error);
  PngImage two_channels = image;
  two_channels.channels = 2;
  EXPECT_THROW(encode_png(two_channels), Error);
  PngImage four_bits = image;
  four_bits.bit_depth = 4;
  EXPECT_THROW(encode_png(four_bits), Error);
  PngImage empty;
  EXPECT_THROW(encode_png(empty), Error);
  EXPECT_THROW(encode_png(image, {.compression_level = 10}), Error);
  EXPECT_THROW(encode_png(image, {.compression_level = -1}), Error);
}

}  // namespace
}  // namespace fruitmesh
