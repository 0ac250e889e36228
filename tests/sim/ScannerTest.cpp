#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <vector>

#include "../TestUtil.hpp"
#include "ScanTestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"
#include "pipescan/sim/scanner/Refraction.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"

namespace pipescan::test {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Refraction, VectorSnellMatchesScalarLawAndReflectsTotally) {
  core::Rng rng(17);
  const Eigen::Vector3d n(0, 0, 1);  // facing the incoming side: rays travel toward -z
  for (int i = 0; i < 1000; ++i) {
    const double theta = rng.uniform(0.0, 0.999 * M_PI / 2), phi = rng.uniform(0, 2 * M_PI);
    const Eigen::Vector3d d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            -std::cos(theta));
    for (double eta : {1.0 / 1.49, 1.49 / 1.333, 1.333, 1.49}) {
      const auto t = sim::refract(d, n, eta);
      const double sin_t = eta * std::sin(theta);
      if (sin_t > 1.0) {
        EXPECT_FALSE(t.has_value()) << "no total internal reflection at eta sin = " << sin_t;
        continue;
      }
      ASSERT_TRUE(t.has_value());
      EXPECT_NEAR(t->norm(), 1.0, 1e-12);
      EXPECT_NEAR(std::sqrt(t->x() * t->x() + t->y() * t->y()), sin_t, 1e-12);        // Snell
      EXPECT_LT(t->z(), 0.0);                                                         // goes on
      EXPECT_NEAR(d.cross(n).normalized().dot(t->cross(n).normalized()), 1.0, 1e-9);  // coplanar
    }
  }
}

TEST(Refraction, ProjectionAndBackProjectionRoundTripBelowNanometre) {
  const sim::FlatPort port;
  core::Rng rng(3);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d X(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(0.5, 4.0));
    const auto path = sim::pathToCenter(port, Eigen::Vector3d::Zero(), X);
    ASSERT_TRUE(path.has_value());
    const auto ray = sim::throughPort(port, Eigen::Vector3d::Zero(), path->air_direction);
    ASSERT_TRUE(ray.has_value());
    EXPECT_LT((ray->origin - path->outer_point).norm(), 1e-12);
    const Eigen::Vector3d v = X - ray->origin;
    worst = std::max(worst, (v - v.dot(ray->direction) * ray->direction).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

// The scanner solves many rays and points together (lockstep loops): the results must be
// those of one at a time.
TEST(Refraction, RaysAndPointsSolvedTogetherEqualOneAtATime) {
  const sim::FlatPort port;
  const sim::PortOptics optics(port);
  core::Rng rng(5);
  std::vector<Eigen::Vector3d> points, directions;
  for (int i = 0; i < 1000; ++i) {
    // Some behind the port or in the glass, where there is no path.
    points.emplace_back(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-0.2, 4.0));
    directions.push_back(
        Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.2, 1)).normalized());
  }
  std::vector<std::optional<sim::PortPath>> paths(points.size());
  optics.pathsToCenter(Eigen::Vector3d::Zero(), points.data(), points.size(), paths.data());
  std::vector<sim::WaterRay> rays(directions.size());
  optics.traceMany(Eigen::Vector3d::Zero(), directions.data(), directions.size(), rays.data());
  int none = 0, reflected = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto alone = sim::pathToCenter(port, Eigen::Vector3d::Zero(), points[i]);
    ASSERT_EQ(alone.has_value(), paths[i].has_value()) << i;
    none += !alone;
    if (alone) {
      EXPECT_LT((alone->air_direction - paths[i]->air_direction).norm(), 1e-12) << i;
      EXPECT_LT((alone->outer_point - paths[i]->outer_point).norm(), 1e-12) << i;
    }
    const auto ray = sim::throughPort(port, Eigen::Vector3d::Zero(), directions[i]);
    ASSERT_EQ(ray.has_value(), !rays[i].direction.isZero(0.0)) << i;
    reflected += !ray;
    if (ray) {
      EXPECT_EQ(ray->origin, rays[i].origin) << i;
      EXPECT_EQ(ray->direction, rays[i].direction) << i;
    }
  }
  EXPECT_GT(none, 10);       // both kinds of point were tried
  EXPECT_GT(reflected, 10);  // and rays away from the port or totally reflected
}

