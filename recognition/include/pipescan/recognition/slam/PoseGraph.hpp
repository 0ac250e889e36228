#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

namespace pipescan::recognition {

/// The object SLAM's graph (§7's next step): one 6-DoF node per scan (the scanner at the scan's
/// start, map frame) and one 3-D node per mapped object, solved by Ceres. The map frame is the
/// first scan's navigation frame: that scan's node is held at its navigation pose.
struct PoseGraphConfig {
  /// Odometry residuals (in sigmas) beyond this are weighed by Cauchy's loss: a multipath jump
  /// of the DVL (0.2 to 0.3 m, 20 sigmas of a scan's odometry) is a step the objects must be
  /// able to overrule, not a spring that pulls harder the farther it is stretched.
  double odometry_cauchy = 3.0;
  /// Object residuals (in sigmas) beyond this are weighed by Cauchy's loss: a wrong pairing
  /// pulls with a force that falls off with its error instead of growing with it.
  double observation_cauchy = 2.0;
  int max_iterations = 30;           ///< per solve (Levenberg-Marquardt)
  double function_tolerance = 1e-8;  ///< relative cost change that ends a solve
  int final_max_iterations = 200;    ///< for the full solve at the mission's end
};

/// 1-sigma of a relative motion between two scans, in the first scan's frame.
struct MotionSigmas {
  double translation_m = 0.01;
  double rotation_rad = 0.005;
};

/// Absolute attitude and depth of one scan (AHRS and pressure sensor): the scanner's
/// orientation as the AHRS gives it, and its height in the map frame.
struct AbsolutePrior {
  Eigen::Quaterniond q_map_scanner = Eigen::Quaterniond::Identity();
  double z_m = 0;
  double tilt_sigma_rad = 0.002;  ///< roll and pitch noise (about the map's x and y)
  /// Heading noise (about the map's z); 0: the heading is left free (an AHRS without a
  /// magnetometer or gyrocompass, whose heading drifts).
  double heading_sigma_rad = 0.003;
  double z_sigma_m = 0.01;  ///< depth noise (and the lever arm's share of the tilt)
};

class PoseGraph {
 public:
  explicit PoseGraph(const PoseGraphConfig& config = {});
  ~PoseGraph();
  PoseGraph(const PoseGraph&) = delete;
  PoseGraph& operator=(const PoseGraph&) = delete;

  /// A scan node, initialised at `T_map_scanner`; the first one added is held fixed.
  int addScan(const Eigen::Isometry3d& T_map_scanner);
  /// An object node, initialised at `position_map`.
  int addObject(const Eigen::Vector3d& position_map);
  /// The DVL's constant velocity bias (scanner frame, m/s) as a node of its own, with a
  /// zero-mean prior of `sigma_mps` per axis; motions added after it are corrected by it.
  void addVelocityBias(double sigma_mps);
  /// Odometry: scan `to` seen from scan `from` is `T_from_to`, `dt_s` later (the bias, if any,
  /// integrated over it: the measured translation less 1/2 (I + R_from_to) b dt).
  void addMotion(int from, int to, const Eigen::Isometry3d& T_from_to, const MotionSigmas& sigma,
                 double dt_s = 0);
  /// The bias node's estimate (zero without one).
  Eigen::Vector3d velocityBias() const;
  void addPrior(int scan, const AbsolutePrior& prior);
  /// Object `object` seen at `position_scanner` in scan `scan`, isotropic `sigma_m`. Returns
  /// the factor's id.
  int addObservation(int scan, int object, const Eigen::Vector3d& position_scanner, double sigma_m);
  /// Drops an observation factor (a pairing undone). Its object node stays.
  void removeObservation(int factor);
  /// The factor's whitened squared residual at the current estimate (chi-square, 3 dof).
  double observationChi2(int factor) const;

  struct Summary {
    int iterations = 0;
    double initial_cost = 0, final_cost = 0;
    bool converged = false;
  };
  /// Solves with the scan nodes before `first_free_scan` held (a sliding window: 0 frees all
  /// but the first), every object node free.
  Summary solve(int first_free_scan = 0, bool final = false);
  /// 1-sigma of each scan's position (map frame, x y z) at the current estimate; the first
  /// scan's is zero (it anchors the map). Empty if the covariance is rank deficient.
  std::vector<Eigen::Vector3d> positionSigmas() const;

  Eigen::Isometry3d scanPose(int scan) const;
  Eigen::Vector3d objectPosition(int object) const;
  int scans() const;
  int objects() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pipescan::recognition
