#include "pipescan/recognition/twin/StructureTwin.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/Rpy.hpp"

namespace pipescan::recognition {
namespace {

const ModelCloud* modelOf(const std::vector<ModelCloud>& models, int class_id) {
  for (const ModelCloud& m : models)
    if (m.class_id == class_id) return &m;
  return nullptr;
}

const ObjectClass* classOf(const std::vector<ObjectClass>& classes, int class_id) {
  for (const ObjectClass& c : classes)
    if (c.id == class_id) return &c;
  return nullptr;
}

// Union-find whose members carry a coordinate relative to their set's root: the pipes' "these
// two ports share a coordinate" constraints, checked for consistency as they are added.
class OffsetSets {
 public:
  explicit OffsetSets(std::size_t n) : parent_(n), offset_(n, 0.0) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = i;
  }
  // The root of i and y_i - y_root.
  std::pair<std::size_t, double> find(std::size_t i) {
    if (parent_[i] == i) return {i, 0.0};
    const auto [root, parent_offset] = find(parent_[i]);
    offset_[i] += parent_offset;
    parent_[i] = root;
    return {root, offset_[i]};
  }
  // How far y_b - y_a = delta is from what the sets already say (0 when they are apart).
  double conflict(std::size_t a, std::size_t b, double delta) {
    const auto [ra, oa] = find(a);
    const auto [rb, ob] = find(b);
    return ra == rb ? std::abs(ob - oa - delta) : 0.0;
  }
  void unite(std::size_t a, std::size_t b, double delta) {
    const auto [ra, oa] = find(a);
    const auto [rb, ob] = find(b);
    if (ra == rb) return;
    parent_[rb] = ra;
    offset_[rb] = oa + delta - ob;  // y_rb - y_ra
  }

 private:
  std::vector<std::size_t> parent_;
  std::vector<double> offset_;
};

// The axis (0, 1, 2) a structure-frame unit vector lies along, or -1.
int alongAxis(const Eigen::Vector3d& v) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(v[c]) > 0.999) return c;
  return -1;
}

