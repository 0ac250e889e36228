#pragma once
// The simulator as the recognition library's view renderer: the one place the two meet.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan::experiment {

class SimViewRenderer final : public recognition::ViewRenderer {
 public:
  explicit SimViewRenderer(const sim::ObjectViewRenderer& sim) : sim_(sim) {}

  View render(int class_id, const Eigen::Vector3d& direction, double distance_m,
              std::uint64_t stream) const override {
    const sim::ObjectView v = sim_.render(class_id, direction, distance_m, stream);
    return {recognition::cloudPoints(v.cloud), v.T_sensor_object};
  }

  std::string description() const override {
    return nlohmann::json{{"renderer", "pipescan scanner simulator"},
                          {"mode", sim::viewModeName(sim_.mode())},
                          {"pipe_stub_m", sim_.pipeStub()},
                          {"profile", sim::profileJson(sim_.profile())}}
        .dump();
  }

 private:
  const sim::ObjectViewRenderer& sim_;
};

/// "ideal" or "scanner" (the options have checked it).
inline sim::ViewMode viewMode(const std::string& name) {
  return name == "scanner" ? sim::ViewMode::kScanner : sim::ViewMode::kIdeal;
}

/// The catalog's classes as the database lists them.
inline std::vector<recognition::ObjectClass> catalogClasses(const sim::ObjectViewRenderer& sim) {
  std::vector<recognition::ObjectClass> out;
  for (const auto& e : sim.catalog()) {
    recognition::ObjectClass c{e.class_id, e.name, e.slug, {}};
    for (const auto& p : e.ports) c.ports.push_back({p.name, p.position_m, p.axis});
    out.push_back(c);
  }
  return out;
}

// Pipe stubs of crop views: longer than the crop radius (20 cm), so the crop meets no free end.
constexpr double kCropStubM = 0.4;

/// What `pipescan views` builds: its options, the database's settings from them.
struct ViewDatabaseOptions {
  std::filesystem::path models;
  std::string mode = "ideal";
  int level = 1;
  std::vector<double> distances_m = {2.75};  ///< one ring of views per distance, m
  double resolution_m = 0.007;
  bool crops = false;
  std::uint64_t seed = 1;
  /// The descriptors stored per view (default: all four; a closed loop stores those it
  /// matches).
  std::vector<recognition::DescriptorType> types = {recognition::kAllDescriptors.begin(),
                                                    recognition::kAllDescriptors.end()};
};

/// Throws core::InputError naming the setting when one is out of range: mode ideal or scanner,
/// level 0 to 3, 1 to 8 distances from 0.5 to 10 m, resolution 1 to 50 mm.
void validateViewDatabaseOptions(const ViewDatabaseOptions& options);

/// Builds (or resumes) the view database of `options` in `out` with the scanner simulator,
/// after validateViewDatabaseOptions.
inline recognition::ViewDatabase buildViewDatabase(const ViewDatabaseOptions& o,
                                                   const sim::ScannerProfile& profile,
                                                   const std::filesystem::path& out,
                                                   core::Progress& progress) {
  validateViewDatabaseOptions(o);
  const sim::ObjectViewRenderer sim(o.models, viewMode(o.mode), profile, o.seed,
                                    o.crops ? kCropStubM : 0.0);
  const SimViewRenderer renderer(sim);
  recognition::DatabaseConfig config;
  config.classes = catalogClasses(sim);
  config.level = o.level;
  config.distances_m = o.distances_m;
  config.crop_views = o.crops;
  config.preprocess = recognition::atResolution(config.preprocess, o.resolution_m);
  config.descriptors = recognition::atResolution(config.descriptors, 0.007, o.resolution_m);
  config.types = o.types;
  return recognition::buildDatabase(renderer, config, out, progress);
}

}  // namespace pipescan::experiment
