#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/Connectivity.hpp"
#include "pipescan/models/Catalog.hpp"
#include "pipescan/models/Model.hpp"

namespace pipescan::sim {

/// The tank: floor at z = 0, walls at x = +-size.x/2 and y = +-size.y/2, water up to size.z.
struct Tank {
  Eigen::Vector3d size_m{16.0, 8.0, 5.0};  ///< length, width, water depth
  bool walls = true;                       ///< false: floor only (open water over a seabed)
};

/// The water between the scanner and the structure. Scattering (sensor effect 6,
/// sim/README.md "Sensor effects") is off at the defaults: the beam attenuation alone dims the
/// returns.
struct Water {
  double refractive_index = 1.333;  ///< fresh water at 532 nm
  double attenuation_per_m = 0.2;   ///< beam attenuation c (pool water: 0.1 to 0.5 per metre)
  double scattering_per_m = 0.0;    ///< b, the part of c that scatters (b <= c): the laser's path
                                    ///< glows and the stripe gains a halo; 0: no scattering
  double scattering_asymmetry = 0.924;  ///< Henyey-Greenstein g of the phase function (0.924:
                                        ///< the fit to Petzold's measured ocean waters)
  double forward_scatter_rad = 0.087;   ///< rms angle of one small-angle scattering (the halo)
  double particles_per_m3 = 0.0;  ///< marine snow: particles that cross the sheet and give false
                                  ///< peaks; 0: none
  double particle_diameter_m = 0.5e-3;  ///< their size

  bool scatters() const { return scattering_per_m > 0.0 || particles_per_m3 > 0.0; }
};

/// An object of the structure, placed in the world.
struct SceneObject {
  std::string id;                              ///< the scene file's name for it
  int instance = 0;                            ///< unique instance id, 1-based
  std::shared_ptr<const models::Model> model;  ///< shared by every instance of one model
  std::string source;                          ///< catalog slug or mesh file
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  int line = 0;  ///< line in the scene file

  /// A port of the model in world coordinates.
  Eigen::Vector3d portPosition(std::size_t port) const;
  Eigen::Vector3d portAxis(std::size_t port) const;
};

/// A port of an object: indices into Scene::objects and that model's ports.
struct PortRef {
  int object = -1;
  int port = -1;
  bool valid() const { return object >= 0 && port >= 0; }
};

/// A straight pipe from `start` to `end` (world), joining two ports or one port to a free end.
struct ScenePipe {
  std::string name;
  int instance = 0;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_m = Eigen::Vector3d::Zero();
  double diameter_m = models::kPipeDiameterM;
  PortRef from;  ///< port at start
  PortRef to;    ///< port at end; invalid for a free end
  int line = 0;

  double length() const { return (end_m - start_m).norm(); }
};

/// A vertical leg standing on the floor, holding the structure up.
struct SceneSupport {
  std::string name;
  int instance = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  ///< x, y on the floor
  double height_m = 0.0;
  double diameter_m = 0.05;
  int line = 0;
};

/// A validated scene: every port joined at most once, nothing overlapping, all in the tank.
struct Scene {
  std::string name;
  std::filesystem::path file;
  Tank tank;
  Water water;
  std::vector<SceneObject> objects;
  std::vector<ScenePipe> pipes;
  std::vector<SceneSupport> supports;

  /// Axis-aligned bounds of the structure (objects, pipes, supports), world frame.
  Eigen::AlignedBox3d structureBounds() const;
};

/// Models a scene names, loaded once (through models::loadModel) and shared between scenes.
class ModelLibrary {
 public:
  explicit ModelLibrary(std::filesystem::path models_dir);
  /// The catalog model `slug`; throws core::InputError listing the catalog when unknown.
  std::shared_ptr<const models::Model> catalogModel(const std::string& slug);
  /// A user mesh with its optional sidecar.
  std::shared_ptr<const models::Model> fileModel(
      const std::filesystem::path& mesh, const std::optional<std::filesystem::path>& sidecar);

 private:
  std::filesystem::path dir_;
  std::vector<models::CatalogEntry> catalog_;
  bool catalog_read_ = false;
  std::map<std::string, std::shared_ptr<const models::Model>> cache_;
};

/// Loads a scene YAML (format: scenes/README.md); models named by slug come from
/// `models_dir`/catalog.json, mesh files are relative to the scene file. Throws
/// core::InputError with file, line and reason for anything invalid.
Scene loadScene(const std::filesystem::path& file, const std::filesystem::path& models_dir);
/// Loads a file holding only `water:` with the scene format's keys (a scene's water replaced,
/// say a structure scored in coastal water); throws InputError naming the file and key.
Water loadWater(const std::filesystem::path& file);

/// Parses scene text (for generators and tests); `file` only names it in errors.
Scene parseScene(const std::string& yaml_text, const std::filesystem::path& file,
                 ModelLibrary& library);

/// The connectivity groups of the paper's Table 4 / Algorithm 5 (shared with recognition).
using core::Connectivity;
using core::connectivityName;

/// Ground truth of one object: what Algorithm 5 should find.
struct ObjectTruth {
  int instance = 0;
  int class_id = 0;
  std::string id;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  int connected_pipes = 0;
  std::vector<int> pipe_instances;  ///< instance ids of the connected pipes
  bool collinear = false;           ///< the connected pipes (two or more) include a collinear pair
  Connectivity group = Connectivity::kOneOrNone;
};

std::vector<ObjectTruth> objectTruth(const Scene& scene);

}  // namespace pipescan::sim
