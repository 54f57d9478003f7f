// PNG output: exact round trip, determinism, atomic writes and clear errors on bad input.

#include "rpn/viz/png.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rpn/base/files.h"
#include "rpn/viz/raster.h"
#include "test_util.h"

namespace rpn::viz {
namespace {

// A test pattern where every pixel differs from its neighbours in every channel.
Image pattern(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.at(x, y);
      p[0] = static_cast<uint8_t>(x * 37 + y * 11);
      p[1] = static_cast<uint8_t>(x * 5 + y * 71 + 3);
      p[2] = static_cast<uint8_t>((x ^ y) * 13);
    }
  }
  return im;
}

TEST(Png, RoundTripIsExact) {
  rpn::testing::TempDir dir;
  for (auto [w, h] : {std::pair{1, 1}, std::pair{17, 5}, std::pair{64, 48}}) {
    const Image im = pattern(w, h);
    const auto path = dir / "a" / "b.png";  // parent directories are created
    ASSERT_TRUE(write_png(im, path).ok());
    Result<Image> back = read_png(path);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->width, w);
    EXPECT_EQ(back->height, h);
    EXPECT_EQ(back->rgb, im.rgb);
  }
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "a")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(Png, EncodingIsDeterministicAndStartsWithTheSignature) {
  const Image im = pattern(9, 7);
  Result<std::string> a = encode_png(im);
  Result<std::string> b = encode_png(im);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_EQ(a->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(Png, MalformedImagesAreErrors) {
  EXPECT_FALSE(encode_png(Image()).ok());
  Image bad(4, 4);
  bad.rgb.pop_back();
  Result<std::string> r = encode_png(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("4 x 4"), std::string::npos) << r.error().message;
  rpn::testing::TempDir dir;
  EXPECT_FALSE(write_png(bad, dir / "x.png").ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Png, BadFilesAreOneLineErrors) {
  rpn::testing::TempDir dir;
  // Missing file.
  Result<Image> missing = read_png(dir / "nope.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nope.png"), std::string::npos);
  // Not a PNG.
  ASSERT_TRUE(write_file_atomic(dir / "text.png", "hello, world").ok());
  Result<Image> text = read_png(dir / "text.png");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message.find('\n'), std::string::npos);
  EXPECT_NE(text.error().message.find("text.png"), std::string::npos) << text.error().message;
  // Truncated PNG: every proper prefix fails cleanly.
  Result<std::string> bytes = encode_png(pattern(20, 20));
  ASSERT_TRUE(bytes.ok());
  for (size_t n : {size_t{0}, size_t{8}, size_t{30}, bytes->size() / 2, bytes->size() - 13}) {
    Result<Image> cut = decode_png(std::string_view(*bytes).substr(0, n));
    EXPECT_FALSE(cut.ok()) << "prefix of " << n << " bytes decoded";
    if (!cut.ok()) {
      EXPECT_EQ(cut.error().message.find('\n'), std::string::npos);
    }
  }
  // A corrupted data byte is caught by the CRC or zlib.
  std::string flipped = *bytes;
  flipped[flipped.size() / 2] ^= 0x5A;
  EXPECT_FALSE(decode_png(flipped).ok());
}

TEST(Png, WriteIntoAMissingDirectoryFails) {
  rpn::testing::TempDir dir;
  ASSERT_TRUE(write_file_atomic(dir / "file", "x").ok());
  // "file" is a regular file, so "file/out.png" cannot be created.
  Status s = write_png(filled(2, 2, kWhite), dir / "file" / "out.png");
  EXPECT_FALSE(s.ok());
}

}  // namespace
}  // namespace rpn::viz
