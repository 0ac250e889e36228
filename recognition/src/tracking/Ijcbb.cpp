#include "pipescan/recognition/tracking/Ijcbb.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace pipescan::recognition {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

struct Motion {
  Isometry3d T = Isometry3d::Identity();
  bool solved = false;
  double rotation_rad = 0, translation_m = 0;
};

// The depth-first interpretation tree of JCBB (Neira and Tardos 2001; docs/recognition.md): level i
// pairs measurement i with a compatible unused feature or leaves it unpaired (Figure 7's star).
class Search {
 public:
  Search(const std::vector<Vector3d>& E, const std::vector<Vector3d>& F, const Isometry3d& pred,
         const IjcbbConfig& config)
      : E_(E),
        F_(F),
        pred_(pred),
        config_(config),
        candidates_(E.size()),
        used_(F.size(), 0),
        current_(E.size(), -1),
        best_(E.size(), -1) {
    for (std::size_t i = 0; i < E.size(); ++i)
      for (std::size_t j = 0; j < F.size(); ++j)
        if ((pred * E[i] - F[j]).norm() < config.max_offset_m)
          candidates_[i].push_back(static_cast<int>(j));
  }

  void run() { visit(0); }

  IjcbbResult result() const {
    IjcbbResult r;
    r.pairing = best_;
    r.pairs = best_pairs_;
    const Motion m = motion(best_);
    r.T_features_measurements = m.T;
    r.rotation_solved = m.solved;
    r.rotation_rad = m.rotation_rad;
    r.translation_m = m.translation_m;
    r.nodes = nodes_;
    r.budget_exhausted = exhausted_;
    return r;
  }

 private:
  void visit(std::size_t i) {
    if (++nodes_ > config_.max_nodes) exhausted_ = true;
    if (exhausted_) return;
    // Bound: pairings so far plus the levels left must reach the best (ties are explored, so
    // that the fit and then the smallest motion can decide between equally large hypotheses).
    if (pairs_ + static_cast<int>(E_.size() - i) < best_pairs_) return;
    if (i == E_.size()) return leaf();
    for (int j : candidates_[i]) {
      if (used_[j] || !distancesAgree(i, j)) continue;
      current_[i] = j;
      used_[j] = 1;
      ++pairs_;
      if (pairs_ < 3 || smallRotation()) visit(i + 1);
      --pairs_;
      used_[j] = 0;
      current_[i] = -1;
    }
    visit(i + 1);  // the star branch: measurement i left unpaired
  }

  void leaf() {
    const Motion m = motion(current_);
    const double c = cost(m), d2 = jointDistance(current_, m.T);
    const bool fits_better = d2 < best_d2_ - config_.residual_tie;
    const bool fits_as_well = std::abs(d2 - best_d2_) <= config_.residual_tie;
    if (pairs_ > best_pairs_ ||
        (pairs_ == best_pairs_ && (fits_better || (fits_as_well && c < best_cost_)))) {
      best_ = current_;
      best_pairs_ = pairs_;
      best_cost_ = c;
      best_d2_ = d2;
    }
  }

  // The hypothesis' pairs against its own roto-translation: sum of squared residuals over
  // residual_sigma_m squared (a swap of two near objects fits worse than the right pairs).
  double jointDistance(const std::vector<int>& pairing, const Isometry3d& T) const {
    double sum = 0;
    for (std::size_t i = 0; i < pairing.size(); ++i)
      if (pairing[i] >= 0) sum += (T * E_[i] - F_[pairing[i]]).squaredNorm();
    return sum / (config_.residual_sigma_m * config_.residual_sigma_m);
  }

  // Eq. 2 for the new pair (e_i, f_j) against every pair of the hypothesis.
  bool distancesAgree(std::size_t i, int j) const {
    for (std::size_t k = 0; k < i; ++k) {
      const int l = current_[k];
      if (l < 0) continue;
      const double dE = (E_[i] - E_[k]).norm(), dF = (F_[j] - F_[l]).norm();
      if (std::abs(dE - dF) >= config_.distance_tolerance_m) return false;
    }
    return true;
  }

  // §3.1: "the JointCompatible function checks the rotation angle implied by the hypothesis".
  bool smallRotation() const {
    const Motion m = motion(current_);
    return !m.solved || m.rotation_rad <= config_.max_rotation_rad;
  }

