#include "pipescan/experiment/ClosedLoopFigures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"

namespace pipescan::experiment {

using namespace recognition;
namespace {

using core::fixed;

constexpr core::Rgb kInk{40, 40, 40};
constexpr core::Rgb kGrid{220, 224, 230};
// Okabe-Ito, colour-blind safe; tracks cycle through it.
constexpr core::Rgb kPalette[] = {{0, 114, 178},  {213, 94, 0},   {0, 158, 115},  {204, 121, 167},
                                  {230, 159, 0},  {86, 180, 233}, {240, 228, 66}, {120, 120, 120},
                                  {150, 60, 160}, {0, 90, 60}};
constexpr core::Rgb kMethodColours[] = {{170, 170, 170}, {86, 180, 233}, {0, 114, 178}};

}  // namespace

core::Image renderScoresHeatmap(const std::string& title, const ClassScores& s,
                                const std::vector<ObjectClass>& classes) {
  std::vector<std::vector<double>> percent(classes.size(), std::vector<double>(classes.size()));
  for (std::size_t r = 0; r < classes.size(); ++r) {
    const int i = classes[r].id - 1;
    double row = s.unrecognised[i];
    for (int j = 0; j < 6; ++j) row += s.counts[i][j];
    for (std::size_t c = 0; c < classes.size(); ++c)
      percent[r][c] = row > 0 ? 100.0 * s.counts[i][classes[c].id - 1] / row
                              : std::numeric_limits<double>::quiet_NaN();
  }
  return renderHeatmap(
      title,
      {core::str(s.observations, " observations, average recognition ",
                 fixed(s.mean_recall_percent, 1), " %"),
       core::str(s.false_detections, " false detections; views given no class count in their row")},
      classes, percent);
}

core::Image renderClassBars(const std::string& title, const MethodScores& m,
                            const std::vector<ObjectClass>& classes) {
  const ClassScores* methods[] = {&m.descriptor, &m.bayesian, &m.semantic};
  const char* names[] = {"descriptor", "Bayesian", "semantic"};
  const char* metrics[] = {"accuracy", "recall", "precision"};
  std::vector<int> shown;
  for (const auto& c : classes)
    if (m.descriptor.present[c.id - 1]) shown.push_back(c.id);
  const int panel_h = 230, left = 70, top = 60, group = 150, bar = 36;
  const int width = std::max(left + static_cast<int>(shown.size()) * group + 40, 700);
  core::Image image(width, top + 3 * panel_h + 60, {255, 255, 255});
  image.drawText(20, 16, title + ": accuracy, recall and precision per class", kInk, 3);
  for (int p = 0; p < 3; ++p) {
    const int y0 = top + p * panel_h + 30, h = panel_h - 70;
    image.drawText(left, y0 - 24, metrics[p], kInk, 2);
    for (int t = 0; t <= 4; ++t) {
      const double y = y0 + h - t * h / 4.0;
      image.drawLine(left, y, width - 30, y, kGrid);
      image.drawText(left - 44, static_cast<int>(y) - 7, fixed(t * 0.25, 2), kInk, 2);
    }
    for (std::size_t c = 0; c < shown.size(); ++c) {
      const int x0 = left + 10 + static_cast<int>(c) * group;
      for (int k = 0; k < 3; ++k) {
        const ClassScores& s = *methods[k];
        const int i = shown[c] - 1;
        const double v = p == 0 ? s.accuracy[i] : p == 1 ? s.recall[i] : s.precision[i];
        const int bh = static_cast<int>(std::lround(v * h));
        image.fillRect(x0 + k * (bar + 4), y0 + h - bh, bar, bh, kMethodColours[k]);
      }
      std::string name;
      for (const auto& cl : classes)
        if (cl.id == shown[c]) name = cl.name;
      image.drawText(x0, y0 + h + 8, name.substr(0, 13), kInk, 2);
    }
  }
  for (int k = 0; k < 3; ++k) {
    const int x = 20 + k * 200, y = top + 3 * panel_h + 20;
    image.fillRect(x, y, 16, 16, kMethodColours[k]);
    image.drawText(x + 24, y, names[k], kInk, 2);
  }
  return image;
}

namespace {

// A true object on a map: a black ring of 9 px around `centre`.
void drawRing(core::Image& image, const Eigen::Vector2d& centre) {
  for (int a = 0; a < 24; ++a) {
    const double a0 = a * M_PI / 12, a1 = (a + 1) * M_PI / 12;
    image.drawLine(centre.x() + 9 * std::cos(a0), centre.y() + 9 * std::sin(a0),
                   centre.x() + 9 * std::cos(a1), centre.y() + 9 * std::sin(a1), kInk, 2);
  }
}

}  // namespace

core::Image renderObjectMaps(const std::vector<std::vector<Observation>>& scans,
                             const TrackingResult& navigation, const TrackingResult& ijcbb,
                             const std::vector<Eigen::Vector3d>& true_objects) {
  PIPESCAN_CHECK_EQ(navigation.T_map_scanner.size(), scans.size());
  PIPESCAN_CHECK_EQ(ijcbb.T_map_scanner.size(), scans.size());
  const int panel = 600, top = 70, gap = 20;
  core::Image image(2 * panel + 3 * gap, panel + top + 50, {255, 255, 255});
  image.drawText(gap, 14, "objects placed by navigation (left, ICNN tracks) and by IJCBB (right)",
                 kInk, 2);
  image.drawText(gap, 40, "top view of the map frame; colours: tracks; black rings: true objects",
                 kInk, 2);
  // One scale for both panels: the true objects and 90 % of the observations.
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (const auto& p : true_objects) grow(p);
  for (std::size_t k = 0; k < scans.size(); ++k)
    for (const auto& o : scans[k]) grow(ijcbb.T_map_scanner[k] * o.position);
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const double half = std::max(0.5 * (hi - lo).maxCoeff() + 0.3, 0.5);
  const double scale = panel / (2.0 * half);
  for (int p = 0; p < 2; ++p) {
    const TrackingResult& t = p == 0 ? navigation : ijcbb;
    const int x0 = gap + p * (panel + gap), y0 = top;
    image.fillRect(x0, y0, panel, panel, {248, 248, 250});
    auto px = [&](const Eigen::Vector3d& q) {
      return Eigen::Vector2d(x0 + (q.x() - centre.x() + half) * scale,
                             y0 + (centre.y() + half - q.y()) * scale);
    };
    // A 0.5 m grid for scale.
    for (double g = std::ceil((centre.x() - half) / 0.5) * 0.5; g < centre.x() + half; g += 0.5) {
      const double x = px({g, 0, 0}).x();
      image.drawLine(x, y0, x, y0 + panel - 1, kGrid);
    }
    for (double g = std::ceil((centre.y() - half) / 0.5) * 0.5; g < centre.y() + half; g += 0.5) {
      const double y = px({0, g, 0}).y();
      image.drawLine(x0, y, x0 + panel - 1, y, kGrid);
    }
    for (std::size_t k = 0; k < scans.size(); ++k)
      for (std::size_t i = 0; i < scans[k].size(); ++i) {
        const Eigen::Vector2d q = px(t.T_map_scanner[k] * scans[k][i].position);
        const int x = static_cast<int>(std::lround(q.x())),
                  y = static_cast<int>(std::lround(q.y()));
        if (x < x0 + 2 || y < y0 + 2 || x > x0 + panel - 3 || y > y0 + panel - 3) continue;
        image.fillRect(x - 2, y - 2, 5, 5, kPalette[t.track_of[k][i] % 10]);
      }
    for (const auto& o : true_objects) drawRing(image, px(o));
    image.drawText(x0, y0 + panel + 12, p == 0 ? "navigation (dead reckoning)" : "IJCBB", kInk, 2);
  }
  return image;
}

core::Image renderTrajectories(const std::vector<TrajectoryLine>& lines,
                               const std::vector<Eigen::Vector3d>& true_objects,
                               const std::vector<Eigen::Vector3d>& mapped_objects) {
  const int panel = 800, top = 70, gap = 20, legend = 30 * static_cast<int>(lines.size()) + 20;
  core::Image image(panel + 2 * gap, panel + top + legend, {255, 255, 255});
  image.drawText(gap, 14, "scanner positions, top view of the map frame, no alignment", kInk, 2);
  image.drawText(gap, 40, "rings: true objects; squares: SLAM objects seen 5 times or more", kInk,
                 2);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (const auto& l : lines)
    for (const auto& p : l.positions) grow(p);
  for (const auto& p : true_objects) grow(p);
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const double half = std::max(0.5 * (hi - lo).maxCoeff() + 0.3, 0.5);
  const double scale = panel / (2.0 * half);
  const int x0 = gap, y0 = top;
  image.fillRect(x0, y0, panel, panel, {248, 248, 250});
  auto px = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector2d(x0 + (q.x() - centre.x() + half) * scale,
                           y0 + (centre.y() + half - q.y()) * scale);
  };
  for (double g = std::ceil((centre.x() - half) / 0.5) * 0.5; g < centre.x() + half; g += 0.5)
    image.drawLine(px({g, 0, 0}).x(), y0, px({g, 0, 0}).x(), y0 + panel - 1, kGrid);
  for (double g = std::ceil((centre.y() - half) / 0.5) * 0.5; g < centre.y() + half; g += 0.5)
    image.drawLine(x0, px({0, g, 0}).y(), x0 + panel - 1, px({0, g, 0}).y(), kGrid);
  for (const auto& o : true_objects) drawRing(image, px(o));
  const core::Rgb colours[] = {kInk, kPalette[1], kPalette[0], kPalette[2], kPalette[3]};
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto& p = lines[l].positions;
    const core::Rgb c = colours[l % 5];
    for (std::size_t k = 1; k < p.size(); ++k) {
      const Eigen::Vector2d a = px(p[k - 1]), b = px(p[k]);
      image.drawLine(a.x(), a.y(), b.x(), b.y(), c, l == 0 ? 3 : 2);
    }
    const int y = y0 + panel + 14 + 30 * static_cast<int>(l);
    image.fillRect(x0, y + 4, 24, 6, c);
    image.drawText(x0 + 34, y, lines[l].name, kInk, 2);
  }
  for (const auto& o : mapped_objects) {
    const Eigen::Vector2d q = px(o);
    image.fillRect(static_cast<int>(std::lround(q.x())) - 3,
                   static_cast<int>(std::lround(q.y())) - 3, 7, 7, kPalette[2]);
  }
  return image;
}

