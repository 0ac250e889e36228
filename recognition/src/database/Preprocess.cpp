#include "pipescan/recognition/database/Preprocess.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "../PclCloud.hpp"
#include "../SerialKdTree.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"

namespace pipescan::recognition {
namespace {

// Fewer points than this describe nothing a database could match.
constexpr std::size_t kMinPreparedPoints = 10;

}  // namespace

void checkPoints(const Points& points, const std::string& source) {
  if (points.empty()) throw core::InputError("the cloud has no points", source);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw core::InputError(core::str("point ", i, " is not finite (NaN or infinite)"), source);
}

void validatePreprocess(const PreprocessConfig& c, const std::string& source) {
  auto need = [&](bool ok, const char* what) {
    if (!ok) throw core::InputError(core::str("preprocess: ", what), source);
  };
  need(std::isfinite(c.voxel_m) && c.voxel_m >= 1e-4 && c.voxel_m <= 1.0,
       "voxel_m must be 0.0001 to 1 m");
  need(c.outlier_neighbours >= 1 && c.outlier_neighbours <= 1000,
       "outlier_neighbours must be 1 to 1000");
  need(std::isfinite(c.outlier_sigma) && c.outlier_sigma > 0, "outlier_sigma must be positive");
  need(std::isfinite(c.normal_radius_m) && c.normal_radius_m > 0 && c.normal_radius_m <= 1.0,
       "normal_radius_m must be in (0, 1] m");
}

PreparedCloud preprocess(const Points& points, const PreprocessConfig& config,
                         const std::string& source) {
  checkPoints(points, source);
  validatePreprocess(config, source);
  core::quietPclConsole();
  const auto voxels = pclcloud::voxelGrid(pclcloud::toPcl(points), config.voxel_m);

  auto kept = voxels;
  if (config.outlier_neighbours > 0 &&
      voxels->size() > static_cast<std::size_t>(config.outlier_neighbours)) {
    kept = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(voxels);
    sor.setMeanK(config.outlier_neighbours);
    sor.setStddevMulThresh(config.outlier_sigma);
    sor.filter(*kept);
  }

  pcl::PointCloud<pcl::Normal> normals;
  if (!kept->empty()) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(kept);
    ne.setSearchMethod(std::make_shared<pclcloud::SerialKdTree>());
    ne.setRadiusSearch(config.normal_radius_m);
    ne.setViewPoint(0.0f, 0.0f, 0.0f);  // the sensor
    ne.compute(normals);
  }

  PreparedCloud out;
  for (std::size_t i = 0; i < kept->size(); ++i) {
    const pcl::Normal& n = normals[i];
    // NaN normals (too few neighbours) corrupt every VFH-family histogram (docs/recognition.md,
    // "PCL 1.13 traps").
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z) ||
        !std::isfinite(n.curvature))
      continue;
    const pcl::PointXYZ& p = (*kept)[i];
    out.points.emplace_back(p.x, p.y, p.z);
    out.normals.emplace_back(n.normal_x, n.normal_y, n.normal_z);
    out.curvature.push_back(n.curvature);
  }
  if (out.points.size() < kMinPreparedPoints)
    throw core::InputError(
        core::str("only ", out.points.size(), " points left after the ", config.voxel_m * 1e3,
                  " mm voxel grid and normal "
                  "estimation (at least ",
                  kMinPreparedPoints, " needed)"),
        source);
  return out;
}

Points cloudPoints(const core::LabelledCloud& cloud) {
  Points out;
  out.reserve(cloud.size());
  for (const auto& q : cloud) out.emplace_back(q.x, q.y, q.z);
  return out;
}

}  // namespace pipescan::recognition
