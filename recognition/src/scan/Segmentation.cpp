#include "pipescan/recognition/scan/Segmentation.hpp"

#include <pcl/common/distances.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "../PclCloud.hpp"
#include "PipeSteps.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Median.hpp"

namespace pipescan::recognition {
namespace {

// An extremity and the direction pointing out of the pipe there.
Eigen::Vector3f outward(const Pipe& p, int end) {
  return end == 1 ? p.direction : -p.direction;
}

float along(const Pipe& p, const Eigen::Vector3f& q) {
  return p.direction.dot(q - p.point);
}

int nearestEnd(const Pipe& p, const Eigen::Vector3f& q) {
  return (q - p.ends[0]).squaredNorm() <= (q - p.ends[1]).squaredNorm() ? 0 : 1;
}

using pipes::kSliceM;  // the socket walk's slices along the pipe

using core::upperMedian;

// Where a pipe's own surface lies (distance from its axis minus its radius) at a depth into it
// from one end.
struct OwnSurface {
  float intercept = 0, slope = 0;
  float at(float depth) const { return intercept + slope * depth; }
};

// From the inliers deeper than the socket search, as (depth, residual): a line through the 1 cm
// slices' medians from socket_search_m to socket_reference_m beyond it, no nearer the other end
// than socket_search_m (its socket); with fewer than four such slices, the median of them all.
OwnSurface ownSurface(std::vector<std::pair<float, float>> far, float length,
                      const SegmentationConfig& config) {
  std::sort(far.begin(), far.end());
  const float to = std::min(static_cast<float>(config.socket_search_m + config.socket_reference_m),
                            length - static_cast<float>(config.socket_search_m));
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  int slices = 0;
  for (std::size_t a = 0; a < far.size() && far[a].first < to;) {
    std::size_t b = a;
    std::vector<float> r;
    while (b < far.size() && far[b].first < far[a].first + kSliceM) r.push_back(far[b++].second);
    if (r.size() >= 10) {
      const Eigen::Vector2d x(1.0, 0.5 * (far[a].first + far[b - 1].first));
      normal += x * x.transpose();
      rhs += x * upperMedian(r);
      ++slices;
    }
    a = b;
  }
  if (config.socket_reference_m <= 0 || slices < 4) {
    std::vector<float> all;
    for (const auto& f : far) all.push_back(f.second);
    return {upperMedian(all), 0};
  }
  const Eigen::Vector2d line = normal.ldlt().solve(rhs);
  return {static_cast<float>(line[0]), static_cast<float>(line[1])};
}

// A pipe pair's intersection (line 21) with the pipes and their ends that it joins.
struct PairIntersection {
  Connection connection;
  int a, b;
};

struct Location {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int count = 0;
  std::set<int> pipes;
  std::set<std::pair<int, int>> ends;  // (pipe, end) joined here
  int collinear = 0, orthogonal = 0;
  Eigen::Vector3f position() const { return sum / static_cast<float>(count); }
};

// Line 16, ComputeIntersectionLocations: the pairwise intersections clustered (single
// linkage within cluster_distance_m), one location per cluster at their centroid.
std::vector<Location> intersectionLocations(const std::vector<PairIntersection>& cp,
                                            const SegmentationConfig& config) {
  std::vector<int> cluster(cp.size(), -1);
  int clusters = 0;
  const float reach = static_cast<float>(config.cluster_distance_m);
  for (std::size_t i = 0; i < cp.size(); ++i) {
    if (cluster[i] >= 0) continue;
    cluster[i] = clusters;
    std::vector<std::size_t> stack = {i};
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      for (std::size_t j = 0; j < cp.size(); ++j)
        if (cluster[j] < 0 &&
            (cp[j].connection.intersection - cp[k].connection.intersection).norm() < reach) {
          cluster[j] = clusters;
          stack.push_back(j);
        }
    }
    ++clusters;
  }
  std::vector<Location> out(clusters);
  for (std::size_t i = 0; i < cp.size(); ++i) {
    Location& l = out[cluster[i]];
    l.sum += cp[i].connection.intersection;
    ++l.count;
    l.pipes.insert(cp[i].a);
    l.pipes.insert(cp[i].b);
    l.ends.insert({cp[i].a, cp[i].connection.end_a});
    l.ends.insert({cp[i].b, cp[i].connection.end_b});
    ++(cp[i].connection.collinear ? l.collinear : l.orthogonal);
  }
  return out;
}

// Table 4 counts the pipes an object joins, and a port joins one: the connected pipes as
// directions out of the object, the longest first (a real pipe rather than a fitting's piece
// beside it), those within port_angle_rad of a port taken as that port.
std::vector<Eigen::Vector3f> portDirections(const std::vector<Pipe>& pipes,
                                            const ObjectCandidate& c,
                                            const SegmentationConfig& config) {
  std::vector<int> order = c.pipes;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return pipes[a].length() > pipes[b].length(); });
  std::vector<Eigen::Vector3f> ports;
  const float same = std::cos(static_cast<float>(config.port_angle_rad));
  for (int p : order) {
    const Pipe& pipe = pipes[p];
    const float offset =
        along(pipe, 0.5f * (pipe.ends[0] + pipe.ends[1])) - along(pipe, c.position);
    if (std::abs(offset) < config.port_min_offset_m) continue;
    const Eigen::Vector3f out = offset > 0 ? pipe.direction : Eigen::Vector3f(-pipe.direction);
    if (std::none_of(ports.begin(), ports.end(),
                     [&](const Eigen::Vector3f& q) { return q.dot(out) > same; }))
      ports.push_back(out);
  }
  return ports;
}

}  // namespace

