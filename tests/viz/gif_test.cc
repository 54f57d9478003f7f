// GIF output: the file decodes (with our decoder, and with PIL when /usr/bin/python3 has it) to
// the frames written, with the documented structure (GIF89a, Netscape loop block, delays), the
// exact palette for <= 256 colours and the 6x7x6 cube otherwise, and LZW code-width and table-
// reset edge cases.

#include "rpn/viz/gif.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/rng.h"
#include "rpn/viz/raster.h"
#include "test_util.h"

namespace rpn::viz {
namespace {

// A frame using `colours` distinct colours in a scrambled layout.
Image frame_with_colours(int w, int h, int colours, uint64_t seed) {
  Rng rng(seed);
  Image im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int c = static_cast<int>(rng.below(static_cast<uint64_t>(colours)));
      uint8_t* p = im.at(x, y);
      p[0] = static_cast<uint8_t>(c * 7);
      p[1] = static_cast<uint8_t>(c * 13 + 1);
      p[2] = static_cast<uint8_t>(255 - c);
    }
  }
  return im;
}

TEST(Gif, StructureIsGif89aWithLoopBlock) {
  Result<std::string> g = encode_gif({filled(3, 2, kWhite)}, {.delay_cs = 7, .loop_count = 0});
  ASSERT_TRUE(g.ok()) << g.error().message;
  const std::string& b = *g;
  EXPECT_EQ(b.substr(0, 6), "GIF89a");
  EXPECT_EQ(static_cast<uint8_t>(b[6]), 3);      // width, little endian
  EXPECT_EQ(static_cast<uint8_t>(b[8]), 2);      // height
  EXPECT_EQ(static_cast<uint8_t>(b[10]), 0xF7);  // 256-entry global colour table
  const size_t netscape = 13 + 768;
  EXPECT_EQ(b.substr(netscape, 3), "\x21\xFF\x0B");
  EXPECT_EQ(b.substr(netscape + 3, 11), "NETSCAPE2.0");
  EXPECT_EQ(b.back(), ';');
}

TEST(Gif, RoundTripExactPalette) {
  // 1, 2, 200 and 256 colours: all exact.
  for (int colours : {1, 2, 200, 256}) {
    std::vector<Image> frames;
    for (int i = 0; i < 3; ++i) frames.push_back(frame_with_colours(31, 17, colours, 10 + i));
    Result<std::string> bytes = encode_gif(frames, {.delay_cs = 12, .loop_count = 3});
    ASSERT_TRUE(bytes.ok());
    Result<GifAnimation> anim = decode_gif(*bytes);
    ASSERT_TRUE(anim.ok()) << anim.error().message;
    EXPECT_EQ(anim->width, 31);
    EXPECT_EQ(anim->height, 17);
    EXPECT_EQ(anim->loop_count, 3);
    ASSERT_EQ(anim->frames.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(anim->frames[i].rgb, frames[i].rgb) << colours << " colours, frame " << i;
      EXPECT_EQ(anim->delays_cs[i], 12);
    }
  }
}

TEST(Gif, MoreThan256ColoursUseAMedianCutPalette) {
  // A gradient with 64 * 64 distinct colours beside two large flat regions (a render's walls and
  // objects): the flat colours come out (nearly) exact, the gradient close.
  Image im(192, 64);
  const Rgb grey{90, 90, 90}, brown{173, 61, 40};
  fill_rect(im, 64, 0, 64, 64, grey);
  fill_rect(im, 128, 0, 64, 64, brown);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      uint8_t* p = im.at(x, y);
      p[0] = static_cast<uint8_t>(x * 4);
      p[1] = static_cast<uint8_t>(y * 4);
      p[2] = static_cast<uint8_t>((x + y) * 2);
    }
  }
  Result<std::string> bytes = encode_gif({im});
  ASSERT_TRUE(bytes.ok());
  Result<GifAnimation> anim = decode_gif(*bytes);
  ASSERT_TRUE(anim.ok()) << anim.error().message;
  const Image& out = anim->frames[0];
  double sum = 0;
  int worst = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      for (int c = 0; c < 3; ++c) {
        const int d = std::abs(im.at(x, y)[c] - out.at(x, y)[c]);
        sum += d;
        worst = std::max(worst, d);
      }
    }
  }
  EXPECT_LT(sum / (64 * 64 * 3), 4.0);  // the old 6x7x6 cube: ~10
  EXPECT_LE(worst, 16);
  for (const auto& [x, colour] : {std::pair{100, grey}, std::pair{150, brown}}) {
    const uint8_t* p = out.at(x, 10);
    EXPECT_LE(std::abs(p[0] - colour.r), 2) << x;
    EXPECT_LE(std::abs(p[1] - colour.g), 2) << x;
    EXPECT_LE(std::abs(p[2] - colour.b), 2) << x;
  }
  // Deterministic bytes.
  EXPECT_EQ(*bytes, *encode_gif({im}));
}

