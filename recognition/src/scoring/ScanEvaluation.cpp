#include "pipescan/recognition/scoring/ScanEvaluation.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Median.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"

namespace pipescan::recognition {
namespace {

bool isObject(unsigned label) {
  return label >= 1 && label <= 6;
}

// The (label, instance) most of `indices` carry.
std::pair<unsigned, unsigned> majority(const core::LabelledCloud& cloud,
                                       const std::vector<std::size_t>& indices) {
  std::map<std::pair<unsigned, unsigned>, std::size_t> count;
  for (std::size_t i : indices) ++count[{cloud[i].label, cloud[i].instance}];
  std::pair<unsigned, unsigned> best{0, 0};
  std::size_t most = 0;
  for (const auto& [key, n] : count)
    if (n > most) {
      most = n;
      best = key;
    }
  return best;
}

struct PipeTally {
  int true_pipes = 0, found = 0, single = 0, correct = 0;
};

// Detections matched to true pipes by the majority of their inliers.
PipeTally tallyPipes(const core::LabelledCloud& cloud,
                     const std::map<unsigned, std::size_t>& pipe_points,
                     const std::vector<Pipe>& detections, std::size_t min_points) {
  std::map<unsigned, int> hits;
  PipeTally t;
  for (const Pipe& p : detections) {
    const auto [label, instance] = majority(cloud, p.inliers);
    if (label != core::kLabelPipe) continue;
    ++t.correct;
    ++hits[instance];
  }
  for (const auto& [instance, n] : pipe_points) {
    if (n < min_points) continue;
    ++t.true_pipes;
    const auto it = hits.find(instance);
    if (it == hits.end()) continue;
    ++t.found;
    if (it->second == 1) ++t.single;
  }
  return t;
}

double share(double part, double whole) {
  return whole > 0 ? part / whole : 0.0;
}

using core::median;

}  // namespace

ScanEvaluation evaluateScan(const core::LabelledCloud& cloud,
                            const std::vector<core::ObjectInView>& truth,
                            const ScanRecognition& result, const EvaluationConfig& config) {
  ScanEvaluation e;
  e.labelled = std::any_of(cloud.begin(), cloud.end(),
                           [](const core::LabelledPoint& q) { return q.label != 0; });
  if (!e.labelled) return e;

  // Planes: floor and wall points removed, object points lost.
  std::map<unsigned, std::size_t> pipe_points, object_points;
  std::map<unsigned, unsigned> object_class;
  std::map<unsigned, Eigen::Vector3d> object_sum;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& q = cloud[i];
    const bool removed = result.planes.plane_of[i] >= 0;
    if (q.label == core::kLabelFloor || q.label == core::kLabelWall) {
      ++e.plane_surface_points;
      e.plane_surface_removed += removed;
    } else if (isObject(q.label)) {
      ++e.object_points;
      e.object_points_removed += removed;
      ++object_points[q.instance];
      object_class[q.instance] = q.label;
      object_sum.try_emplace(q.instance, Eigen::Vector3d::Zero()).first->second +=
          Eigen::Vector3d(q.x, q.y, q.z);
    } else if (q.label == core::kLabelPipe) {
      ++pipe_points[q.instance];
    }
  }

  // Pipes, before and after Algorithm 1's merging.
  const PipeTally before =
      tallyPipes(cloud, pipe_points, result.pipes.detections, config.min_pipe_points);
  const PipeTally after =
      tallyPipes(cloud, pipe_points, result.pipes.pipes, config.min_pipe_points);
  e.true_pipes = after.true_pipes;
  e.true_pipes_found = after.found;
  e.true_pipes_single_before = before.single;
  e.true_pipes_single_after = after.single;
  e.detections_before = static_cast<int>(result.pipes.detections.size());
  e.detections_after = static_cast<int>(result.pipes.pipes.size());
  e.detections_after_correct = after.correct;
  for (const Pipe& p : result.pipes.pipes) {
    const auto [label, instance] = majority(cloud, p.inliers);
    e.pipes.push_back({label, instance, p.length(), p.radius, p.inliers.size()});
  }

