#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipescan/models/Mesh.hpp"

namespace pipescan::models {

// glTF is Y up by its specification; pipescan is Z up. Files hold glTF's axes (so Blender and
// every viewer show objects upright), memory holds ours: (x, y, z)_pipescan = (x, -z, y)_glTF.
Eigen::Vector3d zUpFromGltf(const Eigen::Vector3d& v);
Eigen::Vector3d gltfFromZUp(const Eigen::Vector3d& v);

/// One mesh node of a binary glTF file.
struct GltfNode {
  std::string name;
  const TriangleMesh* mesh = nullptr;              ///< Z-up metres; converted to glTF axes on write
  std::array<double, 4> rgba{0.8, 0.8, 0.8, 1.0};  ///< base colour (linear), alpha
  nlohmann::json extras;                           ///< written as the node's `extras`
};

/// Writes a .glb (tinygltf) atomically. The output depends only on the arguments: no dates,
/// no version strings, so regenerating gives the same bytes.
void writeGlb(const std::vector<GltfNode>& nodes, const std::filesystem::path& path);

/// Extras of the first node of a .glb or .gltf file (tinygltf), null when there are none.
/// Throws InputError naming the file when it cannot be parsed.
nlohmann::json readGltfNodeExtras(const std::filesystem::path& path);

}  // namespace pipescan::models
