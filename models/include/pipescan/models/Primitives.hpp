#pragma once

#include <Eigen/Core>
#include <vector>

#include "pipescan/models/Mesh.hpp"

namespace pipescan::models {

/// Chordal error allowed per direction of curvature. On doubly curved surfaces (spheres,
/// bends) the two add up, so 0.25 mm keeps every facet within the 0.5 mm the scanner must
/// not resolve.
constexpr double kDefaultChordErrorM = 0.00025;

/// Number of segments of a circle of radius r so that the chordal error stays below e.
int circleSegments(double radius_m, double max_chord_error_m);

/// A half-section of a solid of revolution: points (axial position, radius) in metres, from
/// one pole (radius 0) to the other. The solid lies on the axis side of the polyline.
class Profile {
 public:
  Profile& to(double axial_m, double radius_m);
  /// Circular arc from the last point to (angle1) around centre (axial_c, radius_c), angles
  /// measured in the (axial, radius) plane from the +axial direction; chordal error below e.
  Profile& arc(double axial_c, double radius_c, double radius_m, double angle1_rad,
               double max_chord_error_m = kDefaultChordErrorM);
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  double maxRadius() const;

 private:
  std::vector<Eigen::Vector2d> points_;
};

/// Closed solid of revolution of `profile` about the line through `origin` along `axis`.
TriangleMesh revolve(const Profile& profile, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis, double max_chord_error_m = kDefaultChordErrorM);

/// Closed, capped part of a torus: a tube of radius `tube_radius_m` along a circular arc of
/// radius `bend_radius_m` about `center`, starting at center + R * start_dir and turning by
/// `angle_rad` toward `toward_dir` (both unit, orthogonal).
TriangleMesh torusBend(const Eigen::Vector3d& center, const Eigen::Vector3d& start_dir,
                       const Eigen::Vector3d& toward_dir, double bend_radius_m,
                       double tube_radius_m, double angle_rad,
                       double max_chord_error_m = kDefaultChordErrorM);

/// Closed box between two corners (axis-aligned in the model frame).
TriangleMesh box(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m);

}  // namespace pipescan::models