// Noiseless: a point on a laser sheet, projected into the camera and reconstructed from its
// pixel, comes back, whatever the search starts from.
TEST(Scanner, ExactReconstructionInvertsTheProjectionFromAnyStart) {
  const sim::ScannerProfile profile;
  const sim::ScannerGeometry geometry(profile);
  const auto exact = sim::makeReconstructor(sim::ReconstructionModel::kExact, profile);
  core::Rng rng(11);
  int checked = 0;
  for (const int line : {0, 57, 199, 200, 311, 399}) {
    std::vector<Eigen::Vector3d> truth;
    std::vector<Eigen::Vector2d> pixels;
    std::vector<double> near_guesses, far_guesses;
    for (int i = 0; i < 100; ++i) {
      const double alpha = rng.uniform(-0.95, 0.95) * profile.fan_half_angle_rad;
      const auto ray = geometry.laserRay(profile.mirrorAngle(line), alpha);
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d X = ray->origin + rng.uniform(2.0, 3.5) * ray->direction;
      const auto projection = geometry.project(X);
      if (!projection) continue;
      truth.push_back(X);
      pixels.push_back(projection->pixel);
      near_guesses.push_back(std::tan(alpha) + rng.normal(0.0, 1e-5));
      far_guesses.push_back(std::tan(alpha) + rng.normal(0.0, 0.05));
    }
    const std::size_t n = pixels.size();
    ASSERT_GT(n, 20u);  // at the sweep's ends part of the stripe leaves the image
    for (const std::vector<double>* guesses :
         {&near_guesses, &far_guesses, static_cast<std::vector<double>*>(nullptr)}) {
      std::vector<std::optional<Eigen::Vector3d>> out(n);
      exact->reconstructMany(pixels.data(), guesses ? guesses->data() : nullptr, n, line,
                             out.data());
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_TRUE(out[i].has_value()) << "line " << line << " point " << i;
        // 1e-9 m between the rays at a triangulation angle of about 0.1 rad.
        EXPECT_LT((*out[i] - truth[i]).norm(), 1e-7) << "line " << line << " point " << i;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Scanner, NoiselessExactPointsLieOnTheTrueSurface) {
  const auto scene =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  const auto box = scene.structureBounds();
  const Eigen::Vector3d target = box.center();
  const auto scan = scanFrom(scene, {}, target + Eigen::Vector3d(0.8, -2.75, 1.0), target, 0.0);
  ASSERT_GT(scan.points.size(), 50000u);
  double worst = 0;
  std::set<unsigned> labels;
  for (const auto& p : scan.points) {
    worst = std::max(worst, (xyz(p) - g(p)).norm());
    labels.insert(p.label);
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GE(labels.size(), 7u);  // objects of several classes, pipes, floor
}

// Depth error along the optical axis of points near the image centre, looking down at a floor.
struct PlaneErrors {
  double center_mean = 0, edge_mean = 0, center_std = 0;
};

PlaneErrors floorErrors(double height, double noise, sim::ReconstructionModel model,
                        const sim::ScannerProfile& profile = {}) {
  const auto scene = parse(kFloorOnly);
  const auto scan = scanFrom(scene, profile, {0, 0, height}, {0, 0, 0}, noise, model);
  double sc = 0, sc2 = 0, se = 0;
  int nc = 0, ne = 0;
  PlaneErrors e;
  for (const auto& p : scan.points) {
    if (p.label != core::kLabelFloor) continue;
    const double off_axis = std::hypot(p.gx / p.gz, p.gy / p.gz);  // tangent of the view angle
    const double dz = p.z - p.gz;
    if (off_axis < 0.03) {
      sc += dz;
      sc2 += dz * dz;
      ++nc;
    } else if (off_axis > 0.22) {
      se += dz;
      ++ne;
    }
  }
  e.center_mean = sc / nc;
  e.center_std = std::sqrt(sc2 / nc - e.center_mean * e.center_mean);
  e.edge_mean = se / ne;
  return e;
}

TEST(Scanner, PinholeErrorIsSmallAtTheCentreAndGrowsTowardTheEdges) {
  const auto e = floorErrors(3.0, 0.0, sim::ReconstructionModel::kPinhole);
  std::printf("pinhole depth error on a floor at 3 m: centre %.2f mm, edge %.2f mm\n",
              e.center_mean * 1e3, e.edge_mean * 1e3);
  // The underwater fit absorbs most refraction near the axis (0.3 % of the range at most) ...
  EXPECT_LT(std::abs(e.center_mean), 0.01);
  // ... and leaves a systematic deformation that grows toward the edges: the floor bends.
  EXPECT_GT(std::abs(e.edge_mean), 3.0 * std::abs(e.center_mean));
  EXPECT_GT(std::abs(e.edge_mean), 0.02);
  // The exact model has no such error.
  const auto exact = floorErrors(3.0, 0.0, sim::ReconstructionModel::kExact);
  EXPECT_LT(std::abs(exact.edge_mean), 1e-5);
}

TEST(Scanner, DepthNoiseFollowsTriangulationLaw) {
  sim::ScannerProfile profile;
  profile.mirror_jitter_rad = 0;  // peak noise only
  const double b = profile.mirror_m.norm();
  // In water the focal length is scaled by the water's index (paraxial flat-port camera).
  const double f = profile.fx_px * 1.333;
  for (double z : {2.0, 3.0, 3.5}) {
    const auto e = floorErrors(z, 1.0, sim::ReconstructionModel::kExact, profile);
    const double expected = z * z * profile.peak_sigma_px / (f * b);
    EXPECT_NEAR(e.center_std, expected, 0.2 * expected) << "at " << z << " m";
    std::printf("depth noise at %.1f m: measured %.2f mm, z^2 sigma / (f b) = %.2f mm\n", z,
                e.center_std * 1e3, expected * 1e3);
  }
}

TEST(Scanner, PoleCastsATriangulationShadow) {
  const auto scene = parse(std::string(kFloorOnly) +
                           "supports:\n  - {position: [0, 0], height: 2.0, diameter: 0.1}\n");
  const Eigen::Vector3d eye(0.5, 0, 3.0);
  const auto scan = scanFrom(scene, {}, eye, {0, 0, 0}, 0.0);
  int floor_points = 0, in_shadow = 0, lit_behind = 0;
  for (const auto& p : scan.points) {
    if (p.label != core::kLabelFloor) continue;
    ++floor_points;
    // The floor point seen through the pole's silhouette from the camera would be hidden.
    const Eigen::Vector3d world = sim::lookAtScanner(eye, {0, 0, 0}) * g(p);
    const Eigen::Vector3d d = eye - world;
    // Where the straight segment to the camera passes the pole's height range, its distance
    // to the pole axis (x = y = 0).
    for (double s = 0.0; s <= 1.0; s += 0.01) {
      const Eigen::Vector3d q = world + s * d;
      if (q.z() > 2.0) break;
      if (std::hypot(q.x(), q.y()) < 0.05 - 0.01) {
        ++in_shadow;
        break;
      }
    }
    if (world.x() < -0.05 && std::abs(world.y()) < 0.3) ++lit_behind;
  }
  EXPECT_GT(floor_points, 10000);
  EXPECT_EQ(in_shadow, 0);
  EXPECT_GT(lit_behind, 100);  // the floor beyond the pole is scanned where it is visible
}

TEST(Scanner, YawDuringScanDistortsWithoutDeskewAndNotWithTruth) {
  // Facing the tank wall from 3 m, turning at 1 deg/s for the 2 s scan.
  const auto scene =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  const sim::RayScene rays(scene);
  const sim::Scanner scanner({}, scene.water, sim::ReconstructionModel::kExact);
  const Eigen::Vector3d eye(5.0, 2.0, 2.5), target(8.0, 2.0, 2.5);
  const sim::ConstantMotion motion(sim::lookAtScanner(eye, target), Eigen::Vector3d::Zero(),
                                   1.0 * kDeg);
  sim::ScanConfig config;
  config.noise_scale = 0.0;
  const auto none = scanner.scan(rays, motion, Eigen::Isometry3d::Identity(), 0.0, config);
  config.deskew = sim::Deskew::kTruth;
  const auto truth = scanner.scan(rays, motion, Eigen::Isometry3d::Identity(), 0.0, config);
  ASSERT_GT(none.points.size(), 10000u);
  double ratio_sum = 0, worst_truth = 0, max_none = 0;
  int n = 0;
  for (const auto& p : none.points) {
    if (p.t < 1.0) continue;
    // A rotation by w t about the vertical through the scanner moves a point by about
    // its horizontal distance from that axis times w t (scanner rows point down).
    const double horizontal = std::hypot(p.gx, p.gz);
    const double expected = horizontal * 1.0 * kDeg * p.t;
    ratio_sum += (xyz(p) - g(p)).norm() / expected;
    max_none = std::max(max_none, (xyz(p) - g(p)).norm());
    ++n;
  }
  for (const auto& p : truth.points) worst_truth = std::max(worst_truth, (xyz(p) - g(p)).norm());
  EXPECT_NEAR(ratio_sum / n, 1.0, 0.05);
  EXPECT_GT(max_none, 0.09);  // about 10 cm at 3 m after 2 s (docs/scanner-model.md §6)
  EXPECT_LT(worst_truth, 1e-4);
}

// Timing the stages reads clocks between them and must change nothing else; every stage
// takes some time, and a scan not asked for them reports none.
TEST(Scanner, TimingTheStagesChangesNoPoint) {
  const sim::Scene scene = parse(kFloorOnly);
  const sim::RayScene rays(scene);
  const sim::ScannerProfile profile;
  const sim::Scanner scanner(profile, scene.water, sim::ReconstructionModel::kExact);
  const Fixed pose(sim::lookAtScanner({2, 2, 3}, {2, 4, 0}));
  sim::ScanConfig config;
  const sim::Scan plain = scanner.scan(rays, pose, Eigen::Isometry3d::Identity(), 0.0, config);
  config.time_stages = true;
  const sim::Scan timed = scanner.scan(rays, pose, Eigen::Isometry3d::Identity(), 0.0, config);
  ASSERT_GT(plain.points.size(), 10000u);
  ASSERT_EQ(plain.points.size(), timed.points.size());
  EXPECT_EQ(std::memcmp(plain.points.data(), timed.points.data(),
                        plain.points.size() * sizeof(core::LabelledPoint)),
            0);
  EXPECT_EQ(plain.stages.total(), 0.0);
  for (int i = 0; i < sim::ScanStages::kCount; ++i)
    EXPECT_GT(timed.stages.ms[i], 0.0) << sim::ScanStages::kNames[i];
}

// A database view traces only the lines whose fan passes near the lone object: the cloud is
// the one of every line, bit for bit, for every model, with and without pipe stubs, ideal and
// with every effect of the realistic profile (second bounces and glints among them).
TEST(ObjectViews, LeavingOutTheLinesFarFromTheObjectChangesNoPoint) {
  const auto realistic =
      sim::loadProfileOrBuiltin(sourceDir() / "sim" / "profiles" / "realistic.yaml");
  const sim::ObjectViewRenderer ideal(sourceDir() / "models", sim::ViewMode::kIdeal);
  const sim::ObjectViewRenderer crops(sourceDir() / "models", sim::ViewMode::kScanner, realistic, 7,
                                      0.4);
  std::size_t points = 0;
  for (const sim::ObjectViewRenderer* r : {&ideal, &crops})
    for (const auto& model : r->catalog())
      for (const Eigen::Vector3d& direction :
           {Eigen::Vector3d(0, -1, 0.3), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, 1)}) {
        const double distance = 2.0 + 0.5 * (model.class_id % 3);
        const auto fast = r->render(model.class_id, direction, distance, 40 + model.class_id);
        const auto every =
            r->renderEveryLine(model.class_id, direction, distance, 40 + model.class_id);
        ASSERT_EQ(fast.cloud.size(), every.cloud.size()) << model.slug;
        ASSERT_GT(fast.cloud.size(), 500u) << model.slug;
        EXPECT_EQ(std::memcmp(fast.cloud.data(), every.cloud.data(),
                              fast.cloud.size() * sizeof(core::LabelledPoint)),
                  0)
            << model.slug;
        EXPECT_TRUE(fast.T_sensor_object.isApprox(every.T_sensor_object, 0.0));
        points += fast.cloud.size();
      }
  EXPECT_GT(points, 36u * 500u);
}

TEST(ScanCli, SameSeedSameBytesWithOneAndTwoThreads) {
  TempDir dir;
  const std::string scene = (sourceDir() / "scenes" / "test-structure.yaml").string();
  const auto a = dir.path() / "a.pcd", b = dir.path() / "b.pcd";
  ASSERT_EQ(runPipescan("scan " + scene + " --seed 5 --threads 1 --out " + a.string()).exit_code,
            0);
  ASSERT_EQ(runPipescan("scan " + scene + " --seed 5 --threads 2 --out " + b.string()).exit_code,
            0);
  const std::string pcd = readText(a);
  EXPECT_EQ(pcd, readText(b));
  EXPECT_NE(pcd.find("FIELDS x y z intensity label instance line t gx gy gz"), std::string::npos);
  EXPECT_NE(pcd.find("DATA binary"), std::string::npos);
  const auto c = dir.path() / "c.pcd";
  ASSERT_EQ(runPipescan("scan " + scene + " --seed 6 --out " + c.string()).exit_code, 0);
  EXPECT_NE(pcd, readText(c));
  const auto cloud = core::readPcd(a);
  EXPECT_GT(cloud.size(), 50000u);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "a.json"));
}

