#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace pipescan::models {

/// An indexed triangle mesh in metres. Triangles are counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  /// Appends another mesh (its indices are shifted).
  void append(const TriangleMesh& other);
  /// Applies x -> R x + t to every vertex.
  void transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
  /// Multiplies every coordinate by s (s > 0 keeps the orientation).
  void scale(double s);
};

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d size() const { return max - min; }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

Bounds bounds(const TriangleMesh& mesh);

/// Topology and orientation of a mesh, as `pipescan models check` prints it.
struct MeshReport {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t non_finite_vertices = 0;   ///< NaN or infinite coordinates
  std::size_t degenerate_triangles = 0;  ///< repeated index or zero area
  std::size_t boundary_edges = 0;        ///< edges used by one triangle (holes)
  std::size_t non_manifold_edges = 0;    ///< edges used by three or more triangles
  std::size_t misoriented_edges = 0;     ///< edges whose two triangles run the same way
  double signed_volume_m3 = 0.0;         ///< positive for outward-facing triangles
  double area_m2 = 0.0;

  /// Every edge shared by exactly two triangles (no holes, no fins).
  bool watertight() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  /// Watertight, consistently oriented and facing outward.
  bool orientedOutward() const {
    return watertight() && misoriented_edges == 0 && signed_volume_m3 > 0.0;
  }
};

/// Edge topology is judged on vertex indices: weld coincident vertices first (assimp's
/// JoinIdenticalVertices does it for loaded files).
MeshReport analyze(const TriangleMesh& mesh);

/// Closest point of the mesh to p (brute force over triangles), with the triangle's index.
struct ClosestPoint {
  Eigen::Vector3d point;
  double distance = 0.0;
  std::size_t triangle = 0;
};
ClosestPoint closestPoint(const TriangleMesh& mesh, const Eigen::Vector3d& p);

/// Unit normal of triangle i (from its winding).
Eigen::Vector3d triangleNormal(const TriangleMesh& mesh, std::size_t i);

/// Smooth shading normals at each triangle's corners (3 per triangle, in order; unit, on the
/// side of the triangle's own winding): the mean of the normals of the triangles around the
/// corner's position (vertices within 1 um are one) that meet this triangle's at less than
/// `crease_rad`, each weighted by its angle there (Thurmer and Wuthrich 1998: the result does
/// not depend on how the surface was cut into triangles), so curved surfaces shade smoothly and
/// sharp edges stay sharp.
std::vector<Eigen::Vector3f> cornerNormals(const TriangleMesh& mesh, double crease_rad);

/// Generalised winding number of p (van Oosterom-Strackee solid angles): about 1 inside a
/// closed outward mesh, 0 outside; overlapping closed shells add up, so > 0.5 means inside.
double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p);

}  // namespace pipescan::models
