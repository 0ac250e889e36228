#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/sim/scanner/ScannerModel.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scanner/WaterScattering.hpp"
#include "pipescan/sim/scene/RayScene.hpp"

namespace pipescan::sim {

/// A pose over time: T_world_body(t), t in seconds.
class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual Eigen::Isometry3d T_world_body(double t) const = 0;
};

/// Constant linear velocity (world) and yaw rate (about world z through the body origin).
class ConstantMotion final : public PoseSource {
 public:
  ConstantMotion(const Eigen::Isometry3d& T_world_body_0, const Eigen::Vector3d& velocity_mps,
                 double yaw_rate_radps)
      : T0_(T_world_body_0), v_(velocity_mps), w_(yaw_rate_radps) {}
  Eigen::Isometry3d T_world_body(double t) const override;

 private:
  Eigen::Isometry3d T0_;
  Eigen::Vector3d v_;
  double w_;
};

/// How the scan's lines are put together in the scanner frame at the scan's start.
enum class Deskew {
  kNone,   ///< one pose for every line: a moving vehicle bends the scan
  kPose,   ///< the lines' poses from a given source (a navigation estimate)
  kTruth,  ///< the true poses: no distortion beyond sensor noise
};
/// "none", "navigation" (kPose) or "truth".
const char* deskewName(Deskew deskew);
/// Throws core::InputError when `name` is none of them.
Deskew parseDeskew(const std::string& name);

/// Throws core::InputError unless 0 <= noise_scale <= 1e6 (a multiplier of every noise source).
void validateNoiseScale(double noise_scale);

struct ScanConfig {
  double noise_scale = 1.0;  ///< multiplies every noise source; 0 = noiseless
  ReconstructionModel reconstruction = ReconstructionModel::kExact;
  Deskew deskew = Deskew::kNone;
  std::uint64_t seed = 1;        ///< with the scan's index, seeds every line's random stream
  std::uint64_t scan_index = 0;  ///< distinguishes the scans of one mission
  bool time_stages = false;      ///< fill Scan::stages (a clock read per stage and line)
  /// A lone object's view: a line none of whose laser rays passes within only_near_radius_m
  /// of only_near_world (world frame, m) is not traced (only the water could return its
  /// points, and such a view keeps the object's alone). 0: every line is traced.
  Eigen::Vector3d only_near_world = Eigen::Vector3d::Zero();
  double only_near_radius_m = 0.0;
};

/// Where a scan's time went, stage by stage of a line: thread time summed over all lines
/// (milliseconds; with one thread their sum is about the scan's wall time). Never written to
/// data files.
struct ScanStages {
  enum Stage {
    kFan,              ///< the fan through the laser port into Embree's rays
    kLaserEmbree,      ///< Embree: the fan's closest hits
    kReturns,          ///< what each ray struck and the return strength
    kProjection,       ///< refractive projection of the bright spots into the camera
    kVisibility,       ///< setting up the visibility rays
    kOcclusionEmbree,  ///< Embree: the visibility rays
    kPeaks,            ///< peak detection per image row
    kNoise,            ///< measurement noise
    kReconstruction,   ///< the reconstruction model
    kOutput,           ///< points into the start frame
    kCount
  };
  /// Short names (JSON keys, table rows), by Stage.
  static constexpr const char* kNames[kCount] = {
      "fan",   "laser_embree", "returns",        "projection", "visibility", "occlusion_embree",
      "peaks", "noise",        "reconstruction", "output"};
  std::array<double, kCount> ms{};  ///< thread time of each stage

  double total() const;
  ScanStages& operator+=(const ScanStages& o);
  ScanStages& operator*=(double factor);
};

/// A simulated scan in the scanner frame at its start time t_start.
struct Scan {
  core::LabelledCloud points;
  double t_start = 0.0;
  Eigen::Isometry3d T_world_scanner_true = Eigen::Isometry3d::Identity();     ///< at t_start
  Eigen::Isometry3d T_world_scanner_assumed = Eigen::Isometry3d::Identity();  ///< at t_start
  std::size_t laser_rays = 0;                                                 ///< fan rays cast
  std::size_t occlusion_rays = 0;  ///< camera visibility rays cast (counted when rays are recorded)
  ScanStages stages;               ///< with ScanConfig::time_stages
};

