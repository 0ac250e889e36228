// Model clouds and their symmetries, ICP pose from a perturbed guess, track fusion.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "../TestUtil.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"
#include "pipescan/recognition/pose/ObjectPose.hpp"
#include "pipescan/recognition/pose/TrackPose.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan {
namespace {

using recognition::ModelCloud;
using test::sourceDir;

// Ideal views of one class from the 42 directions of a level-1 sphere (as a database holds).
struct ModelFixture {
  sim::ObjectViewRenderer sim{sourceDir() / "models", sim::ViewMode::kIdeal};
  std::vector<recognition::ObjectPort> ports(int class_id) const {
    std::vector<recognition::ObjectPort> out;
    for (const auto& e : sim.catalog())
      if (e.class_id == class_id)
        for (const auto& p : e.ports) out.push_back({p.name, p.position_m, p.axis});
    return out;
  }
  ModelCloud model(int class_id) const {
    std::vector<recognition::ViewRenderer::View> views;
    for (const auto& d : recognition::tessellatedSphere(1)) {
      const auto v = sim.render(class_id, d, 2.75, 0);
      views.push_back({recognition::cloudPoints(v.cloud), v.T_sensor_object});
    }
    return recognition::modelCloudFromViews(class_id, views, ports(class_id));
  }
};

const ModelFixture& fixture() {
  static const ModelFixture f;
  return f;
}

TEST(ModelCloud, FindsTheSymmetriesOfTheCatalogModels) {
  // Elbow: the half turn about the diagonal between its ports swaps them. R-Tee: the half turn
  // about its branch swaps its run's ports. R-Socket: a solid of revolution about its axis.
  const ModelCloud elbow = fixture().model(2);
  const Eigen::Matrix3d diagonal =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  bool found = false;
  for (const auto& S : elbow.symmetry.rotations) found = found || (S - diagonal).norm() < 1e-9;
  EXPECT_TRUE(found) << elbow.symmetry.rotations.size() << " rotations";
  EXPECT_FALSE(elbow.symmetry.axis.has_value());

  const ModelCloud tee = fixture().model(3);
  const Eigen::Matrix3d about_branch =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  found = false;
  for (const auto& S : tee.symmetry.rotations) found = found || (S - about_branch).norm() < 1e-9;
  EXPECT_TRUE(found);

  const ModelCloud socket = fixture().model(4);
  ASSERT_TRUE(socket.symmetry.axis.has_value());
  EXPECT_GT(std::abs(socket.symmetry.axis->x()), 0.999);

  // The 3-way ball valve's lever and branch make it asymmetric: only the identity.
  const ModelCloud three_way = fixture().model(6);
  EXPECT_EQ(three_way.symmetry.rotations.size(), 1u);
  EXPECT_FALSE(three_way.symmetry.axis.has_value());
}

TEST(ModelCloud, EquivalentPosesOfASymmetricModelScoreZeroError) {
  const ModelCloud tee = fixture().model(3);
  const Eigen::Matrix3d R = core::rotationFromRpy(0.3, -0.2, 1.1);
  for (const auto& S : tee.symmetry.rotations) {
    EXPECT_NEAR(recognition::symmetricAngle(R, R * S, tee.symmetry), 0.0, 1e-7);
    EXPECT_LT((recognition::nearestEquivalent(R, R * S, tee.symmetry) - R).norm(), 1e-9);
  }
  // A turn that is no symmetry still counts in full.
  const Eigen::Matrix3d off =
      R * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(recognition::symmetricAngle(R, off, tee.symmetry), 0.2, 1e-7);

  // A solid of revolution: any roll about its axis is the same pose, a tilt of it is not.
  const ModelCloud socket = fixture().model(4);
  const Eigen::Matrix3d rolled =
      R * Eigen::AngleAxisd(1.234, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(recognition::symmetricAngle(R, rolled, socket.symmetry), 0.0, 1e-7);
  EXPECT_LT((recognition::nearestEquivalent(R, rolled, socket.symmetry) - R).norm(), 1e-6);
  const Eigen::Matrix3d tilted =
      R * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(recognition::symmetricAngle(R, tilted, socket.symmetry), 0.1, 1e-6);
}

TEST(ObjectPose, IcpFromAPerturbedGuessReturnsTheTruePose) {
  // A clean view from a direction between the database's, the guess 3 cm and 8 degrees off:
  // the pose comes back within 2 mm and 1.5 degrees (the views' 4 mm voxels average out; the
  // Elbow's torus slides along itself, only its sockets' rims hold the turn: 1.2 degrees).
  for (int class_id : {1, 2, 5, 6}) {
    const ModelCloud model = fixture().model(class_id);
    const Eigen::Vector3d direction = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    const auto view = fixture().sim.render(class_id, direction, 2.6, 0);
    const recognition::Points crop = recognition::cloudPoints(view.cloud);
    Eigen::Isometry3d guess = view.T_sensor_object;
    guess.translation() += Eigen::Vector3d(0.02, -0.015, 0.015);
    guess.linear() = guess.linear() *
                     Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d(0.2, 1, 0.3).normalized())
                         .toRotationMatrix();
    recognition::PoseQuery query;
    query.position = view.T_sensor_object.translation().cast<float>();
    query.at_intersection = true;
    query.view_guess = guess;
    recognition::PoseConfig config;
    config.roll_seeds = 1;  // the guess alone: no pipes, no turns
    const auto pose = recognition::estimatePose(crop, query, model, config);
    const double position_error =
        (pose.T_sensor_object.translation() - view.T_sensor_object.translation()).norm();
    const double angle_error = recognition::symmetricAngle(
        pose.T_sensor_object.rotation(), view.T_sensor_object.rotation(), model.symmetry);
    EXPECT_LT(position_error, 0.002) << "class " << class_id;
    EXPECT_LT(angle_error * 180 / M_PI, 1.5) << "class " << class_id;
    EXPECT_GT(pose.overlap, 0.95) << "class " << class_id;
  }
}

TEST(ObjectPose, PipesAloneFixTheRotationOfAnElbow) {
  // No view guess: the two pipes' directions and the ports they enter give the rotation
  // (up to the elbow's own symmetry), ICP the rest.
  const ModelCloud model = fixture().model(2);
  const Eigen::Vector3d direction = Eigen::Vector3d(-0.2, 0.4, 0.9).normalized();
  const auto view = fixture().sim.render(2, direction, 2.4, 0);
  recognition::PoseQuery query;
  query.position = view.T_sensor_object.translation().cast<float>() + Eigen::Vector3f(0.01f, 0, 0);
  query.at_intersection = true;
  for (const auto& port : model.ports)
    query.pipe_directions.push_back((view.T_sensor_object.rotation() * port.axis).cast<float>());
  const auto pose = recognition::estimatePose(recognition::cloudPoints(view.cloud), query, model);
  EXPECT_LT((pose.T_sensor_object.translation() - view.T_sensor_object.translation()).norm(),
            0.002);
  EXPECT_LT(recognition::symmetricAngle(pose.T_sensor_object.rotation(),
                                        view.T_sensor_object.rotation(), model.symmetry),
            1.5 * M_PI / 180);  // as above: the torus slides along itself
  EXPECT_LT(pose.pipe_angle_rad, 0.03);
}

TEST(TrackPose, FusionIgnoresOutliersAndSymmetricFlips) {
  const ModelCloud tee = fixture().model(3);
  const Eigen::Matrix3d S = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = core::rotationFromRpy(0.1, 0.2, 0.3);
  truth.translation() = Eigen::Vector3d(1, 2, 0.5);
  core::Rng rng(5);
  std::vector<recognition::MapPose> poses;
  for (int i = 0; i < 20; ++i) {
    recognition::MapPose p;
    p.overlap = 0.9;
    p.rms_m = 0.002;
    p.T_map_object = truth;
    p.T_map_object.translation() +=
        Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.003;
    p.T_map_object.linear() =
        truth.linear() *
        Eigen::AngleAxisd(0.02 * rng.normal(), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        (i % 2 ? S : Eigen::Matrix3d::Identity());  // half of them the symmetric equivalent
    poses.push_back(p);
  }
  for (int i = 0; i < 5; ++i) {  // wrong fits: far off, turned
    recognition::MapPose p = poses[i];
    p.T_map_object.translation() += Eigen::Vector3d(0.1, 0, 0);
    p.T_map_object.linear() = p.T_map_object.linear() *
                              Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    poses.push_back(p);
  }
  recognition::MapPose bad_fit = poses[0];
  bad_fit.overlap = 0.2;  // fails the fit test
  bad_fit.T_map_object.translation() += Eigen::Vector3d(0, 0, 0.02);
  poses.push_back(bad_fit);
  const auto fused = recognition::fuseTrackPose(poses, tee.symmetry);
  ASSERT_TRUE(fused.valid);
  EXPECT_EQ(fused.candidates, 25);
  EXPECT_EQ(fused.used, 20);
  EXPECT_LT((fused.T_map_object.translation() - truth.translation()).norm(), 0.003);
  EXPECT_LT(
      recognition::symmetricAngle(fused.T_map_object.rotation(), truth.rotation(), tee.symmetry),
      0.015);
  EXPECT_LT(fused.position_spread_m, 0.008);
  EXPECT_FALSE(recognition::fuseTrackPose({bad_fit}, tee.symmetry).valid);
}

}  // namespace
}  // namespace pipescan
