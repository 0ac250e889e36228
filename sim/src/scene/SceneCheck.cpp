#include "SceneCheck.hpp"

#include <algorithm>

#include "pipescan/core/Error.hpp"

namespace pipescan::sim {
namespace {

using core::InputError;
using core::str;

// Tolerance of every contact test: parts meeting at a socket face touch, they do not overlap.
constexpr double kContactM = 0.002;

struct WorldObject {
  models::TriangleMesh mesh;  // in world coordinates
  Eigen::AlignedBox3d box;
};

WorldObject toWorld(const SceneObject& o) {
  WorldObject w{o.model->mesh, {}};
  w.mesh.transform(o.T_world_object.linear(), o.T_world_object.translation());
  const auto b = models::bounds(w.mesh);
  w.box = Eigen::AlignedBox3d(b.min, b.max);
  return w;
}

// Exact bounds of a capped cylinder: its end discs reach r sqrt(1 - d_i^2) along axis i.
Eigen::AlignedBox3d cylinderBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d d = (b - a).normalized();
  const Eigen::Vector3d reach = r * (1.0 - d.array().square()).max(0.0).sqrt().matrix();
  return Eigen::AlignedBox3d(a.cwiseMin(b) - reach, a.cwiseMax(b) + reach);
}

bool inside(const WorldObject& w, const Eigen::Vector3d& p) {
  return w.box.contains(p) && models::windingNumber(w.mesh, p) > 0.5;
}

// Points of `a` (a subsample, pulled 2 mm toward its centre) inside `b`.
bool overlaps(const WorldObject& a, const WorldObject& b) {
  Eigen::AlignedBox3d shrunk = a.box;
  shrunk.min().array() += kContactM;
  shrunk.max().array() -= kContactM;
  if (!shrunk.intersects(b.box)) return false;
  const Eigen::Vector3d c = a.box.center();
  const std::size_t step = std::max<std::size_t>(1, a.mesh.vertices.size() / 400);
  for (std::size_t i = 0; i < a.mesh.vertices.size(); i += step) {
    const Eigen::Vector3d v = a.mesh.vertices[i].cast<double>();
    const Eigen::Vector3d p = v + (c - v).normalized() * kContactM;
    if (inside(b, p)) return true;
  }
  return false;
}

// Closest distance between segments [p0, p1] and [q0, q1] (Ericson 5.1.9).
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  s = denom > 1e-12 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

}  // namespace

Eigen::AlignedBox3d Scene::structureBounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& o : objects) box.extend(toWorld(o).box);
  for (const auto& p : pipes) box.extend(cylinderBox(p.start_m, p.end_m, 0.5 * p.diameter_m));
  for (const auto& s : supports)
    box.extend(cylinderBox({s.position_m.x(), s.position_m.y(), 0.0},
                           {s.position_m.x(), s.position_m.y(), s.height_m}, 0.5 * s.diameter_m));
  return box;
}

void checkScene(const Scene& scene) {
  const std::string file = scene.file.string();
  const Eigen::Vector3d half = 0.5 * scene.tank.size_m;
  const Eigen::AlignedBox3d tank(Eigen::Vector3d(-half.x(), -half.y(), 0.0),
                                 Eigen::Vector3d(half.x(), half.y(), scene.tank.size_m.z()));
  auto checkInTank = [&](const Eigen::AlignedBox3d& box, const std::string& what, int line) {
    Eigen::AlignedBox3d grown = tank;
    grown.min().array() -= 1e-6;
    grown.max().array() += 1e-6;
    if (!grown.contains(box))
      throw InputError(str(what, " is outside the tank (x +-", half.x(), ", y +-", half.y(),
                           ", z 0 to ", scene.tank.size_m.z(), " m)"),
                       file, line);
  };

  std::vector<WorldObject> world;
  for (const auto& o : scene.objects) {
    world.push_back(toWorld(o));
    checkInTank(world.back().box, str("object '", o.id, "'"), o.line);
  }
  for (std::size_t i = 0; i < world.size(); ++i)
    for (std::size_t j = i + 1; j < world.size(); ++j)
      if (overlaps(world[i], world[j]) || overlaps(world[j], world[i]))
        throw InputError(
            str("object '", scene.objects[j].id, "' overlaps object '", scene.objects[i].id, "'"),
            file, scene.objects[j].line);

  auto axisThroughObjects = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const std::string& what, int line) {
    // Sample the axis (not its last 5 mm, which may sit on a socket face) every centimetre.
    const double length = (b - a).norm();
    const Eigen::Vector3d d = (b - a) / length;
    for (double s = 0.005; s <= length - 0.005; s += 0.01)
      for (std::size_t k = 0; k < world.size(); ++k)
        if (inside(world[k], a + s * d))
          throw InputError(str(what, " passes through object '", scene.objects[k].id, "'"), file,
                           line);
  };
  for (const auto& p : scene.pipes) {
    checkInTank(cylinderBox(p.start_m, p.end_m, 0.5 * p.diameter_m), str("pipe '", p.name, "'"),
                p.line);
    axisThroughObjects(p.start_m, p.end_m, str("pipe '", p.name, "'"), p.line);
  }
  for (std::size_t i = 0; i < scene.pipes.size(); ++i)
    for (std::size_t j = i + 1; j < scene.pipes.size(); ++j) {
      const auto &p = scene.pipes[i], &q = scene.pipes[j];
      const double d = segmentDistance(p.start_m, p.end_m, q.start_m, q.end_m);
      if (d < 0.5 * (p.diameter_m + q.diameter_m) - kContactM)
        throw InputError(str("pipe '", q.name, "' crosses pipe '", p.name, "'"), file, q.line);
    }
  for (const auto& s : scene.supports) {
    const Eigen::Vector3d base(s.position_m.x(), s.position_m.y(), 0.0);
    const Eigen::Vector3d top = base + Eigen::Vector3d(0, 0, s.height_m);
    checkInTank(cylinderBox(base, top, 0.5 * s.diameter_m), str("support '", s.name, "'"), s.line);
    axisThroughObjects(base, top, str("support '", s.name, "'"), s.line);
  }
}

}  // namespace pipescan::sim
