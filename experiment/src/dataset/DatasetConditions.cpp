#include "DatasetConditions.hpp"

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Random.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The scanners a dataset is seen with: the paper's, every effect at once, each effect alone
// (sim/profiles/; the benchmark's realistic track is every effect in coastal water).
const std::vector<std::string>& shippedProfiles() {
  static const std::vector<std::string> profiles = {"",
                                                    "realistic",
                                                    "effects/1-signal-noise",
                                                    "effects/2-speckle",
                                                    "effects/3-line-width",
                                                    "effects/4-exposure",
                                                    "effects/5-glossy-pvc",
                                                    "effects/7-lens-distortion",
                                                    "effects/7b-smooth-normals"};
  return profiles;
}

fs::path profileFile(const std::string& name) {
  return name.empty() ? fs::path() : core::dataDir() / "sim" / "profiles" / (name + ".yaml");
}

// The structure generator's settings: from 5 to 14 objects, the bigger box for the larger
// structures, uneven class mixes and pipe lengths (the benchmark's variants span the same).
void drawScene(core::Rng& rng, sim::RandomSceneConfig& s) {
  s.objects = 5 + static_cast<int>(rng.below(10));
  if (s.objects >= 11) s.size_m = {1.8, 1.8, 1.4};
  for (double& w : s.class_weights) w = rng.uniform(0.5, 2.0);
  s.min_pipe_m = rng.uniform(0.1, 0.3);
  s.max_pipe_m = s.min_pipe_m + rng.uniform(0.15, 0.35);
}

// Waters from clear pool water (c 0.1 per metre) to beyond Petzold's coastal (c 0.398): half
// of them scatter (b from 30 to 60 % of c, coastal's is 55 %), half of those with marine snow.
void drawWater(core::Rng& rng, DatasetConditions& c) {
  c.own_water = rng.uniform() < 0.25;
  c.water.attenuation_per_m = rng.uniform(0.1, 0.45);
  if (rng.uniform() < 0.5)
    c.water.scattering_per_m = c.water.attenuation_per_m * rng.uniform(0.3, 0.6);
  if (rng.uniform() < 0.5) c.water.particles_per_m3 = 1000.0 * rng.uniform(0.5, 3.0);
}

}  // namespace

DatasetConditions drawConditions(const CropDatasetConfig& config, std::uint64_t structure_seed) {
  DatasetConditions c;
  c.structure_seed = structure_seed;
  c.stations = config.scans;
  c.mission_seed = core::fnv1a(core::str("dataset ", config.seed, " structure ", structure_seed));
  if (!config.randomise) return c;
  core::Rng rng(config.seed, structure_seed);
  drawScene(rng, c.scene);
  const auto& profiles = shippedProfiles();
  const double u = rng.uniform();  // a third each: the paper's scanner, all effects, one effect
  c.profile = u < 1.0 / 3   ? profiles[0]
              : u < 2.0 / 3 ? profiles[1]
                            : profiles[2 + rng.below(profiles.size() - 2)];
  c.noise_scale = rng.uniform(0.7, 1.6);
  drawWater(rng, c);
  // Ranges of 2.2 to 3.6 m (the paper's 2 to 4 m) and the tilts a pilot would use.
  c.radius_x_m = rng.uniform(2.2, 3.6);
  c.radius_y_m = c.radius_x_m * rng.uniform(0.8, 1.0);
  c.height_min_m = rng.uniform(1.5, 2.1);
  c.height_max_m = c.height_min_m + rng.uniform(0.0, 0.5);
  c.tilt_deg = rng.uniform(15, 35);
  c.start_angle_deg = rng.uniform(-180, 180);
  return c;
}

sim::Scene conditionsScene(const DatasetConditions& c, const fs::path& models,
                           const fs::path& here) {
  core::writeFileAtomic(here / "scene.yaml",
                        sim::randomSceneYaml(c.structure_seed, c.scene, models));
  sim::Scene scene = sim::loadScene(here / "scene.yaml", models);
  if (!c.own_water) scene.water = c.water;
  return scene;
}

sim::MissionSpec conditionsOrbit(const DatasetConditions& c, const fs::path& here) {
  const std::string yaml = core::str(
      "name: dataset-orbit\n",
      "mount: {position: [0.6, 0.0, -0.3], tilt_down_deg: ", core::fixed(c.tilt_deg, 3), "}\n",
      "trajectory:\n  orbit: {center: [0, 0], radius: [", core::fixed(c.radius_x_m, 3), ", ",
      core::fixed(c.radius_y_m, 3), "], height: [", core::fixed(c.height_min_m, 3), ", ",
      core::fixed(c.height_max_m, 3), "], stations: ", c.stations,
      ", laps: 1, start_angle_deg: ", core::fixed(c.start_angle_deg, 3),
      ", hold_s: 2.5, transit_s: 2.0}\n");
  core::writeFileAtomic(here / "orbit.yaml", yaml);
  return sim::parseMission(yaml, here / "orbit.yaml");
}

sim::MissionConfig conditionsMissionConfig(const DatasetConditions& c,
                                           const CropDatasetConfig& config) {
  sim::MissionConfig m;
  m.seed = c.mission_seed;
  m.models_dir = config.models;
  m.noise_scale = c.noise_scale;
  m.max_scans = c.stations;
  m.profile_file = profileFile(c.profile).string();
  return m;
}

sim::ScannerProfile conditionsProfile(const DatasetConditions& c) {
  return sim::loadProfileOrBuiltin(profileFile(c.profile));
}

json conditionsJson(const DatasetConditions& c) {
  json water = c.own_water ? json("the scene's own")
                           : json{{"attenuation_per_m", c.water.attenuation_per_m},
                                  {"scattering_per_m", c.water.scattering_per_m},
                                  {"particles_per_litre", c.water.particles_per_m3 / 1000.0}};
  return {{"structure_seed", c.structure_seed},
          {"objects", c.scene.objects},
          {"profile", c.profile.empty() ? "paper-scanner (built in)" : c.profile},
          {"noise_scale", c.noise_scale},
          {"water", water},
          {"orbit",
           {{"radius_m", {c.radius_x_m, c.radius_y_m}},
            {"height_m", {c.height_min_m, c.height_max_m}},
            {"tilt_down_deg", c.tilt_deg},
            {"start_angle_deg", c.start_angle_deg},
            {"stations", c.stations}}}};
}

std::string modelsFingerprint(const fs::path& models) {
  return core::readFile(models / "catalog.json");
}

}  // namespace pipescan::experiment
