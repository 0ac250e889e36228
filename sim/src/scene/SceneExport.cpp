#include "pipescan/sim/scene/SceneExport.hpp"

#include <cmath>
#include <set>

#include "SceneMeshes.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/models/Gltf.hpp"

namespace pipescan::sim {
void exportSceneGlb(const Scene& scene, const std::filesystem::path& path, bool with_tank) {
  const auto parts = sceneMeshes(scene, with_tank);
  std::vector<models::GltfNode> nodes;
  for (const auto& part : parts) {
    const core::Rgb c = labelColor(part.label);
    // glTF base colours are linear; the palette is sRGB.
    auto linear = [](std::uint8_t v) { return std::pow(v / 255.0, 2.2); };
    nodes.push_back({part.name,
                     &part.mesh,
                     {linear(c[0]), linear(c[1]), linear(c[2]), 1.0},
                     {{"pipescan",
                       {{"label", part.label},
                        {"instance", part.instance},
                        {"class", core::labelName(part.label)}}}}});
  }
  models::writeGlb(nodes, path);
}

ViewCamera defaultSceneView(const Scene& scene, double aspect) {
  const Eigen::AlignedBox3d box = scene.structureBounds();
  Eigen::Vector3d lo = box.min(), hi = box.max();
  lo.z() = 0.0;  // keep the floor under the structure in view
  return threeQuarterView(lo, hi, 0.7, aspect);
}

core::Image renderScene(const Scene& scene, const ViewCamera& camera, const RenderConfig& config) {
  const auto parts = sceneMeshes(scene, true);
  std::vector<RenderItem> items;
  std::set<unsigned> labels;
  for (const auto& part : parts) {
    items.push_back({&part.mesh, labelColor(part.label), part.label == core::kLabelWall});
    labels.insert(part.label);
  }
  core::Image image = render(items, camera, config);
  std::vector<LegendEntry> legend;
  for (unsigned label : labels)
    if (label != core::kLabelWall && label != core::kLabelFloor)
      legend.push_back({labelColor(label), label <= 6
                                               ? core::str(label, " ", core::labelName(label))
                                               : core::labelName(label)});
  drawLegend(image, legend);
  return image;
}

}  // namespace pipescan::sim
