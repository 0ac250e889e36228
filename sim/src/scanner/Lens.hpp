#pragma once

// The lens step of the scanner (effect 7, SensorEffects): shared by the primary spots and the
// second bounces.

#include <Eigen/Core>
#include <optional>

#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"

namespace pipescan::sim {

// Normalised image coordinates ((u - cx) / fx, (v - cy) / fy) of a pixel, and back: the
// coordinates the distortion works in.
inline Eigen::Vector2d toNormalized(const ScannerProfile& p, const Eigen::Vector2d& pixel) {
  return {(pixel.x() - p.cx_px) / p.fx_px, (pixel.y() - p.cy_px) / p.fy_px};
}
inline Eigen::Vector2d toPixel(const ScannerProfile& p, const Eigen::Vector2d& x) {
  return {p.cx_px + p.fx_px * x.x(), p.cy_px + p.fy_px * x.y()};
}

// A pixel of the pinhole (in the enlarged ideal image) through the lens: the real image's
// pixel, or nothing where it falls off the image (effect 7).
inline std::optional<Eigen::Vector2d> throughLens(const ScannerProfile& p,
                                                  const Eigen::Vector2d& margin,
                                                  const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d d =
      toPixel(p, distortNormalized(p.distortion, toNormalized(p, pixel - margin)));
  if (!(d.x() >= 0.0 && d.x() < p.width_px && d.y() >= 0.0 && d.y() < p.height_px))
    return std::nullopt;
  return d;
}

}  // namespace pipescan::sim
