#include "pipescan/recognition/pose/ModelCloud.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ModelSearch.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition {
namespace {

double rotationAngle(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

// The twist of R about `axis` (swing-twist decomposition of its quaternion).
Eigen::Matrix3d twistAbout(const Eigen::Matrix3d& R, const Eigen::Vector3d& axis) {
  const Eigen::Quaterniond q(R);
  const Eigen::Vector3d projected = q.vec().dot(axis) * axis;
  Eigen::Quaterniond twist(q.w(), projected.x(), projected.y(), projected.z());
  if (twist.norm() < 1e-12) return Eigen::Matrix3d::Identity();  // a half turn across the axis
  return twist.normalized().toRotationMatrix();
}

// The 90th percentile of the turned points' distances to the model.
double turnedDistance(const Points& points, const ModelSearch& search, const Eigen::Matrix3d& S) {
  if (points.empty()) return 0.0;
  const Eigen::Matrix3f Sf = S.cast<float>();
  // Every 4th point is plenty for a percentile and keeps the 24 turns cheap.
  std::vector<float> d;
  for (std::size_t i = 0; i < points.size(); i += 4)
    d.push_back(std::sqrt(search.nearestSquared(Sf * points[i])));
  const std::size_t k = d.size() * 9 / 10;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(k), d.end());
  return d[k];
}

bool portsMapOntoPorts(const std::vector<ObjectPort>& ports, const Eigen::Matrix3d& S,
                       double tolerance_m) {
  for (const ObjectPort& p : ports) {
    const bool lands = std::any_of(ports.begin(), ports.end(), [&](const ObjectPort& q) {
      return (S * p.position_m - q.position_m).norm() < tolerance_m &&
             (S * p.axis).dot(q.axis) > 0.999;
    });
    if (!lands) return false;
  }
  return true;
}

}  // namespace

const std::vector<Eigen::Matrix3d>& axisRotations() {
  static const std::vector<Eigen::Matrix3d> rotations = [] {
    std::vector<Eigen::Matrix3d> out;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& p : perms)
      for (int signs = 0; signs < 8; ++signs) {
        Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
        for (int c = 0; c < 3; ++c) R(p[c], c) = (signs >> c & 1) ? -1.0 : 1.0;
        if (R.determinant() > 0) out.push_back(R);
      }
    // The identity first (perms[0] with no sign flipped is the first proper one).
    return out;
  }();
  return rotations;
}

double symmetricAngle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                      const ModelSymmetry& symmetry) {
  double best = M_PI;
  for (const Eigen::Matrix3d& S : symmetry.rotations) {
    const Eigen::Matrix3d R = R_b * S;
    // About a solid of revolution's axis any turn is free: only where the axis points counts.
    const double angle =
        symmetry.axis
            ? std::acos(std::clamp((R_a * *symmetry.axis).dot(R * *symmetry.axis), -1.0, 1.0))
            : rotationAngle(R_a.transpose() * R);
    best = std::min(best, angle);
  }
  return best;
}

Eigen::Matrix3d nearestEquivalent(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                                  const ModelSymmetry& symmetry) {
  Eigen::Matrix3d best = R_b;
  double best_angle = 10.0;
  for (const Eigen::Matrix3d& S : symmetry.rotations) {
    Eigen::Matrix3d R = R_b * S;
    if (symmetry.axis) R = R * twistAbout(R.transpose() * R_a, *symmetry.axis);
    const double angle = rotationAngle(R_a.transpose() * R);
    if (angle < best_angle) best_angle = angle, best = R;
  }
  return best;
}

ModelCloud modelCloudFromViews(int class_id, const std::vector<ViewRenderer::View>& views,
                               const std::vector<ObjectPort>& ports,
                               const ModelCloudConfig& config) {
  auto merged = std::make_shared<pclcloud::Cloud>();
  for (const auto& v : views) {
    const Eigen::Isometry3f T_object_sensor = v.T_sensor_object.inverse().cast<float>();
    for (const auto& p : v.points) {
      const Eigen::Vector3f q = T_object_sensor * p;
      merged->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
  }
  ModelCloud model;
  model.class_id = class_id;
  model.ports = ports;
  const auto thinned = pclcloud::voxelGrid(merged, config.voxel_m);  // (kept alive for the loop)
  for (const auto& p : *thinned) model.points.emplace_back(p.x, p.y, p.z);
  if (model.points.size() < 10)
    throw core::InputError(core::str("class ", class_id, ": its views hold ", model.points.size(),
                                     " points after merging, too few for a model"));
  model.search = std::make_shared<const ModelSearch>(model.points, config.search_epsilon);

  const double tolerance = config.symmetry_tolerance_m;
  for (std::size_t r = 1; r < axisRotations().size(); ++r) {
    const Eigen::Matrix3d& S = axisRotations()[r];
    if (portsMapOntoPorts(ports, S, config.port_tolerance_m) &&
        turnedDistance(model.points, *model.search, S) < tolerance)
      model.symmetry.rotations.push_back(S);
  }
  // A solid of revolution about a port axis: every twelfth of a turn maps it onto itself.
  for (const ObjectPort& port : ports) {
    bool all = true;
    for (int k = 1; k < 12 && all; ++k) {
      const Eigen::Matrix3d S = Eigen::AngleAxisd(k * M_PI / 6, port.axis).toRotationMatrix();
      all = portsMapOntoPorts(ports, S, config.port_tolerance_m) &&
            turnedDistance(model.points, *model.search, S) < tolerance;
    }
    if (all) {
      model.symmetry.axis = port.axis;
      break;
    }
  }
  return model;
}

std::vector<ModelCloud> buildModelClouds(const ViewDatabase& db, const ModelCloudConfig& config) {
  std::vector<ModelCloud> out(db.config.classes.size());
  core::parallelFor(db.config.classes.size(), [&](std::size_t c) {
    const ObjectClass& k = db.config.classes[c];
    std::vector<ViewRenderer::View> views;
    for (const DatabaseView& v : db.views) {
      if (v.class_id != k.id) continue;
      views.push_back({cloudPoints(core::readPcd(db.dir / v.cloud)), v.T_sensor_object});
    }
    out[c] = modelCloudFromViews(k.id, views, k.ports, config);
  });
  return out;
}

}  // namespace pipescan::recognition
