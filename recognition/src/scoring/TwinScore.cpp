#include "pipescan/recognition/scoring/TwinScore.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <set>

#include "pipescan/core/Median.hpp"

namespace pipescan::recognition {
namespace {

using core::median;

// Greedy one-to-one matching by distance within `gate_m` (and of one class when asked).
std::vector<int> matchObjects(const StructureTwin& twin, const TrueStructure& truth,
                              const Eigen::Isometry3d& T_world_map, double gate_m,
                              bool same_class) {
  struct Pair {
    double d;
    int a, b;
  };
  std::vector<Pair> pairs;
  for (std::size_t a = 0; a < twin.objects.size(); ++a)
    for (std::size_t b = 0; b < truth.objects.size(); ++b) {
      if (same_class && twin.objects[a].class_id != truth.objects[b].class_id) continue;
      const double d = (T_world_map * twin.objects[a].T_world_object.translation() -
                        truth.objects[b].T_world_object.translation())
                           .norm();
      if (d <= gate_m) pairs.push_back({d, static_cast<int>(a), static_cast<int>(b)});
    }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& x, const Pair& y) { return x.d < y.d; });
  std::vector<int> match(twin.objects.size(), -1);
  std::vector<char> taken(truth.objects.size(), 0);
  for (const Pair& p : pairs)
    if (match[p.a] < 0 && !taken[p.b]) match[p.a] = p.b, taken[p.b] = 1;
  return match;
}

const ObjectPort* portNamed(const std::vector<ObjectPort>& ports, const std::string& name) {
  for (const auto& p : ports)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace

TwinScores scoreTwin(const StructureTwin& twin, const std::vector<ObjectClass>& classes,
                     const std::vector<ModelCloud>& models, const TrueStructure& truth,
                     const Eigen::Isometry3d& T_world_map_guess, const TwinScoreConfig& config) {
  TwinScores s;
  s.true_objects = static_cast<int>(truth.objects.size());
  s.twin_objects = static_cast<int>(twin.objects.size());
  // The alignment: objects near each other under the first scan's placement, then Umeyama.
  s.T_world_map = T_world_map_guess;
  for (int round = 0; round < 2; ++round) {
    const auto near = matchObjects(twin, truth, s.T_world_map, config.align_gate_m, false);
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
    for (std::size_t a = 0; a < near.size(); ++a)
      if (near[a] >= 0)
        pairs.emplace_back(twin.objects[a].T_world_object.translation(),
                           truth.objects[near[a]].T_world_object.translation());
    if (pairs.size() < 3) break;
    Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i)
      src.col(i) = pairs[i].first, dst.col(i) = pairs[i].second;
    s.T_world_map.matrix() = Eigen::umeyama(src, dst, false);
  }
  const auto match = matchObjects(twin, truth, s.T_world_map, config.match_m, true);
  std::vector<double> positions, angles, fused_positions, fused_angles, unaligned;
  for (std::size_t a = 0; a < match.size(); ++a) {
    if (match[a] < 0) continue;
    ++s.found;
    const TwinObject& o = twin.objects[a];
    const TrueObject& t = truth.objects[match[a]];
    ModelSymmetry symmetry;
    for (const auto& m : models)
      if (m.class_id == o.class_id) symmetry = m.symmetry;
    ObjectPoseError e;
    e.twin = static_cast<int>(a);
    e.truth = match[a];
    e.class_id = o.class_id;
    e.observations = o.observations;
    const Eigen::Isometry3d written = s.T_world_map * o.T_world_object;
    const Eigen::Isometry3d fused = s.T_world_map * o.fused.T_map_object;
    e.position_m = (written.translation() - t.T_world_object.translation()).norm();
    e.angle_rad = symmetricAngle(t.T_world_object.rotation(), written.rotation(), symmetry);
    e.fused_position_m = (fused.translation() - t.T_world_object.translation()).norm();
    e.fused_angle_rad = symmetricAngle(t.T_world_object.rotation(), fused.rotation(), symmetry);
    e.unaligned_position_m =
        (T_world_map_guess * o.T_world_object.translation() - t.T_world_object.translation())
            .norm();
    s.objects.push_back(e);
    if (e.observations >= config.min_observations) {
      positions.push_back(e.position_m);
      angles.push_back(e.angle_rad);
      fused_positions.push_back(e.fused_position_m);
      fused_angles.push_back(e.fused_angle_rad);
      unaligned.push_back(e.unaligned_position_m);
    }
  }
  s.precision = s.twin_objects ? static_cast<double>(s.found) / s.twin_objects : 0.0;
  s.recall = s.true_objects ? static_cast<double>(s.found) / s.true_objects : 0.0;
  s.f1 = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  s.all = {0, static_cast<int>(positions.size()), median(positions), median(angles)};
  s.median_fused_position_m = median(fused_positions);
  s.median_fused_angle_rad = median(fused_angles);
  s.median_unaligned_position_m = median(unaligned);
  for (const auto& k : classes) {
    std::vector<double> p, a;
    for (const auto& e : s.objects)
      if (e.class_id == k.id && e.observations >= config.min_observations)
        p.push_back(e.position_m), a.push_back(e.angle_rad);
    if (!p.empty()) s.by_class.push_back({k.id, static_cast<int>(p.size()), median(p), median(a)});
  }

  // Connections: which ports a pipe joins, each end named by the true object and port it lands
  // on (the twin's port placed in the world, nearest true port of the matched object).
  using End = std::pair<int, std::string>;
  auto key = [](End a, End b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); };
  std::set<std::pair<End, End>> truth_set, twin_set;
  for (const TruePipe& p : truth.pipes)
    truth_set.insert(key({p.object_a, p.port_a}, {p.object_b, p.object_b < 0 ? "" : p.port_b}));
  auto endOf = [&](int a, const std::string& port) -> End {
    if (match[a] < 0) return {-2 - a, port};  // an object that is not there: never right
    const TwinObject& o = twin.objects[a];
    const ObjectPort* mine = nullptr;
    for (const auto& k : classes)
      if (k.id == o.class_id) mine = portNamed(k.ports, port);
    if (!mine) return {-2 - a, port};
    const Eigen::Vector3d at = s.T_world_map * o.T_world_object * mine->position_m;
    const TrueObject& t = truth.objects[match[a]];
    double best = config.match_m;
    std::string name;
    for (const auto& q : t.ports) {
      const double d = (t.T_world_object * q.position_m - at).norm();
      if (d < best) best = d, name = q.name;
    }
    return name.empty() ? End{-2 - a, port} : End{match[a], name};
  };
  for (const TwinPipe& p : twin.pipes)
    twin_set.insert(key(endOf(p.a, p.port_a), endOf(p.b, p.port_b)));
  s.true_connections = static_cast<int>(truth_set.size());
  s.twin_connections = static_cast<int>(twin.pipes.size());
  for (const auto& c : twin_set) s.connections_right += truth_set.count(c) > 0;
  s.connection_precision =
      s.twin_connections ? static_cast<double>(s.connections_right) / s.twin_connections : 0.0;
  s.connection_recall =
      s.true_connections ? static_cast<double>(s.connections_right) / s.true_connections : 0.0;
  const double cp = s.connection_precision, cr = s.connection_recall;
  s.connection_f1 = cp + cr > 0 ? 2 * cp * cr / (cp + cr) : 0.0;
  return s;
}

}  // namespace pipescan::recognition