TEST(ScannerProfile, DocumentedProfileFileEqualsTheDefaults) {
  const auto file = sim::loadProfile(sourceDir() / "sim" / "profiles" / "paper-scanner.yaml");
  const auto a = sim::profileJson(file), b = sim::profileJson(sim::ScannerProfile{});
  // Degrees in the file: compare numbers to 1e-6 relative.
  std::function<void(const nlohmann::json&, const nlohmann::json&, const std::string&)> same =
      [&](const nlohmann::json& x, const nlohmann::json& y, const std::string& where) {
        ASSERT_EQ(x.type(), y.type()) << where;
        if (x.is_object()) {
          for (const auto& [k, v] : x.items()) same(v, y.at(k), where + "." + k);
        } else if (x.is_array()) {
          for (std::size_t i = 0; i < x.size(); ++i) same(x[i], y[i], where + "[]");
        } else if (x.is_number()) {
          EXPECT_NEAR(x.get<double>(), y.get<double>(),
                      1e-6 * std::max(1.0, std::abs(y.get<double>())))
              << where;
        }
      };
  same(a, b, "profile");
  // The paper's figures: 400 lines in 2 s, about 4.5 mm between lines at 3 m in water.
  const sim::ScannerGeometry g(file);
  const auto l0 = g.laserRay(file.mirrorAngle(199), 0.0),
             l1 = g.laserRay(file.mirrorAngle(200), 0.0);
  const double t0 = (3.0 - l0->origin.z()) / l0->direction.z(),
               t1 = (3.0 - l1->origin.z()) / l1->direction.z();
  const double spacing =
      ((l0->origin + t0 * l0->direction) - (l1->origin + t1 * l1->direction)).norm();
  EXPECT_NEAR(spacing, 0.0045, 0.0005);
  EXPECT_DOUBLE_EQ(file.lines * file.linePeriod(), 2.0);
}

