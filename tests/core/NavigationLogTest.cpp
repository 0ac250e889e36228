// navigation.csv: the DVL's bottom-lock column read (and logs written before it still read),
// bad values refused with the file and line, the seconds without lock between two times.

#include <gtest/gtest.h>

#include <fstream>

#include "../TestUtil.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/NavigationLog.hpp"

namespace pipescan::test {
namespace {

const char* kRow = ",0,0,2,0,0,90,0,0,2,0,0,90";

std::filesystem::path write(const TempDir& dir, const std::string& text) {
  const auto file = dir.path() / "navigation.csv";
  std::ofstream(file) << text;
  return file;
}

TEST(NavigationLog, TheDvlColumnIsReadAndItsLossesAddUpBetweenTwoTimes) {
  TempDir dir;
  std::string text = "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw,dvl\n";
  // 10 Hz; bottom lock lost over the steps to 0.3, 0.4 and 0.5 s.
  for (int k = 0; k <= 8; ++k)
    text += std::to_string(0.1 * k) + kRow + (k >= 3 && k <= 5 ? ",0\n" : ",1\n");
  const auto log = core::readNavigationLog(write(dir, text));
  ASSERT_EQ(log.size(), 9u);
  EXPECT_TRUE(log[2].dvl_locked);
  EXPECT_FALSE(log[4].dvl_locked);
  EXPECT_NEAR(core::dvlLostSeconds(log, 0.0, 0.8), 0.3, 1e-12);
  EXPECT_NEAR(core::dvlLostSeconds(log, 0.35, 0.8), 0.2, 1e-12);  // the steps to 0.4 and 0.5
  EXPECT_NEAR(core::dvlLostSeconds(log, 0.5, 0.8), 0.0, 1e-12);
}

TEST(NavigationLog, LogsWithoutTheDvlColumnReadAsLockedAndBadFlagsAreRefused) {
  TempDir dir;
  const std::string old = "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw\n";
  const auto log = core::readNavigationLog(write(dir, old + "0" + kRow + "\n0.1" + kRow + "\n"));
  ASSERT_EQ(log.size(), 2u);
  EXPECT_TRUE(log[1].dvl_locked);
  const std::string header = old.substr(0, old.size() - 1) + ",dvl\n";
  try {
    core::readNavigationLog(write(dir, header + "0" + kRow + ",1\n0.1" + kRow + ",2\n"));
    FAIL() << "a dvl flag of 2 was read";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("navigation.csv:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(core::readNavigationLog(write(dir, header + "0" + kRow + "\n")), core::InputError);
}

}  // namespace
}  // namespace pipescan::test
