#pragma once
// Synthetic clouds with known answers for the scan pipeline's tests: cylinders, blocks, pipes.
#include <Eigen/Core>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "pipescan/recognition/scan/Pipes.hpp"

namespace pipescan::test {

// The half of a cylinder (radius r, axis from a to b) that faces the sensor at the origin,
// sampled every `step` m, with Gaussian noise sigma per axis.
inline void addCylinder(recognition::Points& out, const Eigen::Vector3f& a,
                        const Eigen::Vector3f& b, float r, float step, float sigma,
                        std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, sigma);
  const Eigen::Vector3f axis = (b - a).normalized();
  const Eigen::Vector3f to_sensor = -(0.5f * (a + b));
  const Eigen::Vector3f u = (to_sensor - to_sensor.dot(axis) * axis).normalized();
  const Eigen::Vector3f v = axis.cross(u);
  const float length = (b - a).norm();
  for (float t = 0; t <= length; t += step)
    for (float phi = -1.4f; phi <= 1.4f; phi += step / r) {
      const Eigen::Vector3f p = a + t * axis + r * (std::cos(phi) * u + std::sin(phi) * v);
      out.emplace_back(p.x() + noise(rng), p.y() + noise(rng), p.z() + noise(rng));
    }
}

// A pipe's extent along x, its lower end first.
inline std::pair<float, float> xSpan(const recognition::Pipe& p) {
  return std::minmax(p.ends[0].x(), p.ends[1].x());
}

inline recognition::Pipe pipeBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  recognition::Pipe p;
  p.direction = (b - a).normalized();
  p.point = 0.5f * (a + b);
  p.radius = 0.032f;
  p.ends = {a, b};
  return p;
}

// Object points: a 6 x 6 x 6 cm block of points at `at`, every 5 mm.
inline void addBlock(recognition::Points& points, std::vector<std::size_t>& indices,
                     const Eigen::Vector3f& at) {
  for (float x = -0.03f; x <= 0.03f; x += 0.005f)
    for (float y = -0.03f; y <= 0.03f; y += 0.005f)
      for (float z = -0.03f; z <= 0.03f; z += 0.005f) {
        indices.push_back(points.size());
        points.push_back(at + Eigen::Vector3f(x, y, z));
      }
}

// Points on a surface of revolution about the x axis at (0, 0, 3), its radius `radius(x)`,
// facing the sensor at the origin, every 4 mm along x from x0 to x1, with radial Gaussian
// noise; all of them the inliers of one merged pipe along that axis.
template <typename Radius>
recognition::Pipe noisyRevolution(recognition::Points& points, float x0, float x1, Radius radius,
                                  float sigma, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, sigma);
  recognition::Pipe merged = pipeBetween({x0, 0, 3}, {x1, 0, 3});
  for (float x = x0; x <= x1; x += 0.004f)
    for (float phi = -1.2f; phi <= 1.2f; phi += 0.1f) {
      const float r = radius(x) + noise(rng);
      merged.inliers.push_back(points.size());
      points.emplace_back(x, r * std::sin(phi), 3.0f - r * std::cos(phi));
    }
  return merged;
}

}  // namespace pipescan::test
