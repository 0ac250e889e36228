// The learned classifier's input (the crop frame, farthest-point sampling) and its weights file.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <thread>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/network/CropNetwork.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan {
namespace {

using recognition::Points;
using test::TempDir;

// An asymmetric crop about 3 m ahead: an L of two arms of unequal length, a few mm of noise.
Points lCrop(std::uint64_t seed) {
  core::Rng rng(seed);
  Points p;
  for (int i = 0; i < 900; ++i) {
    const double t = rng.uniform();
    const Eigen::Vector3d q = i % 3 == 0 ? Eigen::Vector3d(0.05 * t, 0.12, 0)
                                         : Eigen::Vector3d(0, 0.2 * t, 0.02 * rng.uniform());
    p.push_back((q + Eigen::Vector3d(0.4, -0.3, 3.0) +
                 Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.001)
                    .cast<float>());
  }
  return p;
}

// The largest distance from a point of `from` to its nearest in `to` (input rows of x y z).
double coverGap(const std::vector<float>& from, const std::vector<float>& to) {
  double worst = 0;
  for (std::size_t i = 0; i < from.size(); i += 3) {
    double nearest = 1e300;
    for (std::size_t j = 0; j < to.size(); j += 3) {
      const double dx = from[i] - to[j], dy = from[i + 1] - to[j + 1], dz = from[i + 2] - to[j + 2];
      nearest = std::min(nearest, dx * dx + dy * dy + dz * dz);
    }
    worst = std::max(worst, std::sqrt(nearest));
  }
  return worst;
}

TEST(CropNetworkInput, TurningTheCropAboutTheLineOfSightChangesNothing) {
  const Points crop = lCrop(3);
  const auto a = recognition::cropNetworkInput(crop);
  ASSERT_EQ(a.size(), 256u * 3);
  std::vector<float> all;  // the whole crop in its frame
  const recognition::CropFrame f = recognition::cropFrame(crop);
  for (const auto& q : crop) {
    const Eigen::Vector3f r = f.R_scanner_crop.transpose() * (q - f.centroid);
    all.insert(all.end(), {r.x(), r.y(), r.z()});
  }
  // Farthest-point sampling leaves no crop point farther than this from a sampled one.
  const double cover = coverGap(all, a);
  ASSERT_GT(cover, 0.0);
  for (double angle : {0.3, 1.7, 3.0, -2.2}) {
    // A turn about the scanner-to-centroid line keeps the surface the scanner sees (the
    // vehicle's roll): the crop frame turns with it ...
    const Eigen::Matrix3f R =
        Eigen::AngleAxisf(static_cast<float>(angle), f.centroid.normalized()).toRotationMatrix();
    Points turned;
    for (const auto& q : crop) turned.push_back(R * q);
    const recognition::CropFrame g = recognition::cropFrame(turned);
    EXPECT_LT((g.R_scanner_crop - R * f.R_scanner_crop).cwiseAbs().maxCoeff(), 1e-5)
        << "turned by " << angle << " rad";
    EXPECT_LT((g.centroid - R * f.centroid).norm(), 1e-5);
    // ... so the input is the same points: the same samples until float rounding breaks a
    // near tie between two farthest points, then another cover of the same crop.
    const auto b = recognition::cropNetworkInput(turned);
    ASSERT_EQ(b.size(), a.size());
    EXPECT_NEAR(b[0], a[0], 2e-5);  // the first sample, nearest the centroid, is one point
    EXPECT_LT(coverGap(b, a), cover + 1e-5) << "turned by " << angle << " rad";
    EXPECT_LT(coverGap(a, b), cover + 1e-5) << "turned by " << angle << " rad";
  }
}

TEST(CropNetworkInput, SamplesDistinctPointsThenRepeatsAndRefusesTooFew) {
  const Points crop = lCrop(5);
  recognition::CropInputConfig config;
  config.points = 128;
  const auto in = recognition::cropNetworkInput(crop, config);
  ASSERT_EQ(in.size(), 128u * 3);
  for (std::size_t i = 0; i < 128; ++i)
    for (std::size_t j = i + 1; j < 128; ++j)
      ASSERT_FALSE(in[3 * i] == in[3 * j] && in[3 * i + 1] == in[3 * j + 1] &&
                   in[3 * i + 2] == in[3 * j + 2])
          << "points " << i << " and " << j << " are one";
  // Centred: the sampled points spread around the crop's centroid, within its size.
  for (float v : in) EXPECT_LT(std::abs(v), 0.3f);
  // 40 points for 128: every one, then again in the same order.
  const Points few(crop.begin(), crop.begin() + 40);
  const auto f = recognition::cropNetworkInput(few, config);
  ASSERT_EQ(f.size(), 128u * 3);
  for (std::size_t i = 40; i < 128; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(f[3 * i + k], f[3 * (i - 40) + k]);
  EXPECT_TRUE(recognition::cropNetworkInput(Points(crop.begin(), crop.begin() + 15)).empty());
}

TEST(CropNetwork, BadWeightsFilesAreRefusedByName) {
  TempDir dir;
  auto refused = [](const std::filesystem::path& file, const std::string& why) {
    try {
      recognition::CropNetwork::load(file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
    }
  };
  refused(dir.path() / "none.pt", "no such weights file");
  core::writeFileAtomic(dir.path() / "text.pt", "not a network\n");
  refused(dir.path() / "text.pt", "not a TorchScript file");
  const std::string shipped = core::readFile(recognition::defaultCropNetworkFile());
  core::writeFileAtomic(dir.path() / "half.pt", shipped.substr(0, shipped.size() / 2));
  refused(dir.path() / "half.pt", "not a TorchScript file");
}

TEST(CropNetwork, ShippedWeightsAnswerTheSameOnEveryThread) {
  const auto network = recognition::CropNetwork::load(recognition::defaultCropNetworkFile());
  EXPECT_EQ(network->info().architecture, "pointnet");
  const Points crop = lCrop(7);
  const auto a = network->scores(crop, "crop a");
  ASSERT_EQ(a.size(), 6u);
  double sum = 0;
  for (double s : a) {
    EXPECT_GE(s, 1e-4);
    sum += s;
  }
  EXPECT_NEAR(sum, 1.0, 6e-4);  // six probabilities rounded to 1e-4 (and floored there)
  std::vector<std::vector<double>> others(4);
  std::vector<std::thread> threads;
  for (auto& o : others) threads.emplace_back([&] { o = network->scores(crop, "crop a"); });
  for (auto& t : threads) t.join();
  for (const auto& o : others) EXPECT_EQ(o, a);
  EXPECT_THROW(network->scores(Points(crop.begin(), crop.begin() + 10), "crop b"),
               core::InputError);
}

}  // namespace
}  // namespace pipescan