  Motion motion(const std::vector<int>& pairing) const {
    std::vector<int> idx;
    for (std::size_t i = 0; i < pairing.size(); ++i)
      if (pairing[i] >= 0) idx.push_back(static_cast<int>(i));
    Motion m;
    m.T = pred_;
    if (idx.empty()) return m;
    Eigen::Matrix3Xd src(3, idx.size()), dst(3, idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      src.col(k) = E_[idx[k]];
      dst.col(k) = F_[pairing[idx[k]]];
    }
    const Vector3d centroid = src.rowwise().mean();
    if (idx.size() >= 3) {
      // The pairs fix a rotation when the measurements are not (nearly) collinear: their
      // second singular value, per point, is the spread across the line through them.
      const Eigen::Matrix3Xd centred = src.colwise() - centroid;
      const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
      const double spread = svd.singularValues()(1) / std::sqrt(static_cast<double>(idx.size()));
      if (spread >= config_.min_spread_m) {
        m.T = Isometry3d(Eigen::umeyama(src, dst, false));
        m.solved = true;
      }
    }
    if (!m.solved) {
      // Too few pairs for SVD: the predicted rotation, moved by the pairs' mean offset.
      m.T.translation() += (dst - pred_.linear() * src).rowwise().mean() - pred_.translation();
    }
    m.rotation_rad = Eigen::AngleAxisd(pred_.linear().transpose() * m.T.linear()).angle();
    m.translation_m = (m.T * centroid - pred_ * centroid).norm();
    return m;
  }

  // Smaller motions win ties (Figure 8): radians first, then 10 cm count as 0.01 rad.
  static double cost(const Motion& m) { return m.rotation_rad + 0.1 * m.translation_m; }

  const std::vector<Vector3d>& E_;
  const std::vector<Vector3d>& F_;
  const Isometry3d pred_;
  const IjcbbConfig& config_;
  std::vector<std::vector<int>> candidates_;
  std::vector<char> used_;
  std::vector<int> current_, best_;
  int pairs_ = 0, best_pairs_ = -1;
  double best_cost_ = std::numeric_limits<double>::infinity();
  double best_d2_ = std::numeric_limits<double>::infinity();
  long nodes_ = 0;
  bool exhausted_ = false;
};

}  // namespace

IjcbbResult ijcbb(const std::vector<Vector3d>& E, const std::vector<Vector3d>& F,
                  const Isometry3d& T_features_measurements_predicted, const IjcbbConfig& config) {
  IjcbbResult best;
  IjcbbConfig c = config;
  long nodes = 0;
  const std::size_t could_pair = std::min(E.size(), F.size());
  for (int k = 0; k <= std::max(config.gate_widenings, 0); ++k, c.max_offset_m *= 2) {
    Search search(E, F, T_features_measurements_predicted, c);
    search.run();
    IjcbbResult r = search.result();
    nodes += r.nodes;
    // A wider gate's hypothesis replaces the narrower one only when it is larger: of equally
    // large ones the narrower gate's is the smaller motion, which Figure 8 prefers.
    if (k == 0 || r.pairs > best.pairs) best = std::move(r);
    if (static_cast<std::size_t>(best.pairs) >= could_pair) break;
  }
  best.nodes = nodes;
  return best;
}

std::vector<int> icnn(const std::vector<Vector3d>& E, const std::vector<Vector3d>& F,
                      const Isometry3d& T_features_measurements, double gate_m) {
  std::vector<std::tuple<double, int, int>> near;
  for (std::size_t i = 0; i < E.size(); ++i)
    for (std::size_t j = 0; j < F.size(); ++j) {
      const double d = (T_features_measurements * E[i] - F[j]).norm();
      if (d < gate_m) near.emplace_back(d, static_cast<int>(i), static_cast<int>(j));
    }
  std::sort(near.begin(), near.end());
  std::vector<int> pairing(E.size(), -1);
  std::vector<char> used(F.size(), 0);
  for (const auto& [d, i, j] : near) {
    if (pairing[i] >= 0 || used[j]) continue;
    pairing[i] = j;
    used[j] = 1;
  }
  return pairing;
}

void rejoinUnpaired(const std::vector<Eigen::Vector3d>& positions,
                    const std::vector<Eigen::Vector3d>& features, const Eigen::Isometry3d& T,
                    double gate_m, std::vector<int>& pairing) {
  std::vector<int> free_obs, free_tracks;
  std::vector<char> taken(features.size(), 0);
  for (int j : pairing)
    if (j >= 0) taken[j] = 1;
  std::vector<Eigen::Vector3d> E, F;
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (pairing[i] < 0) free_obs.push_back(static_cast<int>(i)), E.push_back(positions[i]);
  for (std::size_t j = 0; j < features.size(); ++j)
    if (!taken[j]) free_tracks.push_back(static_cast<int>(j)), F.push_back(features[j]);
  const std::vector<int> extra = icnn(E, F, T, gate_m);
  for (std::size_t e = 0; e < extra.size(); ++e)
    if (extra[e] >= 0) pairing[free_obs[e]] = free_tracks[extra[e]];
}

}  // namespace pipescan::recognition