std::optional<Connection> connected(const Pipe& a, const Pipe& b,
                                    const SegmentationConfig& config) {
  const float cosine = std::abs(a.direction.dot(b.direction));
  const auto tau = static_cast<float>(config.end_distance_m);
  Connection c;
  if (cosine > std::cos(config.parallel_angle_rad)) {
    // Parallel axes have no intersection: they are coplanar when they are one line, and the
    // object sits in the gap between the facing extremities.
    if (axisDistance(a, b.point) > config.line_distance_m ||
        axisDistance(b, a.point) > config.line_distance_m)
      return std::nullopt;
    const float b0 = std::min(along(a, b.ends[0]), along(a, b.ends[1]));
    const float b1 = std::max(along(a, b.ends[0]), along(a, b.ends[1]));
    const float a0 = along(a, a.ends[0]), a1 = along(a, a.ends[1]);
    if (b0 < a1 && a0 < b1) return std::nullopt;  // overlapping: one pipe, not two
    c.end_a = b0 >= a1 ? 1 : 0;
    c.end_b = nearestEnd(b, a.ends[c.end_a]);
    c.intersection = 0.5f * (a.ends[c.end_a] + b.ends[c.end_b]);
    c.collinear = true;
    c.continued = (a.ends[c.end_a] - b.ends[c.end_b]).norm() < config.min_gap_m;
    if ((c.intersection - a.ends[c.end_a]).norm() >= tau) return std::nullopt;
    return c;
  }
  // Only collinear and orthogonal ports exist (Table 4): an oblique pair joins no object.
  if (cosine > std::sin(config.orthogonal_angle_rad)) return std::nullopt;
  Eigen::VectorXf line_a(6), line_b(6);
  line_a << a.point, a.direction;
  line_b << b.point, b.direction;
  Eigen::Vector4f ci, cj;
  pcl::lineToLineSegment(line_a, line_b, ci, cj);          // line 2
  const float d = (ci - cj).head<3>().norm();              // line 3
  c.intersection = 0.5f * (ci + cj).head<3>();             // line 4
  if (!(d < config.line_distance_m)) return std::nullopt;  // line 9 (coplanar?)
  c.end_a = nearestEnd(a, c.intersection);  // lines 5-8, 10-13: one extremity of each near it
  c.end_b = nearestEnd(b, c.intersection);
  if ((c.intersection - a.ends[c.end_a]).norm() >= tau ||
      (c.intersection - b.ends[c.end_b]).norm() >= tau)
    return std::nullopt;
  return c;
}

