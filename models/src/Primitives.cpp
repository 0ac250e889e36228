#include "pipescan/models/Primitives.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"

namespace pipescan::models {
namespace {

// A cross-section of a swept solid: a circle in the plane (u, v) with u x v along the direction
// of travel, so that the quads between consecutive rings face outward. Radius 0 is a pole.
struct Ring {
  Eigen::Vector3d center;
  Eigen::Vector3d u;
  Eigen::Vector3d v;
  double radius;
};

// Stitches rings into a closed mesh; the first and last rings must be poles.
TriangleMesh sweepRings(const std::vector<Ring>& rings, int segments) {
  PIPESCAN_CHECK_GE(rings.size(), 3u);
  PIPESCAN_CHECK_EQ(rings.front().radius, 0.0);
  PIPESCAN_CHECK_EQ(rings.back().radius, 0.0);
  TriangleMesh mesh;
  std::vector<std::uint32_t> first;  // index of each ring's first vertex
  for (const Ring& ring : rings) {
    first.push_back(static_cast<std::uint32_t>(mesh.vertices.size()));
    const int count = ring.radius > 0.0 ? segments : 1;
    for (int k = 0; k < count; ++k) {
      const double phi = 2.0 * M_PI * k / segments;
      const Eigen::Vector3d p =
          ring.center + ring.radius * (std::cos(phi) * ring.u + std::sin(phi) * ring.v);
      mesh.vertices.push_back(p.cast<float>());
    }
  }
  auto index = [&](std::size_t ring, int k) {
    return rings[ring].radius > 0.0 ? first[ring] + static_cast<std::uint32_t>(k % segments)
                                    : first[ring];
  };
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    const bool pole_i = rings[i].radius == 0.0, pole_j = rings[i + 1].radius == 0.0;
    PIPESCAN_CHECK(!(pole_i && pole_j));
    for (int k = 0; k < segments; ++k) {
      const std::uint32_t a = index(i, k), b = index(i, k + 1);
      const std::uint32_t c = index(i + 1, k + 1), d = index(i + 1, k);
      if (!pole_i) mesh.triangles.push_back({a, b, c});
      if (!pole_j) mesh.triangles.push_back({a, c, d});
    }
  }
  return mesh;
}

// Two unit vectors completing `axis` to a right-handed frame (u, v, axis).
void orthonormalFrame(const Eigen::Vector3d& axis, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d helper =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  u = helper.cross(axis).normalized();
  v = axis.cross(u);
}

}  // namespace

int circleSegments(double radius_m, double max_chord_error_m) {
  PIPESCAN_CHECK_GT(max_chord_error_m, 0.0);
  if (radius_m <= max_chord_error_m) return 8;
  const double half_angle = std::acos(1.0 - max_chord_error_m / radius_m);
  // A multiple of four puts vertices on the four extreme points of every ring, so bounding
  // boxes are exact rather than short by up to the chordal error.
  const int n = std::max(8, static_cast<int>(std::ceil(M_PI / half_angle)));
  return (n + 3) / 4 * 4;
}

Profile& Profile::to(double axial_m, double radius_m) {
  PIPESCAN_CHECK_GE(radius_m, 0.0);
  points_.emplace_back(axial_m, radius_m);
  return *this;
}

Profile& Profile::arc(double axial_c, double radius_c, double radius_m, double angle1_rad,
                      double max_chord_error_m) {
  PIPESCAN_CHECK(!points_.empty());
  const Eigen::Vector2d c(axial_c, radius_c);
  const Eigen::Vector2d d = points_.back() - c;
  const double angle0 = std::atan2(d.y(), d.x());
  const double sweep = angle1_rad - angle0;
  const int n =
      std::max(1, static_cast<int>(std::ceil(std::abs(sweep) / (2.0 * M_PI) *
                                             circleSegments(radius_m, max_chord_error_m))));
  for (int i = 1; i <= n; ++i) {
    const double a = angle0 + sweep * i / n;
    points_.emplace_back(c + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return *this;
}

double Profile::maxRadius() const {
  double r = 0.0;
  for (const auto& p : points_) r = std::max(r, p.y());
  return r;
}

TriangleMesh revolve(const Profile& profile, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis, double max_chord_error_m) {
  const Eigen::Vector3d w = axis.normalized();
  Eigen::Vector3d u, v;
  orthonormalFrame(w, u, v);
  std::vector<Ring> rings;
  for (const auto& p : profile.points()) rings.push_back({origin + p.x() * w, u, v, p.y()});
  return sweepRings(rings, circleSegments(profile.maxRadius(), max_chord_error_m));
}

TriangleMesh torusBend(const Eigen::Vector3d& center, const Eigen::Vector3d& start_dir,
                       const Eigen::Vector3d& toward_dir, double bend_radius_m,
                       double tube_radius_m, double angle_rad, double max_chord_error_m) {
  PIPESCAN_CHECK_GT(bend_radius_m, tube_radius_m);
  const Eigen::Vector3d e1 = start_dir.normalized(), e2 = toward_dir.normalized();
  const Eigen::Vector3d n = e1.cross(e2);
  // The outer equator (radius R + r) has the largest chords: size the sweep steps on it.
  const int steps =
      std::max(2, static_cast<int>(
                      std::ceil(angle_rad / (2.0 * M_PI) *
                                circleSegments(bend_radius_m + tube_radius_m, max_chord_error_m))));
  std::vector<Ring> rings;
  for (int i = 0; i <= steps; ++i) {
    const double t = angle_rad * i / steps;
    const Eigen::Vector3d radial = std::cos(t) * e1 + std::sin(t) * e2;
    const Eigen::Vector3d c = center + bend_radius_m * radial;
    // (n, radial, tangent) is right-handed: n x radial = tangent.
    if (i == 0) rings.push_back({c, n, radial, 0.0});
    rings.push_back({c, n, radial, tube_radius_m});
    if (i == steps) rings.push_back({c, n, radial, 0.0});
  }
  return sweepRings(rings, circleSegments(tube_radius_m, max_chord_error_m));
}

TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(Eigen::Vector3d((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                               (i & 4) ? hi.z() : lo.z())
                                   .cast<float>());
  // Faces as quads (counter-clockwise from outside), split into two triangles each.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({std::uint32_t(q[0]), std::uint32_t(q[1]), std::uint32_t(q[2])});
    mesh.triangles.push_back({std::uint32_t(q[0]), std::uint32_t(q[2]), std::uint32_t(q[3])});
  }
  return mesh;
}

}  // namespace pipescan::models
