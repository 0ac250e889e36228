#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace pipescan::recognition {

/// IJCBB (§3.1): JCBB's interpretation tree with the joint compatibility of Eq. 2 (every
/// inter-object distance of the measurements equals the one of their paired features) instead
/// of the Mahalanobis test, and a small-rotation check on the roto-translation.
struct IjcbbConfig {
  /// Eq. 2 holds when two inter-object distances differ by less than this, m. Object
  /// locations err by about 2 cm (median; 5 cm at the 90th percentile) in a scan and a track's
  /// mean carries part of that again: a distance difference is the sum of four such errors.
  double distance_tolerance_m = 0.10;
  /// JointCompatible's small-rotation check: the rotation of the hypothesis' roto-translation
  /// away from the predicted one, rad. The AHRS keeps heading to a few degrees; the wrong
  /// solutions of Figure 8 turn by 120 deg or more.
  double max_rotation_rad = 0.26;
  /// A measurement is paired only with features this close to where the prediction puts it,
  /// m: a bound on the navigation's error (DVL jumps are about 0.3 m, drift a few cm per scan),
  /// loose enough that the association stays navigation-less in the paper's sense.
  double max_offset_m = 1.5;
  /// A search that leaves any object unpaired that could pair is run again with max_offset_m
  /// doubled, up to this many times, and a strictly larger hypothesis kept: a DVL dropout
  /// while the vehicle transits puts a scan 1.5 m a scan off its prediction (random 16's orbit,
  /// 3.8 m in three scans), where a wrong hypothesis of half the objects fits inside the gate.
  int gate_widenings = 2;
  /// Pairs whose measurements span less than this across their narrowest direction, m, fix
  /// no rotation (collinear points): the prediction's rotation is kept.
  double min_spread_m = 0.05;
  /// Of equally large hypotheses the one whose pairs its own roto-translation fits best wins
  /// (JCBB's joint distance: the sum of squared residuals over this sigma squared, an object's
  /// location error in a scan and in its track, m) ...
  double residual_sigma_m = 0.03;
  /// ... unless the joint distances differ by less than this, when the smaller motion wins
  /// (Figure 8's rotations and a repetitive structure's shifts fit equally well). Two objects
  /// 24 cm apart, one above the other, paired crosswise fit about 30 worse than paired right.
  double residual_tie = 9.0;
  long max_nodes = 2000000;  ///< search budget; the best hypothesis so far is kept past it
};

struct IjcbbResult {
  std::vector<int> pairing;  ///< per measurement: its feature, or -1 (the star branch)
  int pairs = 0;
  /// Measurement frame to feature frame: from SVD (Eigen::umeyama, no scaling) when the pairs
  /// fix a rotation, else the predicted rotation moved by the pairs' mean offset.
  Eigen::Isometry3d T_features_measurements = Eigen::Isometry3d::Identity();
  bool rotation_solved = false;
  double rotation_rad = 0;   ///< of the transform away from the prediction
  double translation_m = 0;  ///< ... and its translation away from the prediction
  long nodes = 0;            ///< interpretation-tree nodes visited
  bool budget_exhausted = false;
};

/// Pairs measurements E (one scan's object locations, its own frame) with features F (another
/// scan's or the map's, their frame) to the largest jointly compatible hypothesis; equally
/// large ones are told apart by the smallest motion from `T_features_measurements_predicted`
/// (Figure 8's ambiguities, repetitive structures).
IjcbbResult ijcbb(const std::vector<Eigen::Vector3d>& E, const std::vector<Eigen::Vector3d>& F,
                  const Eigen::Isometry3d& T_features_measurements_predicted,
                  const IjcbbConfig& config = {});

/// ICNN (§3.1's baseline): each measurement, placed by `T_features_measurements` (dead
/// reckoning), with the nearest unpaired feature within `gate_m`, nearest pairs first.
std::vector<int> icnn(const std::vector<Eigen::Vector3d>& E, const std::vector<Eigen::Vector3d>& F,
                      const Eigen::Isometry3d& T_features_measurements, double gate_m);

/// The measurements `pairing` leaves out (-1), placed by `T_features_measurements`, paired
/// with the nearest features it leaves out within `gate_m` (ICNN in the corrected frame).
void rejoinUnpaired(const std::vector<Eigen::Vector3d>& E, const std::vector<Eigen::Vector3d>& F,
                    const Eigen::Isometry3d& T_features_measurements, double gate_m,
                    std::vector<int>& pairing);

}  // namespace pipescan::recognition