namespace {

// Lines 19-22: every pipe pair checked once (Connected); the intersections' locations, and the
// pipe ends where a pipe goes on collinear (no object there).
std::vector<Location> intersections(const std::vector<Pipe>& pipes,
                                    const SegmentationConfig& config,
                                    std::set<std::pair<int, int>>& continued) {
  std::vector<PairIntersection> cp;
  for (std::size_t i = 0; i < pipes.size(); ++i)
    for (std::size_t j = i + 1; j < pipes.size(); ++j)
      if (const auto c = connected(pipes[i], pipes[j], config)) {
        if (c->continued) {
          continued.insert({static_cast<int>(i), c->end_a});
          continued.insert({static_cast<int>(j), c->end_b});
        } else {
          cp.push_back({*c, static_cast<int>(i), static_cast<int>(j)});
        }
      }
  return intersectionLocations(cp, config);
}

// Line 23, ComputeExtremityLocations: a pipe end that joins no intersection either enters an
// object found there already (whose location lies on the pipe's axis: every port's axis passes
// through the object's origin), or holds an object of its own when enough free points lie
// beyond it; the object's origin is then on the pipe's axis, as far out as the points' mean.
void extremityLocations(const Points& points, const std::vector<std::size_t>& free_points,
                        const std::vector<Pipe>& pipes,
                        const std::set<std::pair<int, int>>& continued,
                        const SegmentationConfig& config, std::vector<Location>& locations) {
  const auto tau = static_cast<float>(config.end_distance_m);
  const auto radius2 = static_cast<float>(config.crop_radius_m * config.crop_radius_m);
  for (std::size_t p = 0; p < pipes.size(); ++p)
    for (int end = 0; end < 2; ++end) {
      const std::pair<int, int> key{static_cast<int>(p), end};
      const Eigen::Vector3f e = pipes[p].ends[end], out = outward(pipes[p], end);
      bool joined = false;
      for (Location& l : locations) {
        if (l.ends.count(key)) {
          joined = true;
          break;
        }
        const Eigen::Vector3f at = l.position();
        if ((at - e).norm() < tau && out.dot(at - e) > -config.line_distance_m &&
            axisDistance(pipes[p], at) < config.line_distance_m) {
          l.ends.insert(key);
          l.pipes.insert(key.first);
          joined = true;
          break;
        }
      }
      if (joined || continued.count(key)) continue;
      double sum = 0;
      int count = 0, claimed = 0;
      for (std::size_t i : free_points) {
        const Eigen::Vector3f d = points[i] - e;
        const float t = out.dot(d);
        if (t < -0.02f || t > config.end_search_m) continue;
        if ((d - t * out).squaredNorm() > radius2) continue;
        sum += t;
        ++count;
        claimed += std::any_of(locations.begin(), locations.end(), [&](const Location& l) {
          return (points[i] - l.position()).squaredNorm() < radius2;
        });
      }
      // Mostly the crop of an object found already: the end of a short pipe beside it.
      if (count < config.min_object_points || 2 * claimed > count) continue;
      const float t = std::clamp(static_cast<float>(sum / count), 0.0f,
                                 static_cast<float>(config.end_search_m));
      // The points beyond this end are an object found already (the end of a short pipe next
      // to it, or of a fitting's part taken for a pipe): no second candidate.
      const Eigen::Vector3f at = e + t * out;
      if (std::any_of(locations.begin(), locations.end(), [&](const Location& l) {
            return (l.position() - at).norm() < config.min_separation_m;
          }))
        continue;
      Location l;
      l.sum = e + t * out;
      l.count = 1;
      l.pipes.insert(key.first);
      l.ends.insert(key);
      locations.push_back(l);
    }
}

// Each location as a candidate: its ports and their connectivity group (Table 4).
std::vector<ObjectCandidate> candidatesAt(const std::vector<Location>& locations,
                                          std::size_t at_intersections,
                                          const std::vector<Pipe>& pipes,
                                          const SegmentationConfig& config) {
  std::vector<ObjectCandidate> out(locations.size());
  for (std::size_t k = 0; k < locations.size(); ++k) {
    ObjectCandidate& c = out[k];
    c.position = locations[k].position();
    c.at_intersection = k < at_intersections;
    c.pipes.assign(locations[k].pipes.begin(), locations[k].pipes.end());
    const std::vector<Eigen::Vector3f> ports = portDirections(pipes, c, config);
    c.ports = static_cast<int>(ports.size());
    for (std::size_t i = 0; i < ports.size(); ++i)
      for (std::size_t j = i + 1; j < ports.size(); ++j) {
        const float cosine = ports[i].dot(ports[j]);
        if (cosine < -std::cos(config.parallel_angle_rad))
          ++c.collinear_pairs;
        else if (std::abs(cosine) < std::sin(config.orthogonal_angle_rad))
          ++c.orthogonal_pairs;
      }
    c.group = core::connectivityGroup(c.ports, c.collinear_pairs > 0);
  }
  return out;
}

// The fittings' sockets (38.5 mm against the pipe's 32 mm) are cylinders of about the pipe's
// radius too, and RANSAC's band takes them into the pipe: walking from the joined end into the
// pipe, the inliers stay the object's while they stand proud of the pipe's own surface.
std::vector<std::vector<std::size_t>> socketPoints(const Points& points,
                                                   const std::vector<Location>& locations,
                                                   const std::vector<Pipe>& pipes,
                                                   const SegmentationConfig& config) {
  std::vector<std::vector<std::size_t>> given_back(locations.size());
  for (std::size_t k = 0; k < locations.size(); ++k)
    for (const auto& [p, end] : locations[k].ends) {
      const Pipe& pipe = pipes[p];
      const Eigen::Vector3f e = pipe.ends[end], o = outward(pipe, end);
      std::vector<std::pair<float, float>> depth_residual;  // (depth into the pipe, residual)
      std::vector<std::pair<float, float>> far;
      for (std::size_t i : pipe.inliers) {
        const Eigen::Vector3f d = points[i] - e;
        const float depth = -o.dot(d);
        const float residual = axisDistance(pipe, points[i]) - pipe.radius;
        if (depth > config.socket_search_m)
          far.push_back({depth, residual});
        else
          depth_residual.push_back({depth, residual});
      }
      if (far.size() < 20) continue;  // too short a pipe to know its own surface
      const OwnSurface own = ownSurface(far, pipe.length(), config);
      std::sort(depth_residual.begin(), depth_residual.end());
      float socket_end = 0;
      for (std::size_t a = 0; a < depth_residual.size();) {
        std::size_t b = a;
        std::vector<float> r;
        while (b < depth_residual.size() &&
               depth_residual[b].first < depth_residual[a].first + kSliceM)
          r.push_back(depth_residual[b++].second);
        const float middle = 0.5f * (depth_residual[a].first + depth_residual[b - 1].first);
        if (upperMedian(r) < own.at(middle) + config.socket_step_m) break;
        socket_end = depth_residual[b - 1].first;
        a = b;
      }
      if (socket_end <= 0) continue;
      for (std::size_t i : pipe.inliers)
        if (-o.dot(points[i] - e) <= socket_end) given_back[k].push_back(i);
    }
  return given_back;
}

// Lines 25-27, CropObject: the free points within the crop radius, each given to its nearest
// candidate (so a neighbour's points stay out).
std::vector<std::vector<std::size_t>> nearestCandidate(const Points& points,
                                                       const std::vector<std::size_t>& free_points,
                                                       const std::vector<ObjectCandidate>& out,
                                                       float radius2) {
  std::vector<std::vector<std::size_t>> owned(out.size());
  for (std::size_t i : free_points) {
    int best = -1;
    float best2 = radius2;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const float d2 = (points[i] - out[k].position).squaredNorm();
      if (d2 < best2) {
        best2 = d2;
        best = static_cast<int>(k);
      }
    }
    if (best >= 0) owned[best].push_back(i);
  }
  return owned;
}

