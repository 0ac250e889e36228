#include <gtest/gtest.h>

#include <cmath>

#include "pipescan/core/Random.hpp"
#include "pipescan/core/Rpy.hpp"

namespace pipescan {
namespace {

TEST(Rpy, RoundTripsEveryRotationIncludingPitchAtNinetyDegrees) {
  core::Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const double roll = rng.uniform(-M_PI, M_PI), yaw = rng.uniform(-M_PI, M_PI);
    // Every tenth pitch at the gimbal lock (an upright elbow of the test structure).
    const double pitch =
        i % 10 == 0 ? (i % 20 == 0 ? M_PI / 2 : -M_PI / 2) : rng.uniform(-M_PI / 2, M_PI / 2);
    const Eigen::Matrix3d R = core::rotationFromRpy(roll, pitch, yaw);
    const Eigen::Vector3d rpy = core::rpyFromRotation(R);
    EXPECT_LT((core::rotationFromRpy(rpy.x(), rpy.y(), rpy.z()) - R).norm(), 1e-9)
        << roll << " " << pitch << " " << yaw;
  }
}

}  // namespace
}  // namespace pipescan
