#pragma once

// Which lights in the water or on surfaces, beyond the laser's own spots, the camera sees:
// projection through the camera port, the lens, and a visibility ray. Shared by the second
// bounces (effect 5) and the water's false peaks (effect 6).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "pipescan/sim/scanner/ScannerModel.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "scene/Embree.hpp"

namespace pipescan::sim {

// What the camera needs of a line.
struct ViewInputs {
  const Eigen::Isometry3d& T_ws;  // T_world_scanner of the line
  const ScannerGeometry& geometry;
  const ScannerProfile& profile;
  const Eigen::Vector2d& margin;  // of the ideal image (lens distortion)
  const embree::Scene& top;
  float occlusion_eps_m;  // visibility rays start and end this far from the spots
};

// The spots seen, and the working arrays (kept per thread: lines do not allocate).
struct SpotViews {
  std::vector<std::size_t> index;        // of each visible spot, into the spots given
  std::vector<Eigen::Vector2d> pixels;   // its pixel (through the lens)
  std::vector<Eigen::Vector3d> to_port;  // unit, world frame, from it toward the camera port
  std::vector<double> length;            // and the water path to there
  std::vector<Eigen::Vector3f> occ_origin, occ_direction;  // the visibility rays cast
  std::vector<float> occ_length;
  std::vector<Eigen::Vector3d> scanner, port;
  std::vector<std::uint8_t> seen;
  std::unique_ptr<bool[]> blocked;
  std::size_t blocked_size = 0;

  // No spots and no rays (a line where none was looked for).
  void clear() {
    index.clear();
    pixels.clear();
    occ_origin.clear();
    occ_direction.clear();
    occ_length.clear();
  }
};

// Of n spots (world frame), those the camera sees: projected onto the image, through the lens,
// not blocked on their way to the camera port. The arrays of `out` hold the visible ones, in
// order.
void visibleSpots(const ViewInputs& in, const Eigen::Vector3d* world, std::size_t n,
                  SpotViews& out);

}  // namespace pipescan::sim