TEST(Gif, LzwEdgeCases) {
  // Sizes around code-width changes (511/512/1023/1024/2047/2048 codes) and table resets
  // (4096 codes): random pixels produce about one code per pixel; a large noisy frame resets the
  // table many times; a constant frame produces long runs.
  for (int n : {1,    2,    3,    250,  254,  255,  256,  257,  258,  509,  510,  511,  512,
                513,  766,  767,  768,  1021, 1022, 1023, 1024, 2045, 2046, 2047, 2048, 2049,
                3836, 3837, 3838, 3839, 3840, 4093, 4094, 4095, 4096, 4097, 9000}) {
    const Image im = frame_with_colours(n, 1, 256, static_cast<uint64_t>(n));
    Result<std::string> bytes = encode_gif({im});
    ASSERT_TRUE(bytes.ok());
    Result<GifAnimation> anim = decode_gif(*bytes);
    ASSERT_TRUE(anim.ok()) << n << " pixels: " << anim.error().message;
    ASSERT_EQ(anim->frames[0].rgb, im.rgb) << n << " pixels";
  }
  for (int colours : {2, 3, 16}) {
    const Image im = frame_with_colours(97, 89, colours, 5);
    Result<GifAnimation> anim = decode_gif(*encode_gif({im}));
    ASSERT_TRUE(anim.ok()) << anim.error().message;
    EXPECT_EQ(anim->frames[0].rgb, im.rgb);
  }
  const Image flat = filled(300, 200, Rgb{10, 20, 30});
  Result<std::string> flat_bytes = encode_gif({flat});
  ASSERT_TRUE(flat_bytes.ok());
  EXPECT_LT(flat_bytes->size(), 2000u);  // long runs compress
  EXPECT_EQ(decode_gif(*flat_bytes)->frames[0].rgb, flat.rgb);
}

TEST(Gif, EncodingIsDeterministic) {
  const std::vector<Image> frames{frame_with_colours(20, 20, 40, 1),
                                  frame_with_colours(20, 20, 40, 2)};
  EXPECT_EQ(*encode_gif(frames), *encode_gif(frames));
}

TEST(Gif, BadFramesAndOptionsAreErrors) {
  EXPECT_FALSE(encode_gif({}).ok());
  EXPECT_FALSE(encode_gif({Image()}).ok());
  Result<std::string> sizes = encode_gif({filled(2, 2, kBlack), filled(3, 2, kBlack)});
  ASSERT_FALSE(sizes.ok());
  EXPECT_NE(sizes.error().message.find("frame 1"), std::string::npos) << sizes.error().message;
  EXPECT_FALSE(encode_gif({filled(2, 2, kBlack)}, {.delay_cs = -1}).ok());
  EXPECT_FALSE(encode_gif({filled(2, 2, kBlack)}, {.delay_cs = 70000}).ok());
  EXPECT_FALSE(encode_gif({filled(2, 2, kBlack)}, {.loop_count = -2}).ok());
  GifWriter w;
  EXPECT_TRUE(w.add(filled(2, 2, kBlack)).ok());
  EXPECT_FALSE(w.add(filled(2, 3, kBlack)).ok());
  EXPECT_EQ(w.num_frames(), 1);
}

TEST(Gif, DecoderRejectsCorruptData) {
  Result<std::string> bytes = encode_gif({frame_with_colours(40, 30, 100, 3)});
  ASSERT_TRUE(bytes.ok());
  EXPECT_FALSE(decode_gif("GIF00a........").ok());
  for (size_t n = 0; n + 1 < bytes->size(); n += 37) {
    Result<GifAnimation> cut = decode_gif(std::string_view(*bytes).substr(0, n));
    EXPECT_FALSE(cut.ok()) << "prefix of " << n << " bytes decoded";
  }
  // Random byte flips in the LZW data never crash (they may or may not decode).
  Rng rng(7);
  for (int t = 0; t < 300; ++t) {
    std::string b = *bytes;
    const size_t at = 13 + 768 + 19 + rng.below(b.size() - 13 - 768 - 19);
    b[at] = static_cast<char>(rng.below(256));
    (void)decode_gif(b);
  }
}

TEST(Gif, WriterWritesAFile) {
  rpn::testing::TempDir dir;
  GifWriter w({.delay_cs = 50, .loop_count = 0});
  for (int i = 0; i < 4; ++i) {
    Image f = filled(24, 12, kBlack);
    draw_text(f, 1, 2, std::to_string(i), kWhite);
    ASSERT_TRUE(w.add(f).ok());
  }
  ASSERT_TRUE(w.write(dir / "out" / "anim.gif").ok());
  Result<GifAnimation> anim = read_gif(dir / "out" / "anim.gif");
  ASSERT_TRUE(anim.ok()) << anim.error().message;
  EXPECT_EQ(anim->frames.size(), 4u);
  EXPECT_EQ(anim->delays_cs, (std::vector<int>{50, 50, 50, 50}));
  EXPECT_EQ(anim->loop_count, 0);
  EXPECT_FALSE(read_gif(dir / "missing.gif").ok());
}

