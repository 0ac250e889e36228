// poseJson / poseFromJson: the round trip, and a pose no reader can take refused as a json
// exception (which each file reader turns into one line naming the file).

#include <gtest/gtest.h>

#include "pipescan/core/PoseJson.hpp"

namespace pipescan::test {
namespace {

TEST(PoseJson, RoundTripKeepsThePose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.6, 0.25, 2.7);
  const Eigen::Isometry3d back = core::poseFromJson(core::poseJson(T));
  // JSON keeps doubles to the last bit; the quaternion's renormalisation costs a few ulps.
  EXPECT_LT((back.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(PoseJson, ShortListsAndZeroQuaternionsAreRefused) {
  const nlohmann::json good = {{"position_m", {1, 2, 3}}, {"quaternion_xyzw", {0, 0, 0, 1}}};
  EXPECT_NO_THROW(core::poseFromJson(good));
  nlohmann::json j = good;
  j["quaternion_xyzw"] = {0.5, 0.5};  // read past its end once (std::out_of_range)
  EXPECT_THROW(core::poseFromJson(j), nlohmann::json::exception);
  j = good;
  j["position_m"] = {1, 2, 3, 4};
  EXPECT_THROW(core::poseFromJson(j), nlohmann::json::exception);
  j = good;
  j["quaternion_xyzw"] = {0, 0, 0, 0};  // normalises to NaN
  EXPECT_THROW(core::poseFromJson(j), nlohmann::json::exception);
  j = good;
  j["quaternion_xyzw"] = {1e200, 0, 0, 1e200};  // its squared norm overflows
  EXPECT_THROW(core::poseFromJson(j), nlohmann::json::exception);
  j = good;
  j.erase("position_m");
  EXPECT_THROW(core::poseFromJson(j), nlohmann::json::exception);
}

}  // namespace
}  // namespace pipescan::test
