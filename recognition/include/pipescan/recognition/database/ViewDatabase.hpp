#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pipescan/core/Progress.hpp"
#include "pipescan/recognition/database/Descriptors.hpp"
#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// Makes partial views of the known objects: the simulator in pipescan (tools/ plugs it in),
/// any other renderer or a capture rig elsewhere. Recognition itself never renders.
class ViewRenderer {
 public:
  virtual ~ViewRenderer() = default;
  struct View {
    Points points;  ///< sensor frame, sensor at the origin
    Eigen::Isometry3d T_sensor_object = Eigen::Isometry3d::Identity();
  };
  /// The view of class `class_id` from `direction` (unit, object frame, from the object's
  /// centre toward the sensor) at `distance_m`; `stream` picks a noisy renderer's random stream.
  /// Must be safe to call from several threads at once.
  virtual View render(int class_id, const Eigen::Vector3d& direction, double distance_m,
                      std::uint64_t stream) const = 0;
  /// What renders (recorded in the database; part of its resume key).
  virtual std::string description() const = 0;
};

/// Unit vectors at the vertices of an icosahedron subdivided `level` times: 12, 42, 162, ...
std::vector<Eigen::Vector3d> tessellatedSphere(int level);

/// Where a pipe enters an object (the model catalog's port), in the object's frame.
struct ObjectPort {
  std::string name;                                      ///< "a", "b", "c"
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< the socket's end face, m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();       ///< unit, out of the object
};

struct ObjectClass {
  int id = 0;        ///< 1..6 for the paper's objects
  std::string name;  ///< "Ball-Valve", ...
  std::string slug;  ///< file-name stem, "ball-valve"
  /// The model's ports: pose estimation seeds its rotation from the pipes that enter them,
  /// and the rebuilt structure joins pipes to them. Empty in databases made before them.
  std::vector<ObjectPort> ports;
};

struct DatabaseConfig {
  std::vector<ObjectClass> classes;  ///< what the database holds, in id order
  int level = 1;                     ///< sphere subdivision: 42 views per object at level 1
  /// Sensor to object centre, m: one ring of views per distance (2.75: the middle of 2 to
  /// 3.5 m). A crop's descriptor changes with range (fewer points, more noise), and a mission
  /// sees its objects from 2 to 4 m: views at several distances match more of its crops.
  std::vector<double> distances_m = {2.75};
  /// Views rendered with pipe stubs at the ports and cut by the scan pipeline like a
  /// mission's crops (scan/ViewCrop.hpp); false: the object alone, as the paper's database.
  bool crop_views = false;
  PreprocessConfig preprocess;  ///< how stored descriptors were computed
  DescriptorConfig descriptors;
  /// The descriptors computed and stored for each view (a run that matches only CVFH and
  /// OUR-CVFH need not pay for the others); in kAllDescriptors' order.
  std::vector<DescriptorType> types = {kAllDescriptors.begin(), kAllDescriptors.end()};
  bool holds(DescriptorType type) const {
    return std::find(types.begin(), types.end(), type) != types.end();
  }
};

/// One partial view of one object, in the sensor frame.
struct DatabaseView {
  int class_id = 0;
  /// The view's number in its class: sphere viewpoint i at the k-th distance is
  /// k * (viewpoints per sphere) + i.
  int index = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< object frame, toward the sensor
  double distance_m = 0.0;
  Eigen::Isometry3d T_sensor_object = Eigen::Isometry3d::Identity();
  std::string cloud;       ///< PCD file, relative to the database folder
  std::size_t points = 0;  ///< points after preprocessing
  std::array<Descriptors, kAllDescriptors.size()> descriptors;  ///< by DescriptorType

  const Descriptors& of(DescriptorType type) const {
    return descriptors[static_cast<std::size_t>(type)];
  }
};

struct ViewDatabase {
  std::filesystem::path dir;
  DatabaseConfig config;
  std::string renderer;  ///< ViewRenderer::description() of what made the views
  std::vector<DatabaseView> views;

  const ObjectClass& objectClass(int class_id) const;
};

/// Renders every class from every viewpoint (in parallel), preprocesses and describes each view
/// with all four descriptors, and writes `dir`: `views/<slug>-NNN.pcd` and `.json` per view,
/// then `manifest.json`. A rerun with the same inputs reuses the views already written (a
/// killed build resumes); `dir` holding another database is refused (core::InputError).
ViewDatabase buildDatabase(const ViewRenderer& renderer, const DatabaseConfig& config,
                           const std::filesystem::path& dir,
                           core::Progress& progress = core::Progress::silent());

/// Reads a database folder; throws core::InputError naming the file for a missing or corrupt
/// manifest or view, a class without views, or descriptors of the wrong length.
ViewDatabase loadDatabase(const std::filesystem::path& dir);

/// The same database described with other settings, recomputed from its stored clouds; with
/// `noise_m` > 0 Gaussian noise is added to each view first (its own stream of `seed`), as the
/// paper's noise-matched synthetic experiments did.
ViewDatabase redescribe(const ViewDatabase& db, const PreprocessConfig& preprocess,
                        const DescriptorConfig& descriptors, double noise_m = 0.0,
                        std::uint64_t seed = 1);

/// Settings tuned at one voxel size carried to another: every radius and tolerance scales.
PreprocessConfig atResolution(PreprocessConfig config, double voxel_m);
DescriptorConfig atResolution(DescriptorConfig config, double from_voxel_m, double to_voxel_m);

/// Describes a preprocessed view with each of `types` (the others are left empty).
std::array<Descriptors, kAllDescriptors.size()> describeAll(
    const PreparedCloud& cloud, const DescriptorConfig& config,
    const std::vector<DescriptorType>& types, const std::string& source);

/// Throws core::InputError naming the database when it stores no `type` descriptors.
void requireDescriptor(const ViewDatabase& db, DescriptorType type);

}  // namespace pipescan::recognition
