#pragma once

// Scenes, poses and scans shared by the scanner's tests (ScannerTest, SensorEffectsTest).

#include <cstring>
#include <string>

#include "../TestUtil.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"

namespace pipescan::test {

inline sim::Scene parse(const std::string& text) {
  sim::ModelLibrary library(sourceDir() / "models");
  return sim::parseScene(text, "case.yaml", library);
}

// An open floor (no walls), with one object far out of every view used.
inline const char* kFloorOnly =
    "tank: {size: [16, 8, 5], walls: false}\n"
    "objects:\n  - {id: far, model: elbow, position: [7.5, 3.5, 0.5]}\n";

// The paper's device with every noise source off: an effect is then all there is.
inline sim::ScannerProfile quiet() {
  sim::ScannerProfile p;
  p.peak_sigma_px = 0;
  p.mirror_jitter_rad = 0;
  return p;
}

class Fixed final : public sim::PoseSource {
 public:
  explicit Fixed(const Eigen::Isometry3d& T) : T_(T) {}
  Eigen::Isometry3d T_world_body(double) const override { return T_; }

 private:
  Eigen::Isometry3d T_;
};

inline sim::Scan scanFrom(const sim::Scene& scene, const sim::ScannerProfile& profile,
                          const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double noise,
                          sim::ReconstructionModel model = sim::ReconstructionModel::kExact,
                          std::uint64_t seed = 1) {
  const sim::RayScene rays(scene);
  const sim::Scanner scanner(profile, scene.water, model);
  sim::ScanConfig config;
  config.noise_scale = noise;
  config.reconstruction = model;
  config.seed = seed;
  return scanner.scan(rays, Fixed(sim::lookAtScanner(eye, target)), Eigen::Isometry3d::Identity(),
                      0.0, config);
}

// Whether the default view of `structure` (3 m from its centre, as `pipescan scan` takes it),
// noisy, gives the same bytes with one thread and with two.
inline bool sameBytesWithAnyThreads(const sim::Scene& structure,
                                    const sim::ScannerProfile& profile) {
  const Eigen::Vector3d target = structure.structureBounds().center();
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.8, -2.75, 1.0);
  sim::Scan one, two;
  {
    core::ThreadLimit limit(1);
    one = scanFrom(structure, profile, eye, target, 1.0, sim::ReconstructionModel::kExact, 5);
  }
  {
    core::ThreadLimit limit(2);
    two = scanFrom(structure, profile, eye, target, 1.0, sim::ReconstructionModel::kExact, 5);
  }
  return one.points.size() == two.points.size() && !one.points.empty() &&
         std::memcmp(one.points.data(), two.points.data(),
                     one.points.size() * sizeof(core::LabelledPoint)) == 0;
}

inline Eigen::Vector3d xyz(const core::LabelledPoint& p) {
  return {p.x, p.y, p.z};
}
inline Eigen::Vector3d g(const core::LabelledPoint& p) {
  return {p.gx, p.gy, p.gz};
}

}  // namespace pipescan::test
