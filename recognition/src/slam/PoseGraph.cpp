#include "pipescan/recognition/slam/PoseGraph.hpp"

#include <ceres/ceres.h>

#include <array>
#include <deque>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

namespace {

// A scan node's parameters: the orientation (Eigen's x y z w order) and the position.
struct ScanNode {
  std::array<double, 4> q{0, 0, 0, 1};
  std::array<double, 3> t{0, 0, 0};
};

template <typename T>
using Quaternion = Eigen::Quaternion<T>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

// Odometry between two scans: the rotation's error as twice the vector part of the residual
// quaternion (small angles), the translation's in the first scan's frame.
struct MotionFactor {
  Eigen::Quaterniond q_from_to;
  Eigen::Vector3d t_from_to;
  MotionSigmas sigma;

  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* q_b, const T* t_b, T* r) const {
    const Eigen::Map<const Quaternion<T>> qa(q_a), qb(q_b);
    const Eigen::Map<const Vector3<T>> ta(t_a), tb(t_b);
    const Quaternion<T> dq = q_from_to.cast<T>().conjugate() * qa.conjugate() * qb;
    const Vector3<T> dt = qa.conjugate() * (tb - ta) - t_from_to.cast<T>();
    for (int i = 0; i < 3; ++i) {
      r[i] = T(2.0) * dq.vec()[i] / T(sigma.rotation_rad);
      r[3 + i] = dt[i] / T(sigma.translation_m);
    }
    return true;
  }
};

// Odometry with the DVL's bias integrated out (dead reckoning's error over dt from a constant
// velocity bias, with the rotation between the scans' frames averaged).
struct BiasedMotionFactor {
  MotionFactor motion;
  double dt_s;

  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* q_b, const T* t_b, const T* b, T* r) const {
    const Eigen::Map<const Vector3<T>> bias(b);
    const Eigen::Matrix3d R = motion.q_from_to.toRotationMatrix();
    const Vector3<T> drift = T(0.5 * dt_s) * ((Eigen::Matrix3d::Identity() + R).cast<T>() * bias);
    const Eigen::Map<const Vector3<T>> ta(t_a), tb(t_b);
    const Eigen::Map<const Quaternion<T>> qa(q_a), qb(q_b);
    const Quaternion<T> dq = motion.q_from_to.cast<T>().conjugate() * qa.conjugate() * qb;
    const Vector3<T> dt = qa.conjugate() * (tb - ta) - (motion.t_from_to.cast<T>() - drift);
    for (int i = 0; i < 3; ++i) {
      r[i] = T(2.0) * dq.vec()[i] / T(motion.sigma.rotation_rad);
      r[3 + i] = dt[i] / T(motion.sigma.translation_m);
    }
    return true;
  }
};

// The bias's prior: zero, sigma per axis.
struct BiasPrior {
  double sigma_mps;
  template <typename T>
  bool operator()(const T* b, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = b[i] / T(sigma_mps);
    return true;
  }
};

// The AHRS's attitude (the rotation's error in the map frame: x and y are roll and pitch for
// a level vehicle, z the heading) and the pressure sensor's depth.
struct PriorFactor {
  AbsolutePrior prior;

  template <typename T>
  bool operator()(const T* q_a, const T* t_a, T* r) const {
    const Eigen::Map<const Quaternion<T>> qa(q_a);
    const Quaternion<T> dq = qa * prior.q_map_scanner.cast<T>().conjugate();
    const double sigma[3] = {prior.tilt_sigma_rad, prior.tilt_sigma_rad, prior.heading_sigma_rad};
    for (int i = 0; i < 3; ++i) r[i] = sigma[i] > 0 ? T(2.0) * dq.vec()[i] / T(sigma[i]) : T(0.0);
    r[3] = (t_a[2] - T(prior.z_m)) / T(prior.z_sigma_m);
    return true;
  }
};

// An object's location in one scan (the crop's position, scanner frame).
struct ObservationFactor {
  Eigen::Vector3d position_scanner;
  double sigma_m;

  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* x, T* r) const {
    const Eigen::Map<const Quaternion<T>> qa(q_a);
    const Eigen::Map<const Vector3<T>> ta(t_a), p(x);
    const Vector3<T> e = qa.conjugate() * (p - ta) - position_scanner.cast<T>();
    for (int i = 0; i < 3; ++i) r[i] = e[i] / T(sigma_m);
    return true;
  }
};

}  // namespace