  // The true objects: origin from the sidecar, else the centroid of their points.
  struct TrueObject {
    unsigned instance;
    int class_id;
    Eigen::Vector3d origin;
    bool expected;
    core::Connectivity group;
  };
  std::vector<TrueObject> objects;
  for (const auto& [instance, n] : object_points) {
    TrueObject t{instance, static_cast<int>(object_class[instance]), object_sum[instance] / n,
                 n >= config.min_object_points, core::Connectivity::kOneOrNone};
    const int id = static_cast<int>(instance);  // (a structured binding: not capturable in C++17)
    const auto it = std::find_if(truth.begin(), truth.end(),
                                 [&](const core::ObjectInView& o) { return o.instance == id; });
    if (it != truth.end()) {
      t.origin = it->T_scanner_object.translation();
      t.group = it->group;
      if (!it->pipe_instances.empty()) {
        bool pipe_in_view = false;
        for (int p : it->pipe_instances) {
          const auto pp = pipe_points.find(static_cast<unsigned>(p));
          pipe_in_view = pipe_in_view || (pp != pipe_points.end() &&
                                          pp->second >= config.min_connected_pipe_points);
        }
        t.expected = t.expected && pipe_in_view;
      }
    }
    objects.push_back(t);
  }

  // Candidates matched one to one, nearest pairs first, within the match distance.
  struct Pair {
    double d;
    std::size_t c, o;
  };
  std::vector<Pair> pairs;
  for (std::size_t c = 0; c < result.objects.size(); ++c)
    for (std::size_t o = 0; o < objects.size(); ++o) {
      const double d =
          (result.objects[c].candidate.position.cast<double>() - objects[o].origin).norm();
      if (d < config.match_distance_m) pairs.push_back({d, c, o});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.d != b.d ? a.d < b.d : (a.c != b.c ? a.c < b.c : a.o < b.o);
  });
  std::vector<char> c_used(result.objects.size(), 0), o_used(objects.size(), 0);
  for (const Pair& p : pairs) {
    if (c_used[p.c] || o_used[p.o]) continue;
    c_used[p.c] = o_used[p.o] = 1;
    const RecognisedObject& r = result.objects[p.c];
    const TrueObject& t = objects[p.o];
    ObjectMatch m;
    m.candidate = static_cast<int>(p.c);
    m.instance = static_cast<int>(t.instance);
    m.class_id = t.class_id;
    m.expected = t.expected;
    m.error_m = p.d;
    std::size_t mine = 0;
    for (std::size_t i : r.candidate.crop)
      mine += isObject(cloud[i].label) && cloud[i].instance == t.instance;
    m.purity = share(mine, r.candidate.crop.size());
    m.completeness = share(mine, object_points[t.instance]);
    std::size_t on_pipes = 0;
    for (const Pipe& pipe : result.pipes.pipes)
      for (std::size_t i : pipe.inliers)
        on_pipes += isObject(cloud[i].label) && cloud[i].instance == t.instance;
    m.lost_to_pipes = share(on_pipes, object_points[t.instance]);
    m.true_group = t.group;
    m.found_group = r.candidate.group;
    for (const auto& k : r.classes) m.predicted.push_back(k ? k->class_id : 0);
    e.matches.push_back(m);
  }
  for (const TrueObject& t : objects) e.expected_objects += t.expected;
  for (const ObjectMatch& m : e.matches) e.expected_found += m.expected;
  e.candidates = static_cast<int>(result.objects.size());
  e.false_candidates = e.candidates - static_cast<int>(e.matches.size());
  return e;
}

