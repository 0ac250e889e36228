#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pipescan::test
