#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/models/Mesh.hpp"
#include "pipescan/models/Model.hpp"

namespace pipescan::sim {

/// A pinhole view for pictures (not the scanner's camera).
struct ViewCamera {
  Eigen::Vector3d eye_m = Eigen::Vector3d(3, -3, 2);    ///< world position of the eye
  Eigen::Vector3d look_at_m = Eigen::Vector3d::Zero();  ///< point at the image centre
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();        ///< world up (Z)
  double fov_y_rad = 0.6;                               ///< vertical field of view
};

struct RenderConfig {
  int width_px = 800;                   ///< image width
  int height_px = 600;                  ///< image height
  int supersample = 2;                  ///< rays per pixel along each axis (anti-aliasing)
  core::Rgb background{236, 240, 245};  ///< colour where no surface is hit
};

/// A mesh to draw and its base colour.
struct RenderItem {
  const models::TriangleMesh* mesh = nullptr;
  core::Rgb color{200, 200, 200};
  bool cull_back_faces = false;  ///< seen only from the front (tank walls seen from outside)
};

/// One line of a picture's legend: a colour swatch and its meaning.
struct LegendEntry {
  core::Rgb color;
  std::string text;
};

/// Draws a legend box in the top-left corner.
void drawLegend(core::Image& image, const std::vector<LegendEntry>& entries);

/// Ray-traces the meshes with Embree (headlight plus a key light, Lambert shading).
core::Image render(const std::vector<RenderItem>& items, const ViewCamera& camera,
                   const RenderConfig& config = {});

/// A three-quarter view from above that frames the box [min, max] in the image.
ViewCamera threeQuarterView(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                            double fov_y_rad = 0.6, double aspect = 4.0 / 3.0);

/// Shaded preview of a model with its name, size and ports drawn in (models generate).
core::Image renderModelPreview(const models::Model& model, const RenderConfig& config = {});

/// The colour of each class id in every picture pipescan makes (1..6).
core::Rgb classColor(int label);
/// The colour of a point label: classes 1..6, then pipe, support, floor, wall.
core::Rgb labelColor(unsigned label);

/// Points drawn as small z-buffered squares, seen from `camera` (world frame).
core::Image renderPoints(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<core::Rgb>& colors, const ViewCamera& camera,
                         const RenderConfig& config = {}, int splat_px = 2);

}  // namespace pipescan::sim