EvaluationSummary summarize(const std::vector<ScanEvaluation>& scans,
                            const std::vector<DescriptorType>& descriptors) {
  EvaluationSummary s;
  s.descriptors = descriptors;
  s.confusion.assign(descriptors.size(), {});
  s.not_described.assign(descriptors.size(), 0);
  ScanEvaluation& t = s.totals;
  t.labelled = true;
  for (const ScanEvaluation& e : scans) {
    if (!e.labelled) continue;
    ++s.scans;
    t.plane_surface_points += e.plane_surface_points;
    t.plane_surface_removed += e.plane_surface_removed;
    t.object_points += e.object_points;
    t.object_points_removed += e.object_points_removed;
    t.true_pipes += e.true_pipes;
    t.true_pipes_found += e.true_pipes_found;
    t.true_pipes_single_before += e.true_pipes_single_before;
    t.true_pipes_single_after += e.true_pipes_single_after;
    t.detections_before += e.detections_before;
    t.detections_after += e.detections_after;
    t.detections_after_correct += e.detections_after_correct;
    t.expected_objects += e.expected_objects;
    t.expected_found += e.expected_found;
    t.candidates += e.candidates;
    t.false_candidates += e.false_candidates;
    t.matches.insert(t.matches.end(), e.matches.begin(), e.matches.end());
  }
  s.plane_removed = share(t.plane_surface_removed, t.plane_surface_points);
  s.object_lost = share(t.object_points_removed, t.object_points);
  s.pipe_recall = share(t.true_pipes_found, t.true_pipes);
  s.pipe_precision = share(t.detections_after_correct, t.detections_after);
  s.single_before = share(t.true_pipes_single_before, t.true_pipes_found);
  s.single_after = share(t.true_pipes_single_after, t.true_pipes_found);
  s.object_recall = share(t.expected_found, t.expected_objects);
  s.false_share = share(t.false_candidates, t.candidates);
  std::vector<double> error, purity, completeness, lost;
  int group_right = 0, expected = 0;
  for (const ObjectMatch& m : t.matches) {
    if (!m.expected) continue;
    ++expected;
    error.push_back(m.error_m);
    purity.push_back(m.purity);
    completeness.push_back(m.completeness);
    lost.push_back(m.lost_to_pipes);
    group_right += m.true_group == m.found_group;
    for (std::size_t d = 0; d < descriptors.size() && d < m.predicted.size(); ++d) {
      if (m.class_id < 1 || m.class_id > 6) continue;
      if (m.predicted[d] < 1 || m.predicted[d] > 6) {
        ++s.not_described[d];
        continue;
      }
      ++s.confusion[d][m.class_id - 1][m.predicted[d] - 1];
    }
  }
  s.median_error_m = median(error);
  s.median_purity = median(purity);
  s.median_completeness = median(completeness);
  s.median_lost_to_pipes = median(lost);
  s.connectivity_correct = share(group_right, expected);
  for (const auto& matrix : s.confusion) {
    std::vector<std::vector<int>> counts;
    for (const auto& row : matrix) counts.emplace_back(row.begin(), row.end());
    s.mean_recall.push_back(meanRecallPercent(counts));
  }
  return s;
}

std::string evaluationTable(const EvaluationSummary& s) {
  std::string out;
  char line[256];
  auto add = [&](const char* name, double value, const char* target) {
    std::snprintf(line, sizeof line, "  %-44s %8.3f   %s\n", name, value, target);
    out += line;
  };
  const ScanEvaluation& t = s.totals;
  std::snprintf(line, sizeof line,
                "evaluation over %d labelled scans (%d candidates, %d expected objects)\n", s.scans,
                t.candidates, t.expected_objects);
  out += line;
  add("floor and wall points removed", s.plane_removed, "target >= 0.98");
  add("object points lost to planes", s.object_lost, "target < 0.02");
  add("pipe recall (true pipes >= 300 points)", s.pipe_recall, "target >= 0.95");
  add("pipe precision (after merging)", s.pipe_precision, "");
  add("pipes found once, before merging", s.single_before, "");
  add("pipes found once, after merging", s.single_after, "target >= 0.98");
  add("object detection recall", s.object_recall, "target >= 0.95");
  add("median localisation error (m)", s.median_error_m, "target <= 0.03");
  add("false candidates (share of candidates)", s.false_share, "target <= 0.05");
  add("median crop purity", s.median_purity, "target >= 0.9");
  add("median crop completeness", s.median_completeness, "target >= 0.9");
  add("median object points taken as pipe inliers", s.median_lost_to_pipes, "");
  add("connectivity group right", s.connectivity_correct, "");
  for (std::size_t d = 0; d < s.descriptors.size(); ++d) {
    std::snprintf(
        line, sizeof line,
        "%s of the expected objects' crops (rows true, columns found; %d not described):\n",
        descriptorTitle(s.descriptors[d]), s.not_described[d]);
    out += line;
    for (int i = 0; i < 6; ++i) {
      int n = 0;
      for (int v : s.confusion[d][i]) n += v;
      std::snprintf(line, sizeof line, "  %-18s",
                    core::labelName(static_cast<unsigned>(i + 1)).c_str());
      out += line;
      for (int j = 0; j < 6; ++j) {
        std::snprintf(line, sizeof line, " %5d", s.confusion[d][i][j]);
        out += line;
      }
      std::snprintf(line, sizeof line, "   recall %s\n",
                    n ? std::to_string(100 * s.confusion[d][i][i] / n).c_str() : "-");
      out += line;
    }
    std::snprintf(line, sizeof line, "  mean recall over the classes present: %.1f %%%s\n",
                  s.mean_recall[d],
                  s.descriptors[d] == DescriptorType::kCvfh ? "   target >= 75" : "");
    out += line;
  }
  return out;
}

}  // namespace pipescan::recognition
