// The structure rebuilt from tracks' poses, written as a scene the simulator accepts,
// scored against the true scene; bad inputs to the scene writer refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"
#include "pipescan/recognition/scoring/TwinScore.hpp"
#include "pipescan/recognition/twin/StructureTwin.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan {
namespace {

using test::sourceDir;
using test::TempDir;

struct Fixture {
  sim::Scene scene =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  std::vector<recognition::ObjectClass> classes;
  std::vector<recognition::ModelCloud> models;  // symmetries only (no points needed here)
  recognition::TrueStructure truth;
  Fixture() {
    for (const auto& o : scene.objects) {
      recognition::TrueObject t{o.instance, o.id, o.model->class_id, o.T_world_object, {}};
      for (const auto& p : o.model->ports) t.ports.push_back({p.name, p.position_m, p.axis});
      truth.objects.push_back(t);
      if (std::none_of(classes.begin(), classes.end(),
                       [&](const auto& c) { return c.id == o.model->class_id; })) {
        classes.push_back({o.model->class_id, o.model->name, o.model->slug, t.ports});
        recognition::ModelCloud m;
        m.class_id = o.model->class_id;
        m.ports = t.ports;
        models.push_back(m);
      }
    }
    for (const auto& p : scene.pipes)
      if (p.from.valid() && p.to.valid())
        truth.pipes.push_back(
            {p.from.object, scene.objects[p.from.object].model->ports[p.from.port].name,
             p.to.object, scene.objects[p.to.object].model->ports[p.to.port].name});
  }
  // One track per object with `n` poses scattered by sigma_m and sigma_rad, and each pipe seen
  // in three scans.
  std::pair<std::vector<recognition::TwinTrack>, std::vector<recognition::PipeSighting>> tracks(
      double sigma_m, double sigma_rad, std::uint64_t seed) const {
    core::Rng rng(seed);
    std::vector<recognition::TwinTrack> out;
    for (const auto& o : truth.objects) {
      recognition::TwinTrack t;
      t.class_id = o.class_id;
      t.observations = 20;
      t.position_map = o.T_world_object.translation();
      for (int k = 0; k < 20; ++k) {
        recognition::MapPose p;
        p.overlap = 0.95;
        p.rms_m = 0.002;
        p.T_map_object = o.T_world_object;
        p.T_map_object.translation() +=
            sigma_m * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
        p.T_map_object.linear() =
            p.T_map_object.linear() *
            Eigen::AngleAxisd(
                sigma_rad * rng.normal(),
                Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized())
                .toRotationMatrix();
        t.poses.push_back(p);
      }
      out.push_back(t);
    }
    std::vector<recognition::PipeSighting> sightings;
    for (const auto& p : truth.pipes)
      for (int k = 0; k < 3; ++k) sightings.push_back({p.object_a, p.object_b});
    return {out, sightings};
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void expectMatchesTheTruth(const recognition::StructureTwin& twin, double position_m,
                           double angle_deg) {
  const auto& f = fixture();
  const auto s =
      recognition::scoreTwin(twin, f.classes, f.models, f.truth, Eigen::Isometry3d::Identity());
  EXPECT_EQ(s.found, static_cast<int>(f.truth.objects.size()));
  EXPECT_DOUBLE_EQ(s.f1, 1.0);
  EXPECT_LT(s.all.median_position_m, position_m);
  EXPECT_LT(s.all.median_angle_rad * 180 / M_PI, angle_deg);
  EXPECT_EQ(s.connections_right, s.true_connections);
  EXPECT_DOUBLE_EQ(s.connection_f1, 1.0);
}

TEST(Twin, ExactPosesRebuildTheSceneObjectForObject) {
  const auto& f = fixture();
  const auto [tracks, sightings] = f.tracks(0.0, 0.0, 1);
  const auto twin = recognition::buildTwin(tracks, sightings, f.classes, f.models);
  ASSERT_EQ(twin.objects.size(), f.truth.objects.size());
  EXPECT_EQ(twin.pipes.size(), f.truth.pipes.size());
  EXPECT_EQ(twin.connections_dropped, 0);
  expectMatchesTheTruth(twin, 1e-6, 1e-4);
  // The simulator accepts what the writer wrote.
  TempDir dir;
  core::writeFileAtomic(dir.path() / "twin.yaml", recognition::twinSceneYaml(twin, f.classes));
  const sim::Scene rebuilt = sim::loadScene(dir.path() / "twin.yaml", sourceDir() / "models");
  EXPECT_EQ(rebuilt.objects.size(), f.scene.objects.size());
  EXPECT_EQ(rebuilt.pipes.size(), f.truth.pipes.size());
}

TEST(Twin, NoisyPosesAreSquaredIntoAValidScene) {
  // 1 cm and 2 degrees of scatter per pose: the fused, squared twin still validates (ports
  // collinear within the checker's 1 mm and 0.5 degrees) and stands within 1 cm of the truth.
  const auto& f = fixture();
  const auto [tracks, sightings] = f.tracks(0.01, 2 * M_PI / 180, 7);
  const auto twin = recognition::buildTwin(tracks, sightings, f.classes, f.models);
  expectMatchesTheTruth(twin, 0.01, 0.5);
  TempDir dir;
  core::writeFileAtomic(dir.path() / "twin.yaml", recognition::twinSceneYaml(twin, f.classes));
  EXPECT_NO_THROW(sim::loadScene(dir.path() / "twin.yaml", sourceDir() / "models"));
}

TEST(Twin, FalseTracksAndLoneSightingsAreLeftOut) {
  const auto& f = fixture();
  auto [tracks, sightings] = f.tracks(0.0, 0.0, 1);
  recognition::TwinTrack ghost = tracks[0];  // a second candidate 10 cm from an object
  ghost.observations = 3;
  for (auto& p : ghost.poses) p.T_map_object.translation() += Eigen::Vector3d(0.1, 0, 0);
  tracks.push_back(ghost);
  recognition::TwinTrack crowding = tracks[1];  // seen often, but where another object stands
  crowding.observations = 5;
  tracks.push_back(crowding);
  // Seen often, posed well, but halfway along the 0.6 m pipe from elbow-top-s to ball-top (a
  // leg under a pipe looks so): that pipe was seen entering both, nothing stands between.
  recognition::TwinTrack on_pipe = tracks[10];
  const Eigen::Vector3d middle = 0.5 * (f.truth.objects[10].T_world_object.translation() +
                                        f.truth.objects[12].T_world_object.translation());
  for (auto& p : on_pipe.poses) p.T_map_object.translation() = middle;
  tracks.push_back(on_pipe);
  sightings.push_back({0, 5});  // one sighting of a pipe that is not there
  const auto twin = recognition::buildTwin(tracks, sightings, f.classes, f.models);
  EXPECT_EQ(twin.objects.size(), f.truth.objects.size());
  EXPECT_EQ(twin.tracks_too_close, 1);
  EXPECT_EQ(twin.tracks_on_pipes, 1);
  expectMatchesTheTruth(twin, 1e-6, 1e-4);
}

TEST(Twin, WriterRefusesWhatNoSceneCouldHold) {
  const auto& f = fixture();
  const auto [tracks, sightings] = f.tracks(0.0, 0.0, 1);
  const auto good = recognition::buildTwin(tracks, sightings, f.classes, f.models);
  ASSERT_GE(good.pipes.size(), 2u);
  auto refused = [&](recognition::StructureTwin twin, const std::string& words) {
    try {
      (void)recognition::twinSceneYaml(twin, f.classes);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  auto t = good;
  t.objects[1].T_world_object.translation().x() = std::nan("");
  refused(t, "not finite");
  t = good;
  t.objects[2].id = t.objects[1].id;
  refused(t, "used twice");
  t = good;
  t.objects[0].slug.clear();
  refused(t, "no model");
  t = good;
  t.pipes[0].port_a = "z";
  refused(t, "port 'z'");
  t = good;
  t.pipes[1] = t.pipes[0];
  refused(t, "takes two twin pipes");
  t = good;
  t.pipes[0].b = 99;
  refused(t, "joins objects");
  recognition::TwinEnvironment env;
  env.tank_size_m.x() = 0;
  EXPECT_THROW((void)recognition::twinSceneYaml(good, f.classes, env), core::InputError);
}

}  // namespace
}  // namespace pipescan
