#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pipescan/core/Image.hpp"

namespace pipescan::test {
namespace {

std::size_t ink(const std::string& text) {
  core::Image image(200, 40);
  image.drawText(4, 4, text, {0, 0, 0}, 2);
  std::size_t dark = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) dark += image.at(x, y)[0] == 0;
  return dark;
}

TEST(Image, TextDrawsEveryStrokeOfEveryCharacter) {
  // Characters do not overlap, so a string's ink is the sum of its characters' inks: a glyph
  // that lost strokes (as the last digits of numbers did when the font's vertex buffer was
  // sized by its average) breaks the sum.
  for (int a = 0; a < 10; ++a) {
    EXPECT_GT(ink(std::to_string(a)), 10u) << a;
    for (int b = 0; b < 10; ++b) {
      const std::string x = std::to_string(a), y = std::to_string(b);
      EXPECT_EQ(ink(x + y), ink(x) + ink(y)) << x << y;
    }
  }
  EXPECT_EQ(ink("100 %"), ink("1") + 2 * ink("0") + ink("%"));
}

// Black pixels in row y.
int blackInRow(const core::Image& image, int y) {
  int n = 0;
  for (int x = 0; x < image.width; ++x) n += image.at(x, y)[0] == 0;
  return n;
}

TEST(Image, LinesReachingFarOutsideAreClippedToWhatShows) {
  // A navigation estimate of 1e300 m once made drawLine step 1e300 times. Clipped, the line
  // across the picture blackens exactly its row, and the one inside is drawn as before.
  core::Image image(20, 10);
  image.drawLine(-1e300, 5, 1e300, 5, {0, 0, 0});
  EXPECT_EQ(blackInRow(image, 5), 20);
  EXPECT_EQ(blackInRow(image, 4) + blackInRow(image, 6), 0);
  core::Image inside(20, 10), reference(20, 10);
  inside.drawLine(2, 3, 17, 8, {0, 0, 0});
  for (int i = 0; i <= 15; ++i)  // 15 unit steps along x, y rounded: the unclipped walk
    reference.set(2 + i, static_cast<int>(std::lround(3 + i / 3.0)), {0, 0, 0});
  EXPECT_EQ(inside.rgb, reference.rgb);
  core::Image untouched(20, 10), blank(20, 10);
  untouched.drawLine(std::nan(""), 0, 5, 5, {0, 0, 0});
  untouched.drawLine(-1e300, -1e300, -1e299, -1e300, {0, 0, 0});  // wholly outside
  EXPECT_EQ(untouched.rgb, blank.rgb);
  // A rectangle far larger than the picture costs its visible part only.
  untouched.fillRect(-2000000000, -2000000000, 2100000000, 2000000005, {0, 0, 0});
  EXPECT_EQ(blackInRow(untouched, 4), 20);
  EXPECT_EQ(blackInRow(untouched, 5), 0);
}

}  // namespace
}  // namespace pipescan::test
