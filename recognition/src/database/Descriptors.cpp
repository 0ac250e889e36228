#include "pipescan/recognition/database/Descriptors.hpp"

#include <pcl/console/print.h>
#include <pcl/features/cvfh.h>
#include <pcl/features/our_cvfh.h>
#include <pcl/features/vfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "../SerialKdTree.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"

namespace pipescan::recognition {
namespace {

using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;
using CloudNormal = pcl::PointCloud<pcl::Normal>;
using Signatures = pcl::PointCloud<pcl::VFHSignature308>;

struct PclView {
  CloudXYZ::Ptr points = std::make_shared<CloudXYZ>();
  CloudNormal::Ptr normals = std::make_shared<CloudNormal>();
  pclcloud::SerialKdTree::Ptr tree = std::make_shared<pclcloud::SerialKdTree>();
};

PclView toPcl(const PreparedCloud& c) {
  PclView v;
  v.points->reserve(c.points.size());
  v.normals->reserve(c.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    v.points->push_back(pcl::PointXYZ(c.points[i].x(), c.points[i].y(), c.points[i].z()));
    v.normals->push_back(
        pcl::Normal(c.normals[i].x(), c.normals[i].y(), c.normals[i].z(), c.curvature[i]));
  }
  v.tree->setInputCloud(v.points);
  return v;
}

Descriptors fromSignatures(const Signatures& s) {
  Descriptors out;
  for (const auto& h : s) out.emplace_back(h.histogram, h.histogram + 308);
  return out;
}

// A fresh estimator per call: CVFH and OUR-CVFH keep state between compute() calls.
template <typename Estimator>
void configureClusters(Estimator& e, const PclView& v, const DescriptorConfig& c) {
  e.setInputCloud(v.points);
  e.setInputNormals(v.normals);
  e.setSearchMethod(v.tree);
  e.setEPSAngleThreshold(static_cast<float>(c.eps_angle_rad));
  e.setCurvatureThreshold(static_cast<float>(c.curvature_threshold));
  e.setClusterTolerance(static_cast<float>(c.cluster_tolerance_m));
  e.setRadiusNormals(static_cast<float>(c.normal_radius_m));
  e.setMinPoints(static_cast<std::size_t>(c.min_points));
  e.setNormalizeBins(c.normalize_bins);
}

// By DescriptorType: option name, display name, histogram length.
struct Info {
  const char* name;
  const char* title;
  std::size_t bins;
};
constexpr Info kInfo[] = {
    {"cvfh", "CVFH", 308}, {"ourcvfh", "OUR-CVFH", 308}, {"vfh", "VFH", 308}, {"esf", "ESF", 640}};

}  // namespace

const char* descriptorName(DescriptorType type) {
  return kInfo[static_cast<std::size_t>(type)].name;
}

const char* descriptorTitle(DescriptorType type) {
  return kInfo[static_cast<std::size_t>(type)].title;
}

std::optional<DescriptorType> parseDescriptor(const std::string& name) {
  for (DescriptorType t : kAllDescriptors)
    if (name == descriptorName(t)) return t;
  return std::nullopt;
}

std::size_t descriptorBins(DescriptorType type) {
  return kInfo[static_cast<std::size_t>(type)].bins;
}

void validateDescriptors(const DescriptorConfig& c, const std::string& source) {
  auto need = [&](bool ok, const char* what) {
    if (!ok) throw core::InputError(core::str("descriptors: ", what), source);
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; };
  need(in(c.eps_angle_rad, 0.0, M_PI), "eps_angle_rad must be in (0, pi]");
  need(in(c.curvature_threshold, 0.0, 1.0), "curvature_threshold must be in (0, 1]");
  need(in(c.cluster_tolerance_m, 0.0, 1.0), "cluster_tolerance_m must be in (0, 1] m");
  need(in(c.normal_radius_m, 0.0, 1.0), "normal_radius_m must be in (0, 1] m");
  need(c.min_points >= 3 && c.min_points <= 1000000, "min_points must be 3 to 1000000");
  need(in(c.axis_ratio, 0.0, 1.0), "axis_ratio must be in (0, 1]");
  need(in(c.min_axis_value, 0.0, 1.0), "min_axis_value must be in (0, 1]");
  need(in(c.refine_clusters, 0.0, 1e6), "refine_clusters must be positive");
}

Descriptors describe(const PreparedCloud& cloud, DescriptorType type,
                     const DescriptorConfig& config, const std::string& source) {
  validateDescriptors(config, source);
  PIPESCAN_CHECK_EQ(cloud.points.size(), cloud.normals.size());
  PIPESCAN_CHECK_EQ(cloud.points.size(), cloud.curvature.size());
  checkPoints(cloud.points, source);
  core::quietPclConsole();
  Descriptors out;
  if (type == DescriptorType::kEsf) {
    out.push_back(describeEsf(cloud.points));
  } else {
    const PclView v = toPcl(cloud);
    Signatures s;
    if (type == DescriptorType::kCvfh) {
      pcl::CVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> e;
      configureClusters(e, v, config);
      e.compute(s);
    } else if (type == DescriptorType::kOurCvfh) {
      pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> e;
      configureClusters(e, v, config);
      e.setAxisRatio(static_cast<float>(config.axis_ratio));
      e.setMinAxisValue(static_cast<float>(config.min_axis_value));
      e.setRefineClusters(static_cast<float>(config.refine_clusters));
      e.compute(s);
    } else {
      pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> e;
      e.setInputCloud(v.points);
      e.setInputNormals(v.normals);
      e.setSearchMethod(v.tree);
      e.setNormalizeBins(config.normalize_bins);
      e.compute(s);
    }
    out = fromSignatures(s);
  }
  if (out.empty())
    throw core::InputError(core::str(descriptorTitle(type), " found nothing to describe in ",
                                     cloud.points.size(), " points"),
                           source);
  for (const auto& h : out)
    for (float b : h)
      if (!std::isfinite(b) || b < 0)
        throw core::InputError(core::str(descriptorTitle(type), " gave a bin that is ",
                                         std::isfinite(b) ? "negative" : "not finite"),
                               source);
  return out;
}

}  // namespace pipescan::recognition
