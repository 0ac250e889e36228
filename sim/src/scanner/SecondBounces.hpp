#pragma once

// Effect 5 of the sensor effects (SensorEffects): PVC's glossy part, its highlights and the
// second bounces of its mirror reflection, one line at a time.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "VisibleSpots.hpp"
#include "pipescan/sim/scanner/ScannerModel.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "scene/Embree.hpp"

namespace pipescan::sim {

/// A line's second bounces and its working arrays (kept per thread: lines do not allocate).
struct SecondBounces {
  struct Bounce {
    int fan = 0;                                      // the fan ray it came from
    double path_m = 0;                                // laser path to the first surface
    Eigen::Vector3d world = Eigen::Vector3d::Zero();  // where it lands
    double intensity = 0;
    unsigned surface = 0;
  };
  std::vector<Bounce> spots;                       // visible at the end
  std::vector<Eigen::Vector3f> origin, direction;  // the reflected rays
  embree::BatchHits hits;
  std::vector<double> exponent, factor;
  std::vector<Eigen::Vector3d> landings;
  SpotViews views;  // of the landings bright enough; at the end, of the spots (pixels)
};

// What effect 5 needs of the scan and the line.
struct GlossyInputs {
  const SensorEffects& effects;
  double attenuation_per_m;
  const Eigen::Isometry3d& T_ws;  // T_world_scanner of the line
  const ScannerGeometry& geometry;
  const Eigen::Vector2d& margin;
  const double* fan_gain;
  const std::vector<double>& rotation_of;  // by surface, row-major
  const std::vector<double>& albedo_of;
  const std::vector<std::uint8_t>& glossy_of;
  const embree::Scene& top;
  double lit_threshold;
  const ScannerProfile& profile;
  float occlusion_eps_m;  // visibility rays start and end this far from the surfaces
};

// Effect 5, PVC's glossy part. At incidence i PVC reflects the share F = F0 + (1 - F0)
// (1 - cos i)^5 like a mirror (Schlick's approximation of Fresnel's law; F0 = pvc_specular) and
// diffuses the rest. The mirror part is a normalised Phong lobe, F (m + 2) / (2 pi) cos^m of the
// angle between the mirror direction and the camera, against the diffuse albedo / pi: the
// return becomes intensity x (1 - F + F (m + 2) / (2 albedo) cos^m). The mirror reflection is
// traced to where it lands: a second spot of F albedo_2 cos(i_2) exp(-c (R_1 + R_2 + R_cam))
// / (R_1 + R_2)^2 (the reflected beam spreads from the mirror image of the source, as off a
// flat mirror; a convex pipe spreads it more), kept where the camera sees it unblocked
// (out.spots); `intensity` of each fan ray gains the highlight.
void glossyReturns(const GlossyInputs& in, const Eigen::Vector3f* direction, int fan,
                   const embree::BatchHits& hits, const std::vector<Eigen::Vector3d>& world,
                   std::vector<double>& intensity, SecondBounces& out);

}  // namespace pipescan::sim
