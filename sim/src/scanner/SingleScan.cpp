#include "pipescan/sim/scanner/SingleScan.hpp"

#include "pipescan/core/Error.hpp"

namespace pipescan::sim {

Eigen::Isometry3d singleScanPose(const Scene& scene, const SingleScanRequest& request) {
  const auto box = scene.structureBounds();
  const Eigen::Vector3d target =
      request.look_at_m ? *request.look_at_m : Eigen::Vector3d(box.center());
  const Eigen::Vector3d eye =
      request.from_m ? *request.from_m : Eigen::Vector3d(target + Eigen::Vector3d(0.8, -2.75, 1.0));
  if ((eye - target).norm() < 1e-6)
    throw core::InputError("the scanner position and the point it looks at are the same point");
  return lookAtScanner(eye, target);
}

Scan singleScan(const Scene& scene, const RayScene& rays, const Scanner& scanner,
                const SingleScanRequest& request) {
  validateNoiseScale(request.config.noise_scale);
  // The body is the scanner itself (T_body_scanner = identity), moving as asked.
  const ConstantMotion motion(singleScanPose(scene, request), request.velocity_mps,
                              request.yaw_rate_rad_s);
  return scanner.scan(rays, motion, Eigen::Isometry3d::Identity(), 0.0, request.config);
}

}  // namespace pipescan::sim