TEST(ScanCli, ShippedProfilesAreFoundByName) {
  TempDir dir;
  const std::string scene = (sourceDir() / "scenes" / "test-structure.yaml").string();
  const auto out = dir.path() / "r.pcd";
  const auto r = runPipescan("scan " + scene + " --profile realistic -q --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sidecar = nlohmann::json::parse(core::readFile(dir.path() / "r.json"));
  EXPECT_EQ(sidecar.at("profile").at("sensor").at("noise_floor").get<double>(), 0.0002);
  const auto missing = runPipescan("scan " + scene + " --profile nosuch --out " + out.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nosuch"), std::string::npos) << missing.err;
}

TEST(ScanCli, BadProfilesAreRejectedWithTheReason) {
  TempDir dir;
  const std::string scene = (sourceDir() / "scenes" / "test-structure.yaml").string();
  const std::pair<const char*, const char*> cases[] = {
      {"camera_port: {thickness_m: -0.01}\n", "thickness_m must be positive"},
      {"laser_port: {n_glass: 0.9}\n", "refractive indices must be at least 1"},
      {"timing: {lines: 0}\n", "lines must be a whole number"},
      {"laser: {zero_angle_deg: 120}\n", "laser points away"},
      {"camera: {fx: 100}\n", "unknown key 'fx'"},
      {"sensor: {speckle_contrast: -1}\n", "sensor.speckle_contrast must be at least 0"},
      {"sensor: {speckle_contrast: 2}\n", "speckle_contrast must be in [0, 1]"},
      {"sensor: {mixed_returns: maybe}\n", "mixed_returns must be true or false"},
      {"sensor: {saturation: 0.001}\n", "saturation must be 0 (never) or above"},
      {"sensor: {smooth_normals_deg: 120}\n",
       "smooth_normals_deg must be 0 (the facets' normals) to 90"},
      {"sensor: {glow: 1}\n", "unknown key 'glow' in sensor"},
      {"camera: {distortion: [-3, 0, 0, 0]}\n", "does not map the image one to one"},
      {"camera: {distortion: [0, 0]}\n", "camera.distortion must be a list of 4 numbers"},
  };
  for (const auto& [text, reason] : cases) {
    const auto profile = dir.path() / "bad.yaml";
    std::ofstream(profile) << text;
    const auto out = dir.path() / "x.pcd";
    const auto r =
        runPipescan("scan " + scene + " --profile " + profile.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << text;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace pipescan::test
