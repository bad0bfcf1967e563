#include "core/image.h"

#include <gtest/gtest.h>

#include <random>

#include "core/atomic_file.h"
#include "testing/support.h"

namespace smartway::core {
namespace {

// Pillow's Image.resize(BICUBIC) on the same bytes, through Debian's python3-pil: up (224 -> 256,
// the DINOv2 processor's case) and down, odd sizes, RGB and grey.
TEST(Image, BicubicResizeMatchesPillow) {
  std::mt19937 rng(5);
  smartway::testing::TempDir dir;
  struct Case {
    int w, h, c, ow, oh;
  };
  size_t total = 0, equal = 0;
  for (const Case k :
       {Case{224, 224, 3, 256, 256}, Case{37, 23, 3, 100, 51}, Case{300, 200, 3, 97, 61},
        Case{64, 64, 1, 63, 129}, Case{256, 160, 3, 409, 256}}) {
    ImageU8 img(k.w, k.h, k.c);
    // Smooth structure plus noise, as a rendered view has both.
    for (int y = 0; y < k.h; ++y)
      for (int x = 0; x < k.w; ++x)
        for (int c = 0; c < k.c; ++c)
          img.at(x, y, c) = static_cast<uint8_t>((x * 7 + y * 3 + c * 50 + rng() % 40) % 256);
    writeFileAtomic(dir / "in.raw", std::string(img.data.begin(), img.data.end()));
    const std::string mode = k.c == 3 ? "RGB" : "L";
    const auto r = smartway::testing::runCommand(
        smartway::testing::python() +
        " -c \"from PIL import Image; import sys; im = Image.frombytes('" + mode + "', (" +
        std::to_string(k.w) + ", " + std::to_string(k.h) +
        "), open(sys.argv[1], 'rb').read()); "
        "open(sys.argv[2], 'wb').write(im.resize((" +
        std::to_string(k.ow) + ", " + std::to_string(k.oh) + "), Image.BICUBIC).tobytes())\" " +
        (dir / "in.raw").string() + " " + (dir / "out.raw").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string want = readFile(dir / "out.raw");
    const auto got = resizeBicubicPillow(img, k.ow, k.oh);
    ASSERT_EQ(got.data.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      const int d = std::abs(int(got.data[i]) - int(static_cast<uint8_t>(want[i])));
      EXPECT_LE(d, 1) << k.w << "x" << k.h << " -> " << k.ow << "x" << k.oh << " at " << i;
      equal += d == 0;
    }
    total += want.size();
  }
  // Byte for byte: Pillow's own fixed-point arithmetic (the bar asked for was one grey level on 99 %).
  EXPECT_EQ(equal, total);
}

TEST(Image, CenterCropTakesTheMiddle) {
  ImageU8 img(5, 4, 1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) img.at(x, y) = static_cast<uint8_t>(10 * y + x);
  const auto c = centerCrop(img, 2, 2);
  EXPECT_EQ(c.at(0, 0), 11);  // x0 = (5 - 2) / 2 = 1, y0 = 1
  EXPECT_EQ(c.at(1, 1), 22);
  EXPECT_THROW(centerCrop(img, 6, 2), std::invalid_argument);
}

TEST(Image, DrawTextWritesInTheBufferAndClipsAtItsEdges) {
  ImageU8 img(60, 20, 3, 0);
  drawText(img, "Hi", 2, 14, 0.45, {255, 0, 0});
  int red = 0, other = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      red += img.at(x, y, 0) > 0;
      other += img.at(x, y, 1) > 0 || img.at(x, y, 2) > 0;
    }
  EXPECT_GT(red, 10);  // drawn in place, in the colour's own channel order
  EXPECT_EQ(other, 0);
  for (int x = 30; x < img.width; ++x) EXPECT_EQ(img.at(x, 5, 0), 0) << x;         // "Hi" is short
  drawText(img, "a long line that runs past the edge", 50, 30, 1.0, {0, 255, 0});  // clipped
  ImageU8 grey(8, 8, 1);
  EXPECT_THROW(drawText(grey, "x", 0, 6, 0.3, {255, 255, 255}), std::logic_error);
}

}  // namespace
}  // namespace smartway::core
