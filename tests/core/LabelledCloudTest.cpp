#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "../TestUtil.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Random.hpp"

namespace pipescan::test {
namespace {

core::LabelledCloud randomCloud(std::size_t n) {
  core::Rng rng(8);
  core::LabelledCloud cloud(n);
  for (auto& p : cloud) {
    p.x = static_cast<float>(rng.normal());
    p.y = static_cast<float>(rng.normal());
    p.z = static_cast<float>(rng.uniform(2, 3.5));
    p.intensity = static_cast<float>(rng.uniform());
    p.label = static_cast<std::uint32_t>(rng.below(11));
    p.instance = static_cast<std::uint32_t>(rng.below(40));
    p.line = static_cast<std::uint32_t>(rng.below(400));
    p.t = static_cast<float>(rng.uniform(0, 2));
    p.gx = p.x + 0.001f;
    p.gy = p.y - 0.001f;
    p.gz = p.z;
  }
  return cloud;
}

TEST(LabelledCloud, PcdRoundTripKeepsEveryFieldBitForBit) {
  TempDir dir;
  const auto cloud = randomCloud(5000);
  const auto path = dir.path() / "c.pcd";
  core::writePcd(cloud, path);
  const auto back = core::readPcd(path);
  ASSERT_EQ(back.size(), cloud.size());
  EXPECT_EQ(std::memcmp(back.data(), cloud.data(), cloud.size() * sizeof(core::LabelledPoint)), 0);
  const std::string header = readText(path).substr(0, 400);
  EXPECT_NE(header.find("FIELDS x y z intensity label instance line t gx gy gz"),
            std::string::npos);
  EXPECT_NE(header.find("TYPE F F F F U U U F F F F"), std::string::npos) << header;
  // PCL's header then exactly the points (PCL's own writer maps the file, padded it with a
  // page of zeros, and died of SIGBUS on a full disk): nothing after the last point.
  const std::size_t data = readText(path).find("DATA binary\n");
  ASSERT_NE(data, std::string::npos);
  EXPECT_EQ(std::filesystem::file_size(path),
            data + 12 + cloud.size() * sizeof(core::LabelledPoint));
}

TEST(LabelledCloud, PlyIsWrittenWithTheSameFields) {
  TempDir dir;
  const auto path = dir.path() / "c.ply";
  core::writePly(randomCloud(100), path);
  const std::string text = readText(path);
  for (const char* field : {"x", "y", "z", "intensity", "label", "instance", "line", "gx"})
    EXPECT_NE(text.find(std::string(" ") + field + "\n"), std::string::npos) << field;
  EXPECT_NE(text.find("format binary_little_endian"), std::string::npos);
}

TEST(LabelledCloud, CorruptOrMissingFilesAreInputErrorsNamingTheFile) {
  TempDir dir;
  const auto bad = dir.path() / "bad.pcd";
  std::ofstream(bad) << "this is not a point cloud\n";
  // A cloud cut off half way, as a killed writer without the atomic rename would leave it.
  const auto cut = dir.path() / "cut.pcd";
  core::writePcd(randomCloud(1000), dir.path() / "whole.pcd");
  const std::string whole = readText(dir.path() / "whole.pcd");
  std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() / 2);
  for (const auto& p : {bad, cut, dir.path() / "missing.pcd"}) {
    try {
      core::readPcd(p);
      ADD_FAILURE() << "accepted " << p;
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.file(), p.string());
    }
  }
}

}  // namespace
}  // namespace pipescan::test
