#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/models/Catalog.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"

namespace pipescan::sim {

/// How partial views of a lone object are made.
enum class ViewMode {
  kIdeal,    ///< noiseless, no refraction (air-like water, no attenuation): like CAD renders
  kScanner,  ///< the full scanner model: ports, water, noise, the exact reconstruction
};
const char* viewModeName(ViewMode mode);
/// The mode named "ideal" or "scanner", nullopt otherwise.
std::optional<ViewMode> parseViewMode(const std::string& name);

/// A view of one object in the scanner frame (the sensor at the origin, z its optical axis).
struct ObjectView {
  core::LabelledCloud cloud;  ///< the object's points (and its pipe stubs' when it has them)
  Eigen::Isometry3d T_sensor_object = Eigen::Isometry3d::Identity();
};

/// Scans each catalog model alone, far from any other surface, with the scanner aimed at the
/// model's centre: the views of a recognition database (§2.1) and its test views.
/// Thread-safe: views may be rendered from several threads at once.
class ObjectViewRenderer {
 public:
  /// `pipe_stub_m` > 0: a pipe of that length leaves each port (to a free end), as in a
  /// structure, and the views hold its points too (a database cut like a mission's crops).
  ObjectViewRenderer(const std::filesystem::path& models_dir, ViewMode mode,
                     const ScannerProfile& profile = {}, std::uint64_t seed = 1,
                     double pipe_stub_m = 0.0);
  ~ObjectViewRenderer();

  /// The view of `class_id` from `direction` (unit, object frame: from the object's centre
  /// toward the scanner) at `distance_m`; `stream` picks the scanner's noise streams.
  ObjectView render(int class_id, const Eigen::Vector3d& direction, double distance_m,
                    std::uint64_t stream) const;
  /// The same view with every line of the scan traced: the reference render() agrees with bit
  /// for bit (render() leaves out the lines whose fan passes nowhere near the object).
  ObjectView renderEveryLine(int class_id, const Eigen::Vector3d& direction, double distance_m,
                             std::uint64_t stream) const;

  const std::vector<models::CatalogEntry>& catalog() const;
  ViewMode mode() const;
  double pipeStub() const;  ///< 0: the object alone
  /// The profile the views are made with (ideal mode: ports of index 1, no thresholds).
  const ScannerProfile& profile() const;

 private:
  ObjectView renderLines(int class_id, const Eigen::Vector3d& direction, double distance_m,
                         std::uint64_t stream, bool every_line) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pipescan::sim