core::Image renderTwin(const StructureTwin& twin, const TrueStructure& truth,
                       const Eigen::Isometry3d& T_world_map,
                       const std::vector<ObjectClass>& classes) {
  const int panel = 500, top = 70, gap = 20;
  core::Image image(2 * panel + 3 * gap, 2 * panel + top + gap + 40, {255, 255, 255});
  image.drawText(gap, 14, "true structure (left) and rebuilt from the mission (right)", kInk, 2);
  image.drawText(gap, 40, "top: seen from above (x right, y up); bottom: from the side (x, z)",
                 kInk, 2);
  struct Drawn {
    Eigen::Vector3d centre;
    int class_id;
    std::vector<Eigen::Vector3d> ports;  // port positions, world
  };
  auto portsOf = [&](int class_id, const Eigen::Isometry3d& T) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& k : classes)
      if (k.id == class_id)
        for (const auto& p : k.ports) out.push_back(T * p.position_m);
    return out;
  };
  std::vector<Drawn> sides[2];
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pipes[2];
  for (const auto& o : truth.objects) {
    std::vector<Eigen::Vector3d> ports;
    for (const auto& p : o.ports) ports.push_back(o.T_world_object * p.position_m);
    sides[0].push_back({o.T_world_object.translation(), o.class_id, ports});
  }
  auto truePort = [&](int object, const std::string& name) {
    const TrueObject& o = truth.objects[static_cast<std::size_t>(object)];
    for (const auto& p : o.ports)
      if (p.name == name) return Eigen::Vector3d(o.T_world_object * p.position_m);
    return Eigen::Vector3d(o.T_world_object.translation());
  };
  for (const auto& p : truth.pipes)
    if (p.object_b >= 0)
      pipes[0].emplace_back(truePort(p.object_a, p.port_a), truePort(p.object_b, p.port_b));
  for (const auto& o : twin.objects) {
    const Eigen::Isometry3d T = T_world_map * o.T_world_object;
    sides[1].push_back({T.translation(), o.class_id, portsOf(o.class_id, T)});
  }
  auto twinPort = [&](int object, const std::string& name) {
    const TwinObject& o = twin.objects[static_cast<std::size_t>(object)];
    const Eigen::Isometry3d T = T_world_map * o.T_world_object;
    for (const auto& k : classes)
      if (k.id == o.class_id)
        for (const auto& p : k.ports)
          if (p.name == name) return Eigen::Vector3d(T * p.position_m);
    return Eigen::Vector3d(T.translation());
  };
  for (const auto& p : twin.pipes)
    pipes[1].emplace_back(twinPort(p.a, p.port_a), twinPort(p.b, p.port_b));
  // One scale for all four panels: the true structure and the rebuilt one.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (const auto& side : sides)
    for (const auto& d : side) lo = lo.cwiseMin(d.centre), hi = hi.cwiseMax(d.centre);
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double half = std::max(0.5 * (hi - lo).maxCoeff() + 0.25, 0.4);
  const double scale = panel / (2.0 * half);
  for (int view = 0; view < 2; ++view)      // 0: from above (x, y), 1: from the side (x, z)
    for (int side = 0; side < 2; ++side) {  // 0: truth, 1: rebuilt
      const int x0 = gap + side * (panel + gap), y0 = top + view * (panel + gap);
      image.fillRect(x0, y0, panel, panel, {248, 248, 250});
      const int v = view == 0 ? 1 : 2;
      auto px = [&](const Eigen::Vector3d& q) {
        return Eigen::Vector2d(x0 + (q.x() - centre.x() + half) * scale,
                               y0 + (centre[v] + half - q[v]) * scale);
      };
      for (const auto& [a, b] : pipes[side]) {
        const Eigen::Vector2d pa = px(a), pb = px(b);
        image.drawLine(pa.x(), pa.y(), pb.x(), pb.y(), {70, 110, 220}, 3);
      }
      // Nearest the viewer last (above: highest; from the side: smallest y), so that both
      // panels show the same object where several line up.
      std::vector<const Drawn*> order;
      for (const auto& d : sides[side]) order.push_back(&d);
      std::stable_sort(order.begin(), order.end(), [&](const Drawn* a, const Drawn* b) {
        return view == 0 ? a->centre.z() < b->centre.z() : a->centre.y() > b->centre.y();
      });
      for (const Drawn* drawn : order) {
        const Drawn& d = *drawn;
        const Eigen::Vector2d c = px(d.centre);
        for (const auto& p : d.ports) {
          const Eigen::Vector2d q = px(p);
          image.drawLine(c.x(), c.y(), q.x(), q.y(), kInk, 2);
        }
        const core::Rgb colour =
            kPalette[static_cast<std::size_t>(std::max(d.class_id - 1, 0)) % 10];
        image.fillRect(static_cast<int>(c.x()) - 6, static_cast<int>(c.y()) - 6, 13, 13, colour);
      }
    }
  int x = gap;
  const int y = top + 2 * panel + gap + 10;
  for (const auto& k : classes) {
    image.fillRect(x, y, 13, 13, kPalette[static_cast<std::size_t>(k.id - 1) % 10]);
    image.drawText(x + 18, y, k.name, kInk, 2);
    x += 30 + 12 * static_cast<int>(k.name.size());
  }
  return image;
}

}  // namespace pipescan::experiment
