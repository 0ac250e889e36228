#include "pipescan/sim/mission/MissionPictures.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/sim/scene/Render.hpp"
#include "scene/SceneMeshes.hpp"

namespace pipescan::sim {
namespace {

constexpr core::Rgb kTrueColor{30, 70, 170};
constexpr core::Rgb kEstimateColor{230, 120, 20};
constexpr core::Rgb kJumpColor{200, 20, 20};
constexpr core::Rgb kGridColor{220, 224, 230};
constexpr core::Rgb kWallColor{90, 90, 90};
constexpr core::Rgb kInk{40, 40, 40};

// World x y (metres) to picture pixels, north (world y) up.
struct TopViewMap {
  Eigen::Vector2d min;
  double px_per_m = 100;
  int height = 0;
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    return {(p.x() - min.x()) * px_per_m, height - (p.y() - min.y()) * px_per_m};
  }
};

Eigen::Vector2d xy(const Eigen::Isometry3d& T) {
  return T.translation().head<2>();
}

void polyline(core::Image& image, const TopViewMap& map, const std::vector<Eigen::Vector2d>& points,
              core::Rgb color, int thickness) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d a = map(points[i - 1]), b = map(points[i]);
    image.drawLine(a.x(), a.y(), b.x(), b.y(), color, thickness);
  }
}

}  // namespace

core::Image renderMissionTopView(const Scene& scene, const NavigationLog& navigation,
                                 const std::vector<double>& scan_times) {
  std::vector<Eigen::Vector2d> truth, estimate;
  for (const auto& s : navigation.samples) {
    truth.push_back(xy(s.T_world_body_true));
    estimate.push_back(xy(s.T_world_body_estimate));
  }
  const Eigen::AlignedBox3d structure = scene.structureBounds();
  Eigen::AlignedBox2d frame(structure.min().head<2>(), structure.max().head<2>());
  for (const auto& p : truth) frame.extend(p);
  for (const auto& p : estimate) frame.extend(p);
  frame.min().array() -= 0.6;
  frame.max().array() += 0.6;

  const int width = 1000;
  const int margin = 20;
  const double px_per_m = (width - 2 * margin) / std::max(frame.sizes().x(), 1e-3);
  const int height = static_cast<int>(std::ceil(frame.sizes().y() * px_per_m)) + 2 * margin;
  core::Image image(width, height, {250, 251, 253});
  TopViewMap map{frame.min() - Eigen::Vector2d::Constant(margin / px_per_m), px_per_m, height};

  // A 1 m grid, then the tank walls in view.
  for (double x = std::ceil(frame.min().x()); x <= frame.max().x(); x += 1.0) {
    const double u = map({x, 0}).x();
    image.drawLine(u, 0, u, height - 1, kGridColor);
  }
  for (double y = std::ceil(frame.min().y()); y <= frame.max().y(); y += 1.0) {
    const double v = map({0, y}).y();
    image.drawLine(0, v, width - 1, v, kGridColor);
  }
  if (scene.tank.walls) {
    const Eigen::Vector2d h = 0.5 * scene.tank.size_m.head<2>();
    const std::vector<Eigen::Vector2d> walls = {
        {-h.x(), -h.y()}, {h.x(), -h.y()}, {h.x(), h.y()}, {-h.x(), h.y()}, {-h.x(), -h.y()}};
    polyline(image, map, walls, kWallColor, 3);
  }

  // The structure's footprint: its parts' triangles seen from above.
  for (const auto& part : sceneMeshes(scene, false)) {
    const core::Rgb c = labelColor(part.label);
    for (const auto& tri : part.mesh.triangles)
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3f& a = part.mesh.vertices[tri[e]];
        const Eigen::Vector3f& b = part.mesh.vertices[tri[(e + 1) % 3]];
        const Eigen::Vector2d pa = map(a.head<2>().cast<double>()),
                              pb = map(b.head<2>().cast<double>());
        image.drawLine(pa.x(), pa.y(), pb.x(), pb.y(), c);
      }
  }

  polyline(image, map, truth, kTrueColor, 2);
  polyline(image, map, estimate, kEstimateColor, 2);
  // Scan starts: squares on both tracks.
  auto sampleAt = [&](double t) -> const NavigationSample& {
    const auto it = std::lower_bound(navigation.samples.begin(), navigation.samples.end(), t,
                                     [](const NavigationSample& s, double v) { return s.t_s < v; });
    return it == navigation.samples.end() ? navigation.samples.back() : *it;
  };
  for (double t : scan_times) {
    const NavigationSample& s = sampleAt(t);
    const Eigen::Vector2d a = map(xy(s.T_world_body_true)), b = map(xy(s.T_world_body_estimate));
    image.fillRect(static_cast<int>(a.x()) - 3, static_cast<int>(a.y()) - 3, 7, 7, kTrueColor);
    image.fillRect(static_cast<int>(b.x()) - 3, static_cast<int>(b.y()) - 3, 7, 7, kEstimateColor);
  }
  for (const auto& j : navigation.jumps) {
    const Eigen::Vector2d p = map(xy(sampleAt(j.t_s).T_world_body_estimate));
    image.drawLine(p.x() - 7, p.y() - 7, p.x() + 7, p.y() + 7, kJumpColor, 3);
    image.drawLine(p.x() - 7, p.y() + 7, p.x() + 7, p.y() - 7, kJumpColor, 3);
    image.drawText(static_cast<int>(p.x()) + 10, static_cast<int>(p.y()) - 6,
                   core::str(std::lround(j.offset_m.norm() * 100), " cm"), kJumpColor, 1);
  }

  // Scale bar, bottom right.
  const int bar = static_cast<int>(std::lround(px_per_m));
  image.fillRect(width - margin - bar, height - margin - 4, bar, 4, kInk);
  image.drawText(width - margin - bar, height - margin - 22, "1 m", kInk, 2);
  drawLegend(image, {{kTrueColor, "true trajectory, scan starts"},
                     {kEstimateColor, "navigation estimate (dead reckoning)"},
                     {kJumpColor, core::str("DVL jumps: ", navigation.jumps.size())},
                     {kWallColor, "tank wall"}});
  return image;
}

