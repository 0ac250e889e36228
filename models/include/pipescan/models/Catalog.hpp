#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/models/Model.hpp"

namespace pipescan::models {

/// One model of a catalog.json (model frame: metres, Z up).
struct CatalogEntry {
  int class_id = 0;
  std::string slug;
  std::string name;
  std::string file;                                           ///< relative to the catalog's folder
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           ///< bounding box size, model frame
  Eigen::Vector3d bounds_center_m = Eigen::Vector3d::Zero();  ///< ... and its centre
  std::size_t triangles = 0;
  std::vector<Port> ports;
};

/// Builds the six objects and writes `dir/<slug>.glb` and `dir/catalog.json`; returns them.
std::vector<Model> generateBuiltinCatalog(const std::filesystem::path& dir);

/// Writes `dir/catalog.json` describing `models` (their files are `<slug>.glb`).
void writeCatalog(const std::vector<Model>& models, const std::filesystem::path& dir);

/// Reads `dir/catalog.json`; throws core::InputError naming the file on any problem.
std::vector<CatalogEntry> readCatalog(const std::filesystem::path& dir);

/// Loads the catalog's model `slug` through the assimp loader (loadModel).
Model loadCatalogModel(const std::filesystem::path& dir, const std::string& slug);

}  // namespace pipescan::models