// ... then only the surfaces (Euclidean clusters) that reach the object's location: a crop
// radius that suits the largest object holds other things too.
void cropSurfaces(const Points& points, const std::vector<std::vector<std::size_t>>& owned,
                  const SegmentationConfig& config, std::vector<ObjectCandidate>& out) {
  const auto reach2 = static_cast<float>(config.reach_m * config.reach_m);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const auto& mine = owned[k];
    if (mine.empty()) continue;
    Points crop_points;
    for (std::size_t i : mine) crop_points.push_back(points[i]);
    const auto cloud = pclcloud::toPcl(crop_points);
    // The surfaces are found on a voxel copy (a radius search among the scan's dense points
    // returns hundreds of neighbours; among 1 cm voxels a few tens), and each point takes the
    // surface of its nearest voxel.
    const auto voxels = pclcloud::voxelGrid(cloud, config.cluster_voxel_m);
    auto tree = std::make_shared<pclcloud::SerialKdTree>();
    tree->setInputCloud(voxels);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
    ece.setClusterTolerance(config.cluster_tolerance_m);
    ece.setMinClusterSize(1);
    ece.setMaxClusterSize(std::numeric_limits<int>::max());
    ece.setSearchMethod(tree);
    ece.setInputCloud(voxels);
    std::vector<pcl::PointIndices> clusters;
    ece.extract(clusters);
    std::vector<int> cluster_of(voxels->size(), -1);
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int i : clusters[c].indices) cluster_of[i] = static_cast<int>(c);
    std::vector<int> point_cluster(mine.size(), -1);
    std::vector<char> reaches(clusters.size(), 0);
    std::vector<int> nearest(1);
    std::vector<float> distance2(1);
    for (std::size_t i = 0; i < mine.size(); ++i) {
      if (tree->nearestKSearch((*cloud)[i], 1, nearest, distance2) < 1) continue;
      point_cluster[i] = cluster_of[nearest[0]];
      if (point_cluster[i] >= 0 && (points[mine[i]] - out[k].position).squaredNorm() < reach2)
        reaches[point_cluster[i]] = 1;
    }
    for (std::size_t i = 0; i < mine.size(); ++i)
      if (point_cluster[i] >= 0 && reaches[point_cluster[i]]) out[k].crop.push_back(mine[i]);
    std::sort(out[k].crop.begin(), out[k].crop.end());
    out[k].crop.erase(std::unique(out[k].crop.begin(), out[k].crop.end()), out[k].crop.end());
  }
}

}  // namespace

