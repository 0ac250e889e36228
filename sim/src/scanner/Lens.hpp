#pragma once

// The lens step of the scanner (effect 7, SensorEffects): shared by the primary spots and the
// second bounces.

#include <Eigen/Core>
#include <optional>

#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"

namespace pipescan::sim {

// A pixel of the pinhole (in the enlarged ideal image) through the lens: the real image's
// pixel, or nothing where it falls off the image (effect 7).
inline std::optional<Eigen::Vector2d> throughLens(const ScannerProfile& p,
                                                  const Eigen::Vector2d& margin,
                                                  const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d ideal = pixel - margin;
  const Eigen::Vector2d x = distortNormalized(
      p.distortion, {(ideal.x() - p.cx_px) / p.fx_px, (ideal.y() - p.cy_px) / p.fy_px});
  const Eigen::Vector2d d(p.cx_px + p.fx_px * x.x(), p.cy_px + p.fy_px * x.y());
  if (!(d.x() >= 0.0 && d.x() < p.width_px && d.y() >= 0.0 && d.y() < p.height_px))
    return std::nullopt;
  return d;
}

}  // namespace pipescan::sim