int portIndex(const ObjectClass& c, const std::string& name) {
  for (std::size_t i = 0; i < c.ports.size(); ++i)
    if (c.ports[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

namespace {

// A port of an object of the twin, by name.
const ObjectPort& portOf(const StructureTwin& twin, const std::vector<ObjectClass>& classes,
                         std::size_t i, const std::string& name) {
  const ObjectClass& k = *classOf(classes, twin.objects[i].class_id);
  return k.ports[static_cast<std::size_t>(portIndex(k, name))];
}

// 1. Tracks seen often enough, with a fused pose.
std::vector<TwinObject> posedTracks(const std::vector<TwinTrack>& tracks,
                                    const std::vector<ObjectClass>& classes,
                                    const std::vector<ModelCloud>& models, const TwinConfig& config,
                                    StructureTwin& twin) {
  std::vector<TwinObject> candidates;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const TwinTrack& track = tracks[t];
    if (track.observations < config.min_observations || track.class_id == 0) continue;
    const ModelCloud* model = modelOf(models, track.class_id);
    const ObjectClass* k = classOf(classes, track.class_id);
    if (!model || !k) continue;
    TwinObject o;
    o.track = static_cast<int>(t);
    o.id = core::str("t", t);
    o.class_id = track.class_id;
    o.slug = k->slug;
    o.observations = track.observations;
    o.fused = fuseTrackPose(track.poses, model->symmetry, config.pose);
    if (!o.fused.valid || o.fused.used < config.min_poses) {
      ++twin.tracks_without_pose;
      continue;
    }
    o.T_world_object = o.fused.T_map_object;
    candidates.push_back(o);
  }
  return candidates;
}

// 2. Two objects cannot stand where one does: the one seen more stays.
void keepApart(const std::vector<TwinObject>& candidates, const TwinConfig& config,
               StructureTwin& twin) {
  std::vector<std::size_t> order(candidates.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return candidates[a].observations > candidates[b].observations;
  });
  std::vector<char> keep(candidates.size(), 0);
  for (std::size_t i : order) {
    bool clear = true;
    for (std::size_t j = 0; j < candidates.size() && clear; ++j)
      clear = !keep[j] || (candidates[i].T_world_object.translation() -
                           candidates[j].T_world_object.translation())
                                  .norm() >= config.min_separation_m;
    keep[i] = clear;
    twin.tracks_too_close += !clear;
  }
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (keep[i]) twin.objects.push_back(candidates[i]);
}

// 3. The structure's axes, from the object posed by most observations; objects near them are
// squared onto them. (A solid of revolution's turn about its axis is arbitrary: it cannot set
// the axes.)
void squareOntoAxes(const std::vector<ModelCloud>& models, const TwinConfig& config,
                    StructureTwin& twin) {
  auto axial = [&](std::size_t i) {
    return modelOf(models, twin.objects[i].class_id)->symmetry.axis.has_value();
  };
  std::size_t ref = 0;
  for (std::size_t i = 1; i < twin.objects.size(); ++i)
    if (std::make_pair(!axial(i), twin.objects[i].fused.used) >
        std::make_pair(!axial(ref), twin.objects[ref].fused.used))
      ref = i;
  const Eigen::Matrix3d R_ref = twin.objects[ref].T_world_object.rotation();
  std::vector<Eigen::Matrix3d> lattice(twin.objects.size()), estimates;
  for (std::size_t i = 0; i < twin.objects.size(); ++i) {
    TwinObject& o = twin.objects[i];
    const ModelSymmetry& symmetry = modelOf(models, o.class_id)->symmetry;
    double best = 10.0;
    for (const Eigen::Matrix3d& C : axisRotations()) {
      const double angle = symmetricAngle(R_ref * C, o.T_world_object.rotation(), symmetry);
      if (angle < best) best = angle, lattice[i] = C;
    }
    o.squared = best <= config.snap_angle_rad;
    if (o.squared)
      estimates.push_back(
          nearestEquivalent(R_ref * lattice[i], o.T_world_object.rotation(), symmetry) *
          lattice[i].transpose());
  }
  twin.R_map_structure = meanRotation(estimates);
  for (std::size_t i = 0; i < twin.objects.size(); ++i)
    if (twin.objects[i].squared)
      twin.objects[i].T_world_object.linear() = twin.R_map_structure * lattice[i];
}

// 4. Pipes: a pair of objects one pipe entered in enough scans, through the ports facing each
// other.
std::vector<TwinPipe> proposePipes(const std::vector<PipeSighting>& sightings,
                                   const std::vector<ObjectClass>& classes,
                                   const TwinConfig& config, StructureTwin& twin) {
  std::map<int, std::size_t> object_of_track;
  for (std::size_t i = 0; i < twin.objects.size(); ++i) object_of_track[twin.objects[i].track] = i;
  std::map<std::pair<int, int>, int> seen;
  for (const PipeSighting& s : sightings)
    if (s.track_a != s.track_b) ++seen[std::minmax(s.track_a, s.track_b)];
  std::vector<std::pair<std::pair<int, int>, int>> pairs(seen.begin(), seen.end());
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::set<std::pair<std::size_t, int>> ports_taken;
  std::vector<TwinPipe> proposed;
  for (const auto& [tracks_pair, scans] : pairs) {
    if (scans < config.min_connection_scans) continue;
    const auto ia = object_of_track.find(tracks_pair.first);
    const auto ib = object_of_track.find(tracks_pair.second);
    if (ia == object_of_track.end() || ib == object_of_track.end()) {
      ++twin.connections_dropped;
      continue;
    }
    const std::size_t a = ia->second, b = ib->second;
    const Eigen::Vector3d d = (twin.objects[b].T_world_object.translation() -
                               twin.objects[a].T_world_object.translation())
                                  .normalized();
    auto facing = [&](std::size_t i, const Eigen::Vector3d& towards) {
      const ObjectClass& k = *classOf(classes, twin.objects[i].class_id);
      int best = -1;
      double best_dot = std::cos(config.port_angle_rad);
      for (std::size_t p = 0; p < k.ports.size(); ++p) {
        const double dot =
            (twin.objects[i].T_world_object.rotation() * k.ports[p].axis).dot(towards);
        if (dot > best_dot) best_dot = dot, best = static_cast<int>(p);
      }
      return best;
    };
    const int pa = facing(a, d), pb = facing(b, -d);
    if (pa < 0 || pb < 0 || ports_taken.count({a, pa}) || ports_taken.count({b, pb}) ||
        !twin.objects[a].squared || !twin.objects[b].squared) {
      ++twin.connections_dropped;
      continue;
    }
    ports_taken.insert({a, pa});
    ports_taken.insert({b, pb});
    TwinPipe pipe;
    pipe.a = static_cast<int>(a);
    pipe.b = static_cast<int>(b);
    pipe.port_a = classOf(classes, twin.objects[a].class_id)->ports[pa].name;
    pipe.port_b = classOf(classes, twin.objects[b].class_id)->ports[pb].name;
    pipe.scans = scans;
    proposed.push_back(pipe);
  }
  return proposed;
}

// 5. Positions: the two ports of a pipe share the coordinates across its axis (structure
// frame); each set of objects tied so is placed where its members' estimates say on average.
std::vector<TwinPipe> tiePositions(const std::vector<TwinPipe>& proposed,
                                   const std::vector<ObjectClass>& classes,
                                   const TwinConfig& config, StructureTwin& twin) {
  const Eigen::Matrix3d R_s = twin.R_map_structure;
  std::array<OffsetSets, 3> sets = {OffsetSets(twin.objects.size()),
                                    OffsetSets(twin.objects.size()),
                                    OffsetSets(twin.objects.size())};
  std::vector<TwinPipe> tied;
  for (const TwinPipe& pipe : proposed) {
    const std::size_t a = pipe.a, b = pipe.b;
    const ObjectPort &pa = portOf(twin, classes, a, pipe.port_a),
                     &pb = portOf(twin, classes, b, pipe.port_b);
    const Eigen::Matrix3d Ra = R_s.transpose() * twin.objects[a].T_world_object.rotation();
    const Eigen::Matrix3d Rb = R_s.transpose() * twin.objects[b].T_world_object.rotation();
    const Eigen::Vector3d axis_a = Ra * pa.axis, axis_b = Rb * pb.axis;
    const int c = alongAxis(axis_a);
    if (c < 0 || (axis_a + axis_b).norm() > 1e-6) {
      ++twin.connections_dropped;  // oblique ports, or ports that do not face each other
      continue;
    }
    const Eigen::Vector3d oa = Ra * pa.position_m, ob = Rb * pb.position_m;
    bool consistent = true;
    for (int k = 0; k < 3; ++k)
      if (k != c && sets[k].conflict(a, b, oa[k] - ob[k]) > config.loop_tolerance_m)
        consistent = false;
    if (!consistent) {
      ++twin.connections_dropped;
      continue;
    }
    for (int k = 0; k < 3; ++k)
      if (k != c) sets[k].unite(a, b, oa[k] - ob[k]);
    tied.push_back(pipe);
  }
  std::vector<Eigen::Vector3d> y(twin.objects.size());
  for (std::size_t i = 0; i < twin.objects.size(); ++i)
    y[i] = R_s.transpose() * twin.objects[i].T_world_object.translation();
  for (int k = 0; k < 3; ++k) {
    std::map<std::size_t, std::pair<double, int>> root_mean;  // root -> (sum, count)
    for (std::size_t i = 0; i < y.size(); ++i) {
      const auto [root, offset] = sets[k].find(i);
      auto& m = root_mean[root];
      m.first += y[i][k] - offset;
      ++m.second;
    }
    for (std::size_t i = 0; i < y.size(); ++i) {
      const auto [root, offset] = sets[k].find(i);
      const auto& m = root_mean[root];
      y[i][k] = m.first / m.second + offset;
    }
  }
  for (std::size_t i = 0; i < twin.objects.size(); ++i)
    twin.objects[i].T_world_object.translation() = R_s * y[i];
  return tied;
}

// 6. A pipe must leave each port outward, with some length.
void keepOutwardPipes(const std::vector<TwinPipe>& tied, const std::vector<ObjectClass>& classes,
                      const TwinConfig& config, StructureTwin& twin) {
  for (const TwinPipe& pipe : tied) {
    const TwinObject &A = twin.objects[pipe.a], &B = twin.objects[pipe.b];
    const ObjectPort &pa = portOf(twin, classes, pipe.a, pipe.port_a),
                     &pb = portOf(twin, classes, pipe.b, pipe.port_b);
    const Eigen::Vector3d from = A.T_world_object * pa.position_m;
    const Eigen::Vector3d to = B.T_world_object * pb.position_m;
    if ((to - from).dot(A.T_world_object.rotation() * pa.axis) < config.min_pipe_m) {
      ++twin.connections_dropped;
      continue;
    }
    twin.pipes.push_back(pipe);
  }
}

// 7. Nothing stands on a pipe that was seen entering the objects at both its ends.
void dropObjectsOnPipes(const std::vector<ObjectClass>& classes, const TwinConfig& config,
                        StructureTwin& twin) {
  std::vector<char> piped(twin.objects.size(), 0), drop(twin.objects.size(), 0);
  for (const TwinPipe& pipe : twin.pipes) piped[pipe.a] = piped[pipe.b] = 1;
  for (const TwinPipe& pipe : twin.pipes) {
    const Eigen::Vector3d from =
        twin.objects[pipe.a].T_world_object * portOf(twin, classes, pipe.a, pipe.port_a).position_m;
    const Eigen::Vector3d to =
        twin.objects[pipe.b].T_world_object * portOf(twin, classes, pipe.b, pipe.port_b).position_m;
    const Eigen::Vector3d axis = to - from;
    for (std::size_t i = 0; i < twin.objects.size(); ++i) {
      if (piped[i]) continue;
      const Eigen::Vector3d p = twin.objects[i].T_world_object.translation();
      const double s = std::clamp((p - from).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      if ((from + s * axis - p).norm() < config.pipe_clearance_m) drop[i] = 1;
    }
  }
  std::vector<int> index(twin.objects.size(), -1);
  std::vector<TwinObject> kept;
  for (std::size_t i = 0; i < twin.objects.size(); ++i) {
    twin.tracks_on_pipes += drop[i];
    if (!drop[i]) index[i] = static_cast<int>(kept.size()), kept.push_back(twin.objects[i]);
  }
  twin.objects = std::move(kept);
  for (TwinPipe& pipe : twin.pipes) pipe.a = index[pipe.a], pipe.b = index[pipe.b];
}

}  // namespace

StructureTwin buildTwin(const std::vector<TwinTrack>& tracks,
                        const std::vector<PipeSighting>& sightings,
                        const std::vector<ObjectClass>& classes,
                        const std::vector<ModelCloud>& models, const TwinConfig& config) {
  StructureTwin twin;
  keepApart(posedTracks(tracks, classes, models, config, twin), config, twin);
  if (twin.objects.empty()) return twin;
  squareOntoAxes(models, config, twin);
  const std::vector<TwinPipe> proposed = proposePipes(sightings, classes, config, twin);
  keepOutwardPipes(tiePositions(proposed, classes, config, twin), classes, config, twin);
  dropObjectsOnPipes(classes, config, twin);
  return twin;
}

std::string twinSceneYaml(const StructureTwin& twin, const std::vector<ObjectClass>& classes,
                          const TwinEnvironment& env) {
  using core::fixed;
  if (!env.tank_size_m.allFinite() || env.tank_size_m.minCoeff() <= 0)
    throw core::InputError("the twin's tank size must be positive and finite");
  std::string yaml = core::str(
      "# Rebuilt by pipescan closed-loop from a mission: recognised objects with\n"
      "# their fused poses (squared onto the structure's axes where they were near them) and\n"
      "# the detected pipes joined to the ports they enter. Frame: the map (the first scan's\n"
      "# navigation frame).\n"
      "name: ",
      env.name, "\ntank:\n  size: [", fixed(env.tank_size_m.x(), 3), ", ",
      fixed(env.tank_size_m.y(), 3), ", ", fixed(env.tank_size_m.z(), 3),
      "]\n  walls: ", env.walls ? "true" : "false",
      "\nwater:\n  refractive_index: ", fixed(env.refractive_index, 4),
      "\n  attenuation_per_m: ", fixed(env.attenuation_per_m, 4), "\nobjects:\n");
  std::set<std::string> ids;
  for (const TwinObject& o : twin.objects) {
    if (o.id.empty() || !ids.insert(o.id).second)
      throw core::InputError(core::str("twin object id '", o.id, "' is empty or used twice"));
    if (o.slug.empty() || !classOf(classes, o.class_id))
      throw core::InputError(core::str("twin object ", o.id, ": no model for class ", o.class_id));
    if (!o.T_world_object.matrix().allFinite())
      throw core::InputError(core::str("twin object ", o.id, ": its pose is not finite"));
    const Eigen::Vector3d p = o.T_world_object.translation();
    const Eigen::Vector3d rpy = core::rpyFromRotation(o.T_world_object.rotation()) * 180.0 / M_PI;
    yaml += core::str("  - {id: ", o.id, ", model: ", o.slug, ", position: [", fixed(p.x(), 6),
                      ", ", fixed(p.y(), 6), ", ", fixed(p.z(), 6), "], rotation_deg: [",
                      fixed(rpy.x(), 6), ", ", fixed(rpy.y(), 6), ", ", fixed(rpy.z(), 6), "]}  # ",
                      o.observations, " observations, ", o.fused.used, " poses fused, spread ",
                      fixed(1000 * o.fused.position_spread_m, 1), " mm / ",
                      fixed(o.fused.angle_spread_rad * 180 / M_PI, 1), " deg\n");
  }
  std::set<std::pair<int, std::string>> used;
  yaml += twin.pipes.empty() ? "pipes: []\n" : "pipes:\n";
  for (const TwinPipe& pipe : twin.pipes) {
    const int n = static_cast<int>(twin.objects.size());
    if (pipe.a < 0 || pipe.b < 0 || pipe.a >= n || pipe.b >= n || pipe.a == pipe.b)
      throw core::InputError(
          core::str("a twin pipe joins objects ", pipe.a, " and ", pipe.b, " of ", n));
    for (const auto& [i, port] : {std::pair<int, std::string>{pipe.a, pipe.port_a},
                                  std::pair<int, std::string>{pipe.b, pipe.port_b}}) {
      const ObjectClass* k = classOf(classes, twin.objects[i].class_id);
      if (!k || portIndex(*k, port) < 0)
        throw core::InputError(core::str("a twin pipe names port '", port, "' of ",
                                         twin.objects[i].id, ", which its model has not"));
      if (!used.insert({i, port}).second)
        throw core::InputError(
            core::str("port ", twin.objects[i].id, ".", port, " takes two twin pipes"));
    }
    yaml += core::str("  - {from: ", twin.objects[pipe.a].id, ".", pipe.port_a,
                      ", to: ", twin.objects[pipe.b].id, ".", pipe.port_b, "}  # seen in ",
                      pipe.scans, " scans\n");
  }
  return yaml;
}

}  // namespace pipescan::recognition