/// Water rays a scan cast, for the bare-Embree benchmark (world frame).
struct ScanRays {
  std::vector<Eigen::Vector3f> laser_origin, laser_direction;
  std::vector<Eigen::Vector3f> occlusion_origin, occlusion_direction;
  std::vector<float> occlusion_length;
  std::vector<Eigen::Vector3f> bounce_origin, bounce_direction;  ///< second bounces (glossy PVC)
};

/// The scanner: its profile, the water it is in and its reconstruction. Built once (the
/// pinhole calibration is fitted here), then used for any number of scans, from any thread.
namespace scanline {
struct ScanContext;
struct LineState;
struct LineBuffers;
}  // namespace scanline

class Scanner {
 public:
  /// `water` is the real water (simulation); the reconstruction keeps the profile's
  /// calibration (its ports' n_water), as a real device would.
  Scanner(const ScannerProfile& profile, const Water& water, ReconstructionModel model);

  /// Simulates one scan from t_start over the profile's lines. `truth` gives T_world_body(t);
  /// the scanner sits at T_body_scanner on the body. With Deskew::kPose, `assumed` gives the
  /// poses the scanner's software believes. `rays`, when given, records what was cast.
  Scan scan(const RayScene& scene, const PoseSource& truth, const Eigen::Isometry3d& T_body_scanner,
            double t_start, const ScanConfig& config, const PoseSource* assumed = nullptr,
            ScanRays* rays = nullptr) const;

  const ScannerProfile& profile() const { return profile_; }

 private:
  // The stages of one line, in order (each in sim/src/scanner/ScanLine<Stage>.cpp).
  using Context = scanline::ScanContext;
  using Line = scanline::LineState;
  using Buffers = scanline::LineBuffers;
  /// The fan through the laser port into the water, cast into the scene; false (nothing cast)
  /// when ScanConfig::only_near_radius_m leaves the line out.
  bool castFan(const Context& ctx, Line& line, Buffers& buf) const;
  /// Each hit's return strength; the spots bright enough to detect.
  void litSpots(const Context& ctx, Line& line, Buffers& buf) const;
  /// Where the camera sees each lit spot through its port, and whether the spot sees it.
  void seenSpots(const Context& ctx, Line& line, Buffers& buf) const;
  /// Each usable spot's stripe in the image: width, peak, the water's light under it.
  void stripeProfiles(const Context& ctx, Line& line, Buffers& buf) const;
  /// Each image row's peak between two neighbouring fan rays, mixed returns at depth edges.
  void detectPeaks(const Context& ctx, Line& line, Buffers& buf) const;
  /// Peaks of light from no first hit: second bounces and the water.
  void falsePeaks(const Context& ctx, Line& line, Buffers& buf) const;
  /// The peaks as the camera measures them: noise, threshold, the lens undone.
  void measurePeaks(const Context& ctx, Line& line, Buffers& buf) const;
  /// Each measured peak triangulated into the scan's start frame.
  void reconstructLine(const Context& ctx, const Eigen::Isometry3d& T_line_to_ref,
                       const Eigen::Isometry3d& true_ref_inv, Line& line, Buffers& buf,
                       core::LabelledCloud& out) const;

  ScannerProfile profile_;
  Eigen::Vector2d margin_px_;  // of the ideal image around the distorted one (lens distortion)
  ScannerGeometry truth_geometry_;
  std::array<double, 4> believed_distortion_;  // what the reconstruction removes
  double attenuation_per_m_;
  Water water_;        // its scattering (effect 6)
  double glow_max_;    // the brightest its glow can be (brightestGlow)
  HaloTable halo_;     // its forward-scatter halo's share by water path
  double halo_bound_;  // the largest halo share (forwardHalo) over paths in the tank
  ReconstructionModel model_;
  std::unique_ptr<Reconstructor> reconstructor_;
  std::vector<double> fan_tan_;               // tangent of each fan ray's angle
  std::vector<Eigen::Vector2d> fan_weights_;  // and its weights (ScannerGeometry::fanWeights)
  std::vector<double> fan_gain_;  // and the fan's relative intensity there (SensorEffects)
};

/// A scanner pose that looks from `eye` at `target`, image rows pointing down the world's z.
Eigen::Isometry3d lookAtScanner(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace pipescan::sim