struct PoseGraph::Impl {
  PoseGraphConfig config;
  ceres::Problem problem;
  std::deque<ScanNode> scans;  // a deque: Ceres holds pointers into it
  std::deque<std::array<double, 3>> objects;
  std::array<double, 3> bias{0, 0, 0};
  bool has_bias = false;
  struct Observed {
    ceres::ResidualBlockId id = nullptr;
    int scan = -1, object = -1;
    ObservationFactor factor;
  };
  std::vector<Observed> observations;
  std::vector<int> observed_by;  // per object: its factors still in the graph

  static ceres::Problem::Options problemOptions() {
    ceres::Problem::Options o;
    o.enable_fast_removal = true;  // pairings are undone one by one
    return o;
  }
  explicit Impl(const PoseGraphConfig& c) : config(c), problem(problemOptions()) {}
};

PoseGraph::PoseGraph(const PoseGraphConfig& config) : impl_(std::make_unique<Impl>(config)) {}
PoseGraph::~PoseGraph() = default;

int PoseGraph::addScan(const Eigen::Isometry3d& T_map_scanner) {
  ScanNode& n = impl_->scans.emplace_back();
  const Eigen::Quaterniond q(T_map_scanner.rotation());
  n.q = {q.x(), q.y(), q.z(), q.w()};
  for (int i = 0; i < 3; ++i) n.t[i] = T_map_scanner.translation()[i];
  impl_->problem.AddParameterBlock(n.q.data(), 4, new ceres::EigenQuaternionManifold);
  impl_->problem.AddParameterBlock(n.t.data(), 3);
  if (impl_->scans.size() == 1) {  // the map's anchor
    impl_->problem.SetParameterBlockConstant(n.q.data());
    impl_->problem.SetParameterBlockConstant(n.t.data());
  }
  return static_cast<int>(impl_->scans.size()) - 1;
}

int PoseGraph::addObject(const Eigen::Vector3d& position_map) {
  auto& x = impl_->objects.emplace_back();
  for (int i = 0; i < 3; ++i) x[i] = position_map[i];
  impl_->problem.AddParameterBlock(x.data(), 3);
  impl_->problem.SetParameterBlockConstant(x.data());  // free from its first observation
  impl_->observed_by.push_back(0);
  return static_cast<int>(impl_->objects.size()) - 1;
}

void PoseGraph::addVelocityBias(double sigma_mps) {
  PIPESCAN_CHECK(!impl_->has_bias && sigma_mps > 0);
  impl_->has_bias = true;
  impl_->problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<BiasPrior, 3, 3>(new BiasPrior{sigma_mps}), nullptr,
      impl_->bias.data());
}

void PoseGraph::addMotion(int from, int to, const Eigen::Isometry3d& T_from_to,
                          const MotionSigmas& sigma, double dt_s) {
  PIPESCAN_CHECK(sigma.translation_m > 0 && sigma.rotation_rad > 0);
  ScanNode &a = impl_->scans.at(from), &b = impl_->scans.at(to);
  const MotionFactor motion{Eigen::Quaterniond(T_from_to.rotation()), T_from_to.translation(),
                            sigma};
  auto* loss = new ceres::CauchyLoss(impl_->config.odometry_cauchy);
  if (impl_->has_bias) {
    impl_->problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<BiasedMotionFactor, 6, 4, 3, 4, 3, 3>(
            new BiasedMotionFactor{motion, dt_s}),
        loss, a.q.data(), a.t.data(), b.q.data(), b.t.data(), impl_->bias.data());
  } else {
    impl_->problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<MotionFactor, 6, 4, 3, 4, 3>(new MotionFactor(motion)),
        loss, a.q.data(), a.t.data(), b.q.data(), b.t.data());
  }
}

Eigen::Vector3d PoseGraph::velocityBias() const {
  return {impl_->bias[0], impl_->bias[1], impl_->bias[2]};
}

void PoseGraph::addPrior(int scan, const AbsolutePrior& prior) {
  PIPESCAN_CHECK(prior.tilt_sigma_rad > 0 && prior.z_sigma_m > 0);
  ScanNode& a = impl_->scans.at(scan);
  auto* cost = new ceres::AutoDiffCostFunction<PriorFactor, 4, 4, 3>(new PriorFactor{prior});
  impl_->problem.AddResidualBlock(cost, nullptr, a.q.data(), a.t.data());
}