core::Image renderPlacedScans(const Scene& scene, const std::vector<PlacedScan>& scans) {
  const Eigen::AlignedBox3d box = scene.structureBounds();
  Eigen::Vector3d lo = box.min(), hi = box.max();
  lo.array() -= 0.4;
  hi.array() += 0.4;
  lo.z() = 0.0;
  RenderConfig config;
  config.width_px = 800;
  config.height_px = 600;
  const ViewCamera camera = threeQuarterView(lo, hi, 0.7, 4.0 / 3.0);
  core::Image out(2 * config.width_px, config.height_px);
  for (int side = 0; side < 2; ++side) {
    std::vector<Eigen::Vector3f> points;
    std::vector<core::Rgb> colors;
    for (const auto& s : scans) {
      const Eigen::Isometry3d& T =
          side == 0 ? s.T_world_scanner_navigation : s.T_world_scanner_true;
      const Eigen::Isometry3f Tf = T.cast<float>();
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        points.push_back(Tf * s.points[i]);
        colors.push_back(labelColor(s.labels[i]));
      }
    }
    core::Image panel = renderPoints(points, colors, camera, config, 1);
    panel.drawText(20, config.height_px - 40,
                   side == 0 ? "placed by the navigation estimate" : "placed by the true poses",
                   kInk, 2);
    for (int y = 0; y < panel.height; ++y)
      for (int x = 0; x < panel.width; ++x) out.set(x + side * config.width_px, y, panel.at(x, y));
  }
  out.fillRect(config.width_px - 1, 0, 2, config.height_px, kInk);
  std::vector<LegendEntry> legend;
  for (unsigned l = 1; l <= core::kLabelSupport; ++l)
    legend.push_back({labelColor(l), core::labelName(l)});
  drawLegend(out, legend);
  return out;
}

}  // namespace pipescan::sim