// Whether /usr/bin/python3 can import PIL (python3-pil).
bool has_pil() { return std::system("/usr/bin/python3 -c 'import PIL' >/dev/null 2>&1") == 0; }

// Writes the Python script `text` to `path`; returns the path.
std::string write_script(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

// An independent check with PIL (python3-pil), skipped when it is not installed: frame count,
// size, loop, delay and every pixel of every frame (as a SHA-256), on files that cross LZW code-
// width changes, table resets and the cube palette.
TEST(Gif, PillowReadsOurFiles) {
  if (!has_pil()) GTEST_SKIP() << "/usr/bin/python3 has no PIL";
  rpn::testing::TempDir dir;
  const std::string script = write_script(dir / "check.py", R"(import hashlib, sys
from PIL import Image, ImageSequence
im = Image.open(sys.argv[1])
print(im.n_frames, im.size[0], im.size[1], im.info.get('loop'), im.info.get('duration'))
for f in ImageSequence.Iterator(im):
    print(hashlib.sha256(f.convert('RGB').tobytes()).hexdigest())
)");
  struct Case {
    std::vector<Image> frames;
    bool exact;
  };
  std::vector<Case> cases;
  cases.push_back({{frame_with_colours(33, 21, 100, 20), frame_with_colours(33, 21, 100, 21),
                    frame_with_colours(33, 21, 100, 22)},
                   true});
  for (int n : {255, 256, 511, 767, 1023, 2047, 3838, 3839, 4095, 9000}) {
    cases.push_back({{frame_with_colours(n, 1, 256, static_cast<uint64_t>(n))}, true});
  }
  // 256 colours (colour 0 of frame_with_colours is (0, 1, 255)) over two frames.
  cases.push_back({{frame_with_colours(160, 120, 256, 3), filled(160, 120, Rgb{0, 1, 255})}, true});
  {
    Image gradient(64, 64);  // over 256 colours: the cube
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 64; ++x) {
        gradient.at(x, y)[0] = static_cast<uint8_t>(x * 4);
        gradient.at(x, y)[1] = static_cast<uint8_t>(y * 4);
      }
    }
    cases.push_back({{gradient}, false});
  }
  for (size_t c = 0; c < cases.size(); ++c) {
    const auto gif = dir / fmt::format("case{}.gif", c);
    ASSERT_TRUE(write_gif(cases[c].frames, 9, gif).ok());
    const auto out = dir / "out.txt";
    ASSERT_EQ(
        std::system(
            fmt::format("/usr/bin/python3 {} {} > {}", script, gif.string(), out.string()).c_str()),
        0);
    Result<std::string> text = read_file(out);
    ASSERT_TRUE(text.ok());
    // What PIL must see: our decoder's frames, which equal the input when the palette is exact.
    Result<GifAnimation> ours = read_gif(gif);
    ASSERT_TRUE(ours.ok()) << ours.error().message;
    const Image& f0 = cases[c].frames[0];
    std::string expected =
        fmt::format("{} {} {} 0 90\n", cases[c].frames.size(), f0.width, f0.height);
    for (size_t i = 0; i < cases[c].frames.size(); ++i) {
      if (cases[c].exact) {
        EXPECT_EQ(ours->frames[i].rgb, cases[c].frames[i].rgb) << "case " << c;
      }
      expected += sha256_hex(ours->frames[i].rgb) + "\n";
    }
    EXPECT_EQ(*text, expected) << "case " << c;
  }
}

// Our decoder on a file from an independent encoder: Pillow writes an interlaced GIF with a
// 16-colour palette (LZW minimum code size 4) and the raw RGB it encodes.
TEST(Gif, DecodesPillowsInterlacedFile) {
  if (!has_pil()) GTEST_SKIP() << "/usr/bin/python3 has no PIL";
  rpn::testing::TempDir dir;
  const std::string script = write_script(dir / "make.py", R"(import sys
from PIL import Image
im = Image.new('P', (37, 23))
pal = []
for i in range(16): pal += [i * 16, 255 - i * 16, (i * 7) % 256]
im.putpalette(pal)
im.putdata([(x * 3 + y * 5) % 16 for y in range(23) for x in range(37)])
im.save(sys.argv[1] + '/p.gif', interlace=True)
open(sys.argv[1] + '/p.rgb', 'wb').write(im.convert('RGB').tobytes())
)");
  ASSERT_EQ(std::system(("/usr/bin/python3 " + script + " " + dir.path().string()).c_str()), 0);
  Result<GifAnimation> anim = read_gif(dir / "p.gif");
  ASSERT_TRUE(anim.ok()) << anim.error().message;
  Result<std::string> rgb = read_file(dir / "p.rgb");
  ASSERT_TRUE(rgb.ok());
  ASSERT_EQ(anim->frames.size(), 1u);
  EXPECT_EQ(anim->width, 37);
  EXPECT_EQ(anim->height, 23);
  EXPECT_EQ(std::string(anim->frames[0].rgb.begin(), anim->frames[0].rgb.end()), *rgb);
}

}  // namespace
}  // namespace rpn::viz
