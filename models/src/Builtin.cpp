#include "pipescan/models/Builtin.hpp"

#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/models/Primitives.hpp"

// The six objects of Table 1 built from primitives. Every dimension below is in millimetres
// (converted once by mm()); the model frame has its origin where the port axes meet (the
// object position that Algorithm 2 estimates from pipe intersections), the collinear run
// along x, Z up. Shells of one object overlap (no boolean union): each is closed and
// outward, and a ray from outside always meets the outer surface first.

namespace pipescan::models {
namespace {

constexpr double kPipeRadiusMm = 32.0;    // 64 mm pipe
constexpr double kSocketRadiusMm = 38.5;  // 77 mm socket (Elbow and R-Tee thickness)

double mm(double v) {
  return v * 1e-3;
}
Eigen::Vector3d mm(double x, double y, double z) {
  return Eigen::Vector3d(x, y, z) * 1e-3;
}

struct Builder {
  double chord;
  Model model;

  void add(const TriangleMesh& part) { model.mesh.append(part); }
  void revolveMm(const std::vector<Eigen::Vector2d>& points_mm, const Eigen::Vector3d& origin_mm,
                 const Eigen::Vector3d& axis) {
    Profile p;
    for (const auto& q : points_mm) p.to(mm(q.x()), mm(q.y()));
    add(revolve(p, origin_mm * 1e-3, axis, chord));
  }
  void boxMm(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    add(box(lo * 1e-3, hi * 1e-3));
  }
  void port(const std::string& name, const Eigen::Vector3d& position_mm,
            const Eigen::Vector3d& axis) {
    model.ports.push_back({name, position_mm * 1e-3, axis, kPipeDiameter()});
  }
  static double kPipeDiameter() { return mm(2 * kPipeRadiusMm); }
};

// Valve run along x: sockets at both ends, union nuts, and a ball body of radius `ball_r`
// joined where the sphere's radius equals the neck radius. One revolved profile.
Profile ballRun(double half_length, double nut_from, double nut_to, double ball_r, double chord) {
  const double neck_r = 42.0, nut_r = 45.0;
  const double neck_x = std::sqrt(ball_r * ball_r - neck_r * neck_r);
  Profile p;
  auto to = [&](double a, double r) { p.to(mm(a), mm(r)); };
  to(-half_length, 0);
  to(-half_length, kSocketRadiusMm);
  to(-nut_to, kSocketRadiusMm);
  to(-nut_to, nut_r);
  to(-nut_from, nut_r);
  to(-nut_from, neck_r);
  to(-neck_x, neck_r);
  p.arc(0.0, 0.0, mm(ball_r), std::atan2(neck_r, neck_x), chord);
  to(nut_from, neck_r);
  to(nut_from, nut_r);
  to(nut_to, nut_r);
  to(nut_to, kSocketRadiusMm);
  to(half_length, kSocketRadiusMm);
  to(half_length, 0);
  return p;
}

// Stem, hub and lever on top of a ball body.
void leverOnTop(Builder& b, double stem_from, double hub_from, double top, double lever_x0,
                double lever_x1, double lever_half_width, double lever_thickness) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  b.revolveMm({{stem_from, 0}, {stem_from, 11}, {hub_from, 11}, {hub_from, 0}}, {0, 0, 0}, z);
  b.revolveMm({{hub_from, 0}, {hub_from, 18}, {top, 18}, {top, 0}}, {0, 0, 0}, z);
  b.boxMm({lever_x0, -lever_half_width, top - lever_thickness}, {lever_x1, lever_half_width, top});
}

// Ball-Valve, 198 x 160 x 120: x = run (198), y = ball diameter (120), z = ball + lever (160).
void ballValve(Builder& b) {
  b.add(revolve(ballRun(99.0, 46.0, 64.0, 60.0, b.chord), Eigen::Vector3d::Zero(),
                Eigen::Vector3d::UnitX(), b.chord));
  leverOnTop(b, 40.0, 76.0, 100.0, -40.0, 95.0, 14.0, 12.0);
  b.port("a", {-99, 0, 0}, -Eigen::Vector3d::UnitX());
  b.port("b", {99, 0, 0}, Eigen::Vector3d::UnitX());
}

// Elbow, 122.5 x 122.5 x 77: ports along +x and +y, a torus bend between two sockets.
void elbow(Builder& b) {
  const double face = 84.0;  // 84 + 38.5 = 122.5
  b.revolveMm({{38, 0}, {38, kSocketRadiusMm}, {face, kSocketRadiusMm}, {face, 0}}, {0, 0, 0},
              Eigen::Vector3d::UnitX());
  b.revolveMm({{38, 0}, {38, kSocketRadiusMm}, {face, kSocketRadiusMm}, {face, 0}}, {0, 0, 0},
              Eigen::Vector3d::UnitY());
  b.add(torusBend(mm(40, 40, 0), -Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX(), mm(40),
                  mm(35), M_PI / 2, b.chord));
  b.port("a", {face, 0, 0}, Eigen::Vector3d::UnitX());
  b.port("b", {0, face, 0}, Eigen::Vector3d::UnitY());
}

// R-Tee, 168 (x, run) x 122.5 (y, branch) x 77 (z): sockets on a thinner body.
void rTee(Builder& b) {
  const double face = 84.0, body_r = 35.0, shoulder = 40.0;
  b.revolveMm({{-face, 0},
               {-face, kSocketRadiusMm},
               {-shoulder, kSocketRadiusMm},
               {-shoulder, body_r},
               {shoulder, body_r},
               {shoulder, kSocketRadiusMm},
               {face, kSocketRadiusMm},
               {face, 0}},
              {0, 0, 0}, Eigen::Vector3d::UnitX());
  b.revolveMm({{0, 0},
               {0, body_r},
               {shoulder, body_r},
               {shoulder, kSocketRadiusMm},
               {face, kSocketRadiusMm},
               {face, 0}},
              {0, 0, 0}, Eigen::Vector3d::UnitY());
  b.port("a", {-face, 0, 0}, -Eigen::Vector3d::UnitX());
  b.port("b", {face, 0, 0}, Eigen::Vector3d::UnitX());
  b.port("c", {0, face, 0}, Eigen::Vector3d::UnitY());
}

// R-Socket, 88 (x) x 75 x 75: a 64 mm socket reducing through a conical step to a 50 mm spigot.
// Origin at the box centre (one port: no axes meet).
void rSocket(Builder& b) {
  b.revolveMm({{-44, 0}, {-44, 25}, {-10, 25}, {2, 37.5}, {44, 37.5}, {44, 0}}, {0, 0, 0},
              Eigen::Vector3d::UnitX());
  b.port("a", {44, 0, 0}, Eigen::Vector3d::UnitX());
}

// Butterfly-Valve, 243 (x, run) x 121 (y, flange diameter) x 287.5 (z, flange to handle top):
// wafer body between two flanges with flange-adapter sockets, a neck to the disc's gear box,
// and a large lever handle.
void butterflyValve(Builder& b) {
  const double half = 121.5, flange_r = 60.5;
  b.revolveMm({{-half, 0},
               {-half, kSocketRadiusMm},
               {-40, kSocketRadiusMm},
               {-40, flange_r},
               {-26, flange_r},
               {-26, 56},
               {26, 56},
               {26, flange_r},
               {40, flange_r},
               {40, kSocketRadiusMm},
               {half, kSocketRadiusMm},
               {half, 0}},
              {0, 0, 0}, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  b.revolveMm({{45, 0}, {45, 18}, {155, 18}, {155, 0}}, {0, 0, 0}, z);    // neck
  b.boxMm({-45, -35, 150}, {45, 35, 200});                                // gear box
  b.revolveMm({{195, 0}, {195, 20}, {227, 20}, {227, 0}}, {0, 0, 0}, z);  // handle hub
  b.boxMm({-40, -16, 210}, {115, 16, 227});                               // handle
  b.port("a", {-half, 0, 0}, -Eigen::Vector3d::UnitX());
  b.port("b", {half, 0, 0}, Eigen::Vector3d::UnitX());
}

// 3-Way-Ball-Valve, 240 (x, run) x 160 (y, ball to branch socket) x 172 (z, ball + lever).
void threeWayBallValve(Builder& b) {
  b.add(revolve(ballRun(120.0, 58.0, 80.0, 60.0, b.chord), Eigen::Vector3d::Zero(),
                Eigen::Vector3d::UnitX(), b.chord));
  b.revolveMm({{20, 0},
               {20, 42},
               {56, 42},
               {56, 45},
               {76, 45},
               {76, kSocketRadiusMm},
               {100, kSocketRadiusMm},
               {100, 0}},
              {0, 0, 0}, Eigen::Vector3d::UnitY());
  leverOnTop(b, 40.0, 84.0, 112.0, -100.0, 100.0, 14.0, 12.0);
  b.port("a", {-120, 0, 0}, -Eigen::Vector3d::UnitX());
  b.port("b", {120, 0, 0}, Eigen::Vector3d::UnitX());
  b.port("c", {0, 100, 0}, Eigen::Vector3d::UnitY());
}

}  // namespace

const std::vector<BuiltinInfo>& builtinModels() {
  static const std::vector<BuiltinInfo> models = {
      {kBallValve, "ball-valve", "Ball-Valve", {198, 160, 120}},
      {kElbow, "elbow", "Elbow", {122.5, 122.5, 77}},
      {kRTee, "r-tee", "R-Tee", {122.5, 168, 77}},
      {kRSocket, "r-socket", "R-Socket", {88, 75, 75}},
      {kButterflyValve, "butterfly-valve", "Butterfly-Valve", {287.5, 243, 121}},
      {kThreeWayBallValve, "3-way-ball-valve", "3-Way-Ball-Valve", {240, 160, 172}},
  };
  return models;
}

std::optional<BuiltinInfo> findBuiltin(const std::string& slug) {
  for (const auto& m : builtinModels())
    if (slug == m.slug) return m;
  return std::nullopt;
}

std::optional<BuiltinInfo> findBuiltin(int class_id) {
  for (const auto& m : builtinModels())
    if (class_id == m.class_id) return m;
  return std::nullopt;
}

Model buildBuiltin(int class_id, double max_chord_error_m) {
  const auto info = findBuiltin(class_id);
  PIPESCAN_CHECK(info.has_value());
  Builder b{max_chord_error_m, {}};
  b.model.class_id = info->class_id;
  b.model.slug = info->slug;
  b.model.name = info->name;
  switch (class_id) {
    case kBallValve:
      ballValve(b);
      break;
    case kElbow:
      elbow(b);
      break;
    case kRTee:
      rTee(b);
      break;
    case kRSocket:
      rSocket(b);
      break;
    case kButterflyValve:
      butterflyValve(b);
      break;
    case kThreeWayBallValve:
      threeWayBallValve(b);
      break;
  }
  return b.model;
}

TriangleMesh pipeMesh(double length_m, double diameter_m, double max_chord_error_m) {
  PIPESCAN_CHECK_GT(length_m, 0.0);
  const double r = 0.5 * diameter_m;
  Profile p;
  p.to(0, 0).to(0, r).to(length_m, r).to(length_m, 0);
  return revolve(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), max_chord_error_m);
}

}  // namespace pipescan::models