int PoseGraph::addObservation(int scan, int object, const Eigen::Vector3d& position_scanner,
                              double sigma_m) {
  PIPESCAN_CHECK(sigma_m > 0);
  ScanNode& a = impl_->scans.at(scan);
  auto& x = impl_->objects.at(object);
  const ObservationFactor factor{position_scanner, sigma_m};
  auto* cost =
      new ceres::AutoDiffCostFunction<ObservationFactor, 3, 4, 3, 3>(new ObservationFactor(factor));
  const auto id =
      impl_->problem.AddResidualBlock(cost, new ceres::CauchyLoss(impl_->config.observation_cauchy),
                                      a.q.data(), a.t.data(), x.data());
  impl_->observations.push_back({id, scan, object, factor});
  if (impl_->observed_by.at(object)++ == 0) impl_->problem.SetParameterBlockVariable(x.data());
  return static_cast<int>(impl_->observations.size()) - 1;
}

void PoseGraph::removeObservation(int factor) {
  auto& o = impl_->observations.at(factor);
  PIPESCAN_CHECK(o.id != nullptr);
  impl_->problem.RemoveResidualBlock(o.id);
  o.id = nullptr;
  // An object no factor sees any more is held where it is: a free block without residuals
  // would leave the normal equations singular.
  if (--impl_->observed_by.at(o.object) == 0)
    impl_->problem.SetParameterBlockConstant(impl_->objects.at(o.object).data());
}

double PoseGraph::observationChi2(int factor) const {
  const auto& o = impl_->observations.at(factor);
  const ScanNode& a = impl_->scans.at(o.scan);
  double r[3];
  o.factor(a.q.data(), a.t.data(), impl_->objects.at(o.object).data(), r);
  return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
}

PoseGraph::Summary PoseGraph::solve(int first_free_scan, bool final) {
  Impl& m = *impl_;
  const int n = static_cast<int>(m.scans.size());
  for (int k = 1; k < std::min(first_free_scan, n); ++k) {
    m.problem.SetParameterBlockConstant(m.scans[k].q.data());
    m.problem.SetParameterBlockConstant(m.scans[k].t.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Eigen's own sparse Cholesky: no BLAS underneath whose kernels differ between CPUs.
  options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  options.num_threads = 1;  // one order of floating-point sums: the same bytes everywhere
  options.max_num_iterations = final ? m.config.final_max_iterations : m.config.max_iterations;
  options.function_tolerance = m.config.function_tolerance;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &m.problem, &summary);
  for (int k = 1; k < std::min(first_free_scan, n); ++k) {
    m.problem.SetParameterBlockVariable(m.scans[k].q.data());
    m.problem.SetParameterBlockVariable(m.scans[k].t.data());
  }
  return {static_cast<int>(summary.iterations.size()), summary.initial_cost, summary.final_cost,
          summary.termination_type == ceres::CONVERGENCE};
}

std::vector<Eigen::Vector3d> PoseGraph::positionSigmas() const {
  Impl& m = *impl_;
  ceres::Covariance::Options options;
  options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  options.algorithm_type = ceres::SPARSE_QR;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t k = 1; k < m.scans.size(); ++k)
    blocks.emplace_back(m.scans[k].t.data(), m.scans[k].t.data());
  if (!covariance.Compute(blocks, &m.problem)) return {};
  std::vector<Eigen::Vector3d> out(m.scans.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 1; k < m.scans.size(); ++k) {
    double c[9];
    covariance.GetCovarianceBlock(m.scans[k].t.data(), m.scans[k].t.data(), c);
    for (int i = 0; i < 3; ++i) out[k][i] = std::sqrt(std::max(0.0, c[4 * i]));
  }
  return out;
}

Eigen::Isometry3d PoseGraph::scanPose(int scan) const {
  const ScanNode& n = impl_->scans.at(scan);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(n.q[3], n.q[0], n.q[1], n.q[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(n.t[0], n.t[1], n.t[2]);
  return T;
}

Eigen::Vector3d PoseGraph::objectPosition(int object) const {
  const auto& x = impl_->objects.at(object);
  return {x[0], x[1], x[2]};
}

int PoseGraph::scans() const {
  return static_cast<int>(impl_->scans.size());
}
int PoseGraph::objects() const {
  return static_cast<int>(impl_->objects.size());
}

}  // namespace pipescan::recognition
