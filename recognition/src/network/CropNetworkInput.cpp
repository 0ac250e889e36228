#include "pipescan/recognition/network/CropNetworkInput.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

namespace pipescan::recognition {
namespace {

// A unit vector orthogonal to z, used when the crop has no extent across the line of sight.
Eigen::Vector3f anyOrthogonal(const Eigen::Vector3f& z) {
  const Eigen::Vector3f a =
      std::abs(z.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  return (a - a.dot(z) * z).normalized();
}

// Farthest-point sampling: `n` indices, each the point farthest from those already taken.
std::vector<std::size_t> farthestPoints(const Points& p, const Eigen::Vector3f& centroid,
                                        std::size_t n) {
  std::vector<float> nearest(p.size(), std::numeric_limits<float>::infinity());
  std::size_t next = 0;
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (const float d = (p[i] - centroid).squaredNorm(); d < best) best = d, next = i;
  std::vector<std::size_t> taken;
  taken.reserve(n);
  while (taken.size() < n) {
    const std::size_t current = next;
    taken.push_back(current);
    float farthest = -1;
    for (std::size_t i = 0; i < p.size(); ++i) {
      nearest[i] = std::min(nearest[i], (p[i] - p[current]).squaredNorm());
      if (nearest[i] > farthest) farthest = nearest[i], next = i;
    }
    if (!(farthest > 0)) break;  // every point taken (duplicates left)
  }
  return taken;
}

}  // namespace

CropFrame cropFrame(const Points& crop) {
  CropFrame f;
  if (crop.empty()) return f;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& q : crop) sum += q.cast<double>();
  const Eigen::Vector3d c = sum / static_cast<double>(crop.size());
  f.centroid = c.cast<float>();
  const Eigen::Vector3d z =
      c.norm() > 1e-9 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::UnitZ();
  // The spread across the line of sight: the covariance of the points projected on the
  // plane orthogonal to z; its largest eigenvector is x.
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - z * z.transpose();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& q : crop) {
    const Eigen::Vector3d d = P * (q.cast<double>() - c);
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  Eigen::Vector3d x = eig.eigenvectors().col(2);
  x = x - x.dot(z) * z;
  if (!(eig.eigenvalues()(2) > 1e-12) || x.norm() < 1e-6)
    x = anyOrthogonal(z.cast<float>()).cast<double>();
  x.normalize();
  double third = 0;
  for (const auto& q : crop) third += std::pow(x.dot(q.cast<double>() - c), 3);
  if (third < 0) x = -x;
  f.R_scanner_crop.col(0) = x.cast<float>();
  f.R_scanner_crop.col(1) = z.cross(x).cast<float>();
  f.R_scanner_crop.col(2) = z.cast<float>();
  return f;
}

std::vector<float> cropNetworkInput(const Points& crop, const CropInputConfig& config,
                                    std::vector<std::size_t>* chosen) {
  if (crop.size() < static_cast<std::size_t>(std::max(1, config.min_points))) return {};
  const CropFrame f = cropFrame(crop);
  std::vector<std::size_t> order =
      farthestPoints(crop, f.centroid, static_cast<std::size_t>(config.points));
  for (std::size_t i = 0; order.size() < static_cast<std::size_t>(config.points); ++i)
    order.push_back(order[i]);  // fewer points than the network reads: again, in order
  std::vector<float> out;
  out.reserve(3 * order.size());
  const Eigen::Matrix3f R_crop_scanner = f.R_scanner_crop.transpose();
  for (std::size_t i : order) {
    const Eigen::Vector3f q = R_crop_scanner * (crop[i] - f.centroid);
    out.insert(out.end(), {q.x(), q.y(), q.z()});
  }
  if (chosen) *chosen = std::move(order);
  return out;
}

}  // namespace pipescan::recognition