std::vector<ObjectCandidate> segmentObjects(const Points& points,
                                            const std::vector<std::size_t>& remaining,
                                            const std::vector<Pipe>& pipes,
                                            const SegmentationConfig& config) {
  std::set<std::pair<int, int>> continued;  // (pipe, end) where the pipe goes on
  std::vector<Location> locations = intersections(pipes, config, continued);
  const std::size_t at_intersections = locations.size();
  // The points that can be objects: on no plane and no pipe.
  std::vector<char> pipe_point(points.size(), 0);
  for (const Pipe& p : pipes)
    for (std::size_t i : p.inliers) pipe_point[i] = 1;
  std::vector<std::size_t> free_points;
  for (std::size_t i : remaining)
    if (!pipe_point[i]) free_points.push_back(i);
  extremityLocations(points, free_points, pipes, continued, config, locations);
  std::vector<ObjectCandidate> out = candidatesAt(locations, at_intersections, pipes, config);
  const auto given_back = socketPoints(points, locations, pipes, config);
  const auto radius2 = static_cast<float>(config.crop_radius_m * config.crop_radius_m);
  std::vector<std::vector<std::size_t>> owned = nearestCandidate(points, free_points, out, radius2);
  for (std::size_t k = 0; k < out.size(); ++k)
    owned[k].insert(owned[k].end(), given_back[k].begin(), given_back[k].end());
  cropSurfaces(points, owned, config, out);
  return out;
}

}  // namespace pipescan::recognition
