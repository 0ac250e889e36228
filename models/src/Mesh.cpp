#include "pipescan/models/Mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace pipescan::models {
namespace {

Eigen::Vector3d vertex(const TriangleMesh& mesh, std::uint32_t i) {
  return mesh.vertices[i].cast<double>();
}

// Ericson, Real-Time Collision Detection, 5.1.5: closest point on triangle abc to p.
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

void TriangleMesh::transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  for (auto& v : vertices) v = (R * v.cast<double>() + t).cast<float>();
}

void TriangleMesh::scale(double s) {
  for (auto& v : vertices) v = (v.cast<double>() * s).cast<float>();
}

Bounds bounds(const TriangleMesh& mesh) {
  Bounds b;
  if (mesh.vertices.empty()) return b;
  b.min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  b.max = -b.min;
  for (const auto& v : mesh.vertices) {
    b.min = b.min.cwiseMin(v.cast<double>());
    b.max = b.max.cwiseMax(v.cast<double>());
  }
  return b;
}

MeshReport analyze(const TriangleMesh& mesh) {
  MeshReport r;
  r.vertices = mesh.vertices.size();
  r.triangles = mesh.triangles.size();
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) ++r.non_finite_vertices;

  // Directed edge (a -> b) counts; an undirected edge is fine when it is used once each way.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 3);
  auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t{a} << 32) | b; };
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = vertex(mesh, t[0]), b = vertex(mesh, t[1]), c = vertex(mesh, t[2]);
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    if (repeated || !(area > 0.0)) ++r.degenerate_triangles;
    r.area_m2 += std::isfinite(area) ? area : 0.0;
    r.signed_volume_m3 += a.dot(b.cross(c)) / 6.0;
    if (repeated) continue;  // its edges would pair with each other and fake a closed surface
    for (int k = 0; k < 3; ++k) ++directed[key(t[k], t[(k + 1) % 3])];
  }
  for (const auto& [k, count] : directed) {
    const auto a = static_cast<std::uint32_t>(k >> 32), b = static_cast<std::uint32_t>(k);
    const auto it = directed.find(key(b, a));
    const int reverse = it == directed.end() ? 0 : it->second;
    // Each undirected edge is visited twice (once per direction present); count it once.
    if (reverse > 0 && a > b) continue;
    const int uses = count + reverse;
    if (uses == 1)
      ++r.boundary_edges;
    else if (uses > 2)
      ++r.non_manifold_edges;
    else if (count == 2)
      ++r.misoriented_edges;  // two triangles with the same direction
  }
  return r;
}

ClosestPoint closestPoint(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  ClosestPoint best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d q =
        closestOnTriangle(p, vertex(mesh, t[0]), vertex(mesh, t[1]), vertex(mesh, t[2]));
    const double d = (q - p).norm();
    if (d < best.distance) best = {q, d, i};
  }
  return best;
}

Eigen::Vector3d triangleNormal(const TriangleMesh& mesh, std::size_t i) {
  const auto& t = mesh.triangles[i];
  const Eigen::Vector3d a = vertex(mesh, t[0]), b = vertex(mesh, t[1]), c = vertex(mesh, t[2]);
  return (b - a).cross(c - a).normalized();
}

double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = vertex(mesh, t[0]) - p, b = vertex(mesh, t[1]) - p,
                          c = vertex(mesh, t[2]) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * M_PI);
}

std::vector<Eigen::Vector3f> cornerNormals(const TriangleMesh& mesh, double crease_rad) {
  const std::size_t n = mesh.triangles.size();
  // Vertices at one position (to 1 um) are one corner: STL and split meshes repeat them.
  struct KeyHash {
    std::size_t operator()(const Eigen::Vector3i& k) const {
      return (static_cast<std::size_t>(k.x()) * 73856093u) ^
             (static_cast<std::size_t>(k.y()) * 19349663u) ^
             (static_cast<std::size_t>(k.z()) * 83492791u);
    }
  };
  std::unordered_map<Eigen::Vector3i, std::uint32_t, KeyHash> welded;
  std::vector<std::uint32_t> position_of(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3i key = (mesh.vertices[i].cast<double>() * 1e6).array().round().cast<int>();
    position_of[i] = welded.emplace(key, static_cast<std::uint32_t>(welded.size())).first->second;
  }
  // Each position's triangles, and each triangle's unit normal and angle at each corner.
  std::vector<std::vector<std::uint32_t>> around(welded.size());
  std::vector<Eigen::Vector3d> unit(n);
  std::vector<std::array<double, 3>> angle(n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d p[3] = {vertex(mesh, tri[0]), vertex(mesh, tri[1]), vertex(mesh, tri[2])};
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double norm = cross.norm();
    unit[t] = norm > 0.0 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      angle[t][k] = std::atan2(a.cross(b).norm(), a.dot(b));
    }
    for (const std::uint32_t v : tri)
      around[position_of[v]].push_back(static_cast<std::uint32_t>(t));
  }
  const double cos_crease = std::cos(crease_rad);
  std::vector<Eigen::Vector3f> out(3 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const std::uint32_t position = position_of[mesh.triangles[t][k]];
      for (const std::uint32_t other : around[position]) {
        if (unit[other].dot(unit[t]) < cos_crease) continue;
        for (int m = 0; m < 3; ++m)  // its angle at this corner
          if (position_of[mesh.triangles[other][m]] == position)
            sum += angle[other][m] * unit[other];
      }
      const double norm = sum.norm();
      out[3 * t + k] = (norm > 0.0 ? Eigen::Vector3d(sum / norm) : unit[t]).cast<float>();
    }
  return out;
}

}  // namespace pipescan::models
