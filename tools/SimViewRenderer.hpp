#pragma once
// The simulator as the recognition library's view renderer: the one place the two meet.
#include <nlohmann/json.hpp>
#include <string>

#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/sim/ObjectViews.hpp"

namespace pipescan::tools {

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
  for (const auto& e : sim.catalog()) out.push_back({e.class_id, e.name, e.slug});
  return out;
}

}  // namespace pipescan::tools
