#include "pipescan/experiment/ClosedLoop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "ClosedLoopUnscored.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/Median.hpp"
#include "pipescan/core/NavigationLog.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/core/Version.hpp"
#include "pipescan/experiment/Calibration.hpp"
#include "pipescan/experiment/ClosedLoopFigures.hpp"
#include "pipescan/recognition/PaperTables.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"

namespace pipescan::experiment {

using namespace recognition;

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<Observation> readObservations(const fs::path& file,
                                          const std::vector<DescriptorType>& descriptors) {
  return readObservations(file, pipelineSlots(descriptors, {}));
}

std::vector<Observation> readObservations(const fs::path& file,
                                          const std::vector<std::string>& descriptors) {
  const std::string name = file.string();
  const json j = core::readJsonFile(file);
  std::vector<Observation> out;
  try {
    for (const json& o : j.at("objects")) {
      Observation obs;
      const auto p = o.at("position_m").get<std::vector<double>>();
      if (p.size() != 3) throw core::InputError("objects: position_m is not 3 numbers", name);
      obs.position = {p[0], p[1], p[2]};
      const auto group = core::parseConnectivity(o.at("group").get<std::string>());
      if (!group) throw core::InputError("objects: unknown group " + o.at("group").dump(), name);
      obs.group = *group;
      obs.prepared_points = o.at("prepared_points").get<std::size_t>();
      obs.pipes = o.at("pipes").get<std::vector<int>>();
      for (const json& p : o.value("poses", json::array())) {
        Observation::Pose pose;
        pose.class_id = p.at("class_id").get<int>();
        pose.T_scanner_object = core::poseFromJson(p);
        pose.rms_m = p.at("rms_m").get<double>();
        pose.overlap = p.at("overlap").get<double>();
        pose.pipe_angle_rad = p.at("pipe_angle_deg").get<double>() * M_PI / 180.0;
        if (!pose.T_scanner_object.matrix().allFinite())
          throw core::InputError("objects: a pose is not finite", name);
        obs.poses.push_back(pose);
      }
      const json& recognition = o.at("recognition");
      for (const std::string& d : descriptors) {
        const auto it = recognition.find(d);
        if (it == recognition.end()) {
          if (o.contains("not_described")) {
            obs.described.push_back(0);
            obs.margin.push_back(1.0);
            continue;
          }
          throw core::InputError(core::str("objects: no ", d,
                                           " result (recognised with other "
                                           "descriptors or classifiers?)"),
                                 name);
        }
        obs.described.push_back(it->at("class_id").get<int>());
        const json& ranking = it->at("ranking");
        double margin = 1.0;
        if (ranking.size() >= 2) {
          const double best = ranking[0].at("distance").get<double>();
          const double second = ranking[1].at("distance").get<double>();
          margin = best > 0 ? second / best : 1e9;
        }
        obs.margin.push_back(margin);
      }
      out.push_back(obs);
    }
    if (j.contains("evaluation") && j["evaluation"].value("labelled", false))
      for (const json& m : j["evaluation"].at("matches")) {
        const int c = m.at("candidate").get<int>();
        if (c < 0 || c >= static_cast<int>(out.size()))
          throw core::InputError(core::str("evaluation: candidate ", c, " out of range"), name);
        out[c].instance = m.at("instance").get<int>();
        out[c].class_id = m.at("class_id").get<int>();
        if (out[c].class_id < 1 || out[c].class_id > 6)
          throw core::InputError(core::str("evaluation: class ", out[c].class_id), name);
      }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()), name);
  }
  return out;
}

namespace {

using core::fixed;

constexpr Association kAssociations[] = {Association::kIjcbb, Association::kIcnn,
                                         Association::kTruth, Association::kSlam};

json classScoresJson(const ClassScores& s) {
  json per_class = json::object();
  for (int c = 0; c < 6; ++c)
    if (s.present[c] || s.false_as[c] > 0)
      per_class[std::to_string(c + 1)] = {{"accuracy", s.accuracy[c]},
                                          {"recall", s.recall[c]},
                                          {"precision", s.precision[c]},
                                          {"present", s.present[c]}};
  return {{"counts", s.counts},
          {"unrecognised", s.unrecognised},
          {"false_detections_given", s.false_as},
          {"observations", s.observations},
          {"false_detections", s.false_detections},
          {"per_class", per_class},
          {"average_recognition_percent", s.mean_recall_percent},
          {"mean_accuracy", s.mean_accuracy},
          {"mean_recall", s.mean_recall_percent / 100.0},
          {"mean_precision", s.mean_precision}};
}

json endToEndJson(const EndToEndScores& s) {
  json per_class = json::object();
  for (int c = 0; c < 6; ++c)
    if (s.in_view[c] > 0)
      per_class[std::to_string(c + 1)] = {
          {"in_view", s.in_view[c]},
          {"detected", s.detected[c]},
          {"right", s.correct[c]},
          {"recognition", static_cast<double>(s.correct[c]) / s.in_view[c]}};
  return {{"sightings", s.sightings},
          {"detected", s.detections},
          {"right", s.right},
          {"detection_recall", s.detection_recall},
          {"recognition", s.recognition},
          {"mean_class_recognition", s.mean_class_recognition},
          {"per_class", per_class}};
}

json trackingJson(const TrackingScores& s) {
  return {{"pairings", s.pairings},
          {"pairing_precision_all", s.pairing_precision_all},
          {"pairings_correct", s.pairings_correct},
          {"pairings_possible", s.pairings_possible},
          {"pairings_with_false_detections", s.pairings_with_false},
          {"pairing_precision", s.pairing_precision},
          {"pairing_recall", s.pairing_recall},
          {"tracks", s.tracks},
          {"purity", s.purity},
          {"fragmentation", s.fragmentation},
          {"median_scan_position_error_m", s.median_position_error_m},
          {"max_scan_position_error_m", s.max_position_error_m},
          {"loop_closures", s.loop_closures},
          {"loop_closures_wrong", s.loop_closures_wrong}};
}

json trajectoryJson(const TrajectoryErrors& e) {
  return {{"ate_rmse_m", e.ate_rmse_m},
          {"ate_max_m", e.ate_max_m},
          {"ate_aligned_rmse_m", e.ate_aligned_rmse_m},
          {"ate_aligned_max_m", e.ate_aligned_max_m},
          {"rpe_rmse_m", e.rpe_rmse_m},
          {"rpe_rmse_deg", e.rpe_rmse_rad * 180.0 / M_PI}};
}

json rangeJson(const std::vector<RangeBin>& bins) {
  json out = json::array();
  for (const RangeBin& b : bins)
    out.push_back({{"from_m", b.from_m},
                   {"to_m", std::isfinite(b.to_m) ? json(b.to_m) : json(nullptr)},
                   {"observations", b.observations},
                   {"correct", b.correct}});
  return out;
}

const char* kMethodNames[] = {"descriptor", "bayesian", "semantic"};
const char* kMethodRows[] = {"DESC", "BAYS", "SEM"};

const ClassScores& method(const MethodScores& m, int k) {
  return k == 0 ? m.descriptor : k == 1 ? m.bayesian : m.semantic;
}

// Every true object in view counted, beside the paper's measure over detected ones.
std::string endToEndReport(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  const std::size_t h = job.setups.size() - 1;
  const EndToEndScores& seen = r.scores[h].front().end_to_end[0];
  std::string md = core::str(
      "\n## End to end, set-up '", job.setups[h].name, "'\n\nOver every true object in a scan's ",
      "view with ", job.min_points_in_view, " points or more (", seen.sightings,
      " sightings): the share the pipeline detected (", fixed(100 * seen.detection_recall, 1),
      " %) and the share whose detection got its true class at that scan; a missed object counts "
      "as wrong. ",
      fixed(r.scans > 0 ? static_cast<double>(r.false_detections) / r.scans : 0.0, 2),
      " false detections per scan.\n\n| descriptor | method | end to end, mean over classes (%) | "
      "end to end, all sightings (%) | average recognition, detected only (%) |\n"
      "|---|---|---|---|---|\n");
  for (std::size_t d = 0; d < slotCount(job); ++d)
    for (int k = 0; k < 3; ++k) {
      const EndToEndScores& e = r.scores[h][d].end_to_end[k];
      md +=
          core::str("| ", slotTitle(job, d), " | ", kMethodNames[k], " | ",
                    fixed(100 * e.mean_class_recognition, 1), " | ", fixed(100 * e.recognition, 1),
                    " | ", fixed(method(r.scores[h][d], k).mean_recall_percent, 1), " |\n");
    }
  return md;
}

// The scans' placement per method against the truth, and the SLAM's loop closures (§7).
std::string trajectoryReport(const ClosedLoopResult& r) {
  std::string md =
      "## Trajectory and object SLAM (§7)\n\n| placement | ATE RMSE / max (m) | ATE after "
      "SE(3) alignment, RMSE / max (m) | RPE per scan, RMSE (m / deg) |\n|---|---|---|---|\n";
  for (const auto& [name, e] : r.trajectories)
    md += core::str("| ", name, " | ", fixed(e.ate_rmse_m, 3), " / ", fixed(e.ate_max_m, 3), " | ",
                    fixed(e.ate_aligned_rmse_m, 3), " / ", fixed(e.ate_aligned_max_m, 3), " | ",
                    fixed(e.rpe_rmse_m, 3), " / ", fixed(e.rpe_rmse_rad * 180 / M_PI, 2), " |\n");
  md += "\n| association | loop closures | wrong |\n|---|---|---|\n";
  for (std::size_t a = 0; a < r.tracking_scores.size(); ++a)
    md += core::str("| ", associationName(kAssociations[a]), " | ",
                    r.tracking_scores[a].loop_closures, " | ",
                    r.tracking_scores[a].loop_closures_wrong, " |\n");
  md += core::str(
      "\nATE: each scan's scanner position against the truth with no alignment (the map frame "
      "is the first scan's navigation frame), then after the best rigid alignment; RPE: the error "
      "of each scan-to-scan motion. Dead reckoning is the navigation's pose; IJCBB chains each "
      "scan's pairing transform onto the previous estimate; SLAM solves the pose graph of scans "
      "and objects (odometry, attitude and depth priors, object observations under Cauchy's "
      "loss), ",
      r.slam_pairings_undone,
      " pairings undone by the solved graph. A loop closure: an observation joining a track last "
      "seen 5 or more scans before. trajectory.csv: the SLAM's scanner poses with their "
      "1-sigma.\n\n![trajectories](trajectory.png)\n\n");
  return md;
}

std::string report(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  std::string md = "# " + job.title + "\n\n";
  for (const auto& n : job.notes) md += n + "\n";
  md += core::str(
      "\n", r.scans, " scans, ", r.observations,
      " observations of true objects (every candidate matched to a true object), ",
      r.false_detections, " false detections. Estimation fed by ", associationName(job.association),
      " association. Paper figures: Tables 5 and 6 (real data, CVFH and OUR-CVFH).\n\n");

  md += "## Tracking (§3.1)\n\n";
  md +=
      "| association | pairings correct | pairings correct, false detections counted | pairings "
      "made / possible | with false detections | tracks | purity | fragmentation | scan position "
      "error median / max (m) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < r.tracking_scores.size(); ++a) {
    const auto& t = r.tracking_scores[a];
    md += core::str(
        "| ", associationName(kAssociations[a]), " | ", fixed(100 * t.pairing_precision, 2),
        " % | ", fixed(100 * t.pairing_precision_all, 2), " % | ", t.pairings, " / ",
        t.pairings_possible, " | ", t.pairings_with_false, " | ", t.tracks, " | ",
        fixed(t.purity, 3), " | ", fixed(t.fragmentation, 2), " | ",
        fixed(t.median_position_error_m, 3), " / ", fixed(t.max_position_error_m, 3), " |\n");
  }
  md +=
      "\nPairings correct: of the true objects' observations of consecutive scans put in one "
      "track, the share that are one object (the target for IJCBB: >= 99 %); pairings that "
      "involve a false detection (mostly an object's second candidate, 15 to 35 cm from it) "
      "are counted apart, and as wrong in the second column. Purity: the share of a track's "
      "observations that are its main "
      "object. Fragmentation: tracks per true object. Scan position error: each scan's "
      "sensor as the association placed it (navigation for ICNN and truth), the first scan "
      "aligned.\n\n![object maps](map.png)\n\n";
  md += trajectoryReport(r);

  md +=
      "## Average recognition (Table 5)\n\n| descriptor | set-up | method | ours (%) | "
      "paper (%) |\n|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < job.setups.size(); ++s)
    for (std::size_t d = 0; d < slotCount(job); ++d)
      for (int k = 0; k < 3; ++k) {
        const PaperRow paper =
            (d < job.descriptors.size() ? paperRow(job.descriptors[d], k) : PaperRow{});
        md += core::str("| ", slotTitle(job, d), " | ", job.setups[s].name, " | ", kMethodNames[k],
                        " | ", fixed(method(r.scores[s][d], k).mean_recall_percent, 1), " | ",
                        paper.average_percent > 0 ? fixed(paper.average_percent, 1) : "-", " |\n");
      }
  md += endToEndReport(job, r);
  md += "\nSet-ups:\n";
  for (const auto& s : job.setups) md += core::str("- **", s.name, "**: ", s.description, "\n");

  const std::size_t h = job.setups.size() - 1;
  md += core::str("\n## Per class (Table 6), set-up '", job.setups[h].name,
                  "'\n\nAccuracy, recall and precision per class, one-vs-rest over every "
                  "observation (false detections included); the paper's in brackets.\n\n");
  for (std::size_t d = 0; d < slotCount(job); ++d) {
    md += core::str(
        "### ", slotTitle(job, d),
        "\n\n| method | class | accuracy | recall | precision |\n|---|---|---|---|---|\n");
    for (int k = 0; k < 3; ++k) {
      const ClassScores& s = method(r.scores[h][d], k);
      const PaperRow paper =
          (d < job.descriptors.size() ? paperRow(job.descriptors[d], k) : PaperRow{});
      for (int c = 0; c < 6; ++c) {
        if (!s.present[c]) continue;
        const auto& p = paper.per_class[c];
        const bool has = p[1] > 0 || p[0] > 0;
        auto cell = [&](double ours, double theirs) {
          return has ? core::str(fixed(ours, 2), " (", fixed(theirs, 2), ")") : fixed(ours, 2);
        };
        md += core::str("| ", kMethodRows[k], " | ", className(job, c + 1), " | ",
                        cell(s.accuracy[c], p[0]), " | ", cell(s.recall[c], p[1]), " | ",
                        cell(s.precision[c], p[2]), " |\n");
      }
      md += core::str("| ", kMethodRows[k], " | **average** | ", fixed(s.mean_accuracy, 2), " (",
                      fixed(paper.average[0], 2), ") | ", fixed(s.mean_recall_percent / 100, 2),
                      " (", fixed(paper.average[1], 2), ") | ", fixed(s.mean_precision, 2), " (",
                      fixed(paper.average[2], 2), ") |\n");
    }
    const std::string slug = slotName(job, d);
    md += core::str("\n![", slug, " per class](bars-", slug, ".png)\n\n");
  }

  md += core::str("## Confusion matrices (Table 3, Figure 13), set-up '", job.setups[h].name,
                  "'\n\nRows true class, columns recognised class, percent of the row.\n\n");
  for (std::size_t d = 0; d < slotCount(job); ++d) {
    const std::string slug = slotName(job, d);
    md += core::str("![P(Z|X) ", slug, "](heatmap-", slug, "-model.png) ");
    for (int k = 0; k < 3; ++k)
      md += core::str("![", kMethodRows[k], " ", slug, "](heatmap-", slug, "-", kMethodNames[k],
                      ".png) ");
    md += "\n\n";
  }

  md +=
      "## Objects at the end of the mission\n\nEach true object's class as the semantic "
      "estimate of the track holding most of its observations gives it after the last scan.\n\n"
      "| object | true class |";
  for (std::size_t d = 0; d < slotCount(job); ++d) md += core::str(" ", slotTitle(job, d), " |");
  md += "\n|---|---|";
  for (std::size_t d = 0; d < slotCount(job); ++d) md += "---|";
  md += "\n";
  for (std::size_t o = 0; o < r.objects.size(); ++o) {
    md += core::str("| ", r.objects[o].first, " | ", className(job, r.objects[o].second), " |");
    for (std::size_t d = 0; d < slotCount(job); ++d) {
      const int c = r.final_class[d][o];
      md += core::str(" ", c == 0 ? std::string("-") : className(job, c),
                      c == r.objects[o].second ? "" : " (wrong)", " |");
    }
    md += "\n";
  }
  return md;
}

const ModelCloud* modelFor(const ClosedLoopJob& job, int class_id) {
  for (const auto& m : job.models)
    if (m.class_id == class_id) return &m;
  return nullptr;
}

// Every observation's pose scored against its sidecar, each track's poses fused in
// the map (scans placed by the association), the structure rebuilt, checked and scored.
void rebuildStructures(const ClosedLoopJob& job, const std::vector<std::vector<Observation>>& scans,
                       const TrackingResult& tracking,
                       const std::vector<EstimatedClasses>& estimates,
                       const std::vector<std::map<int, Eigen::Isometry3d>>& true_in_scan,
                       const Eigen::Isometry3d& T_world_map_guess, ClosedLoopResult& r) {
  for (std::size_t d = 0; d < slotCount(job); ++d) {
    // Per observation, with its true class.
    std::array<std::vector<double>, 6> position_errors, angle_errors;
    for (std::size_t k = 0; k < scans.size(); ++k)
      for (const Observation& o : scans[k]) {
        if (o.instance < 0) continue;
        const auto truth = true_in_scan[k].find(o.instance);
        if (truth == true_in_scan[k].end()) continue;
        for (const auto& pose : o.poses) {
          if (pose.class_id != o.class_id || pose.class_id < 1 || pose.class_id > 6) continue;
          const ModelCloud* m = modelFor(job, pose.class_id);
          if (!m) continue;
          position_errors[pose.class_id - 1].push_back(
              (pose.T_scanner_object.translation() - truth->second.translation()).norm());
          angle_errors[pose.class_id - 1].push_back(symmetricAngle(
              truth->second.rotation(), pose.T_scanner_object.rotation(), m->symmetry));
        }
      }
    std::array<std::array<double, 3>, 6> per_class{};
    for (int c = 0; c < 6; ++c)
      per_class[c] = {static_cast<double>(position_errors[c].size()),
                      core::median(position_errors[c]), core::median(angle_errors[c])};
    r.observation_pose_errors.push_back(per_class);

    // Per track: its class at the end of the mission, its observations' poses of that class.
    std::vector<TwinTrack> tracks(tracking.tracks.size());
    for (std::size_t t = 0; t < tracking.tracks.size(); ++t) {
      const Track& track = tracking.tracks[t];
      TwinTrack& out = tracks[t];
      out.observations = static_cast<int>(track.observations.size());
      out.position_map = track.position_map;
      const auto& [k_last, i_last] = track.observations.back();
      out.class_id = estimates[d].semantic[k_last][i_last];
      for (const auto& [k, i] : track.observations)
        for (const auto& pose : scans[k][i].poses)
          if (pose.class_id == out.class_id)
            out.poses.push_back({tracking.T_map_scanner[k] * pose.T_scanner_object, pose.rms_m,
                                 pose.overlap, pose.pipe_angle_rad});
    }
    // One pipe of one scan entering two tracks' objects.
    std::vector<PipeSighting> sightings;
    for (std::size_t k = 0; k < scans.size(); ++k) {
      std::map<int, std::vector<int>> tracks_of_pipe;
      for (std::size_t i = 0; i < scans[k].size(); ++i)
        for (int p : scans[k][i].pipes) tracks_of_pipe[p].push_back(tracking.track_of[k][i]);
      for (const auto& [pipe, on] : tracks_of_pipe)
        for (std::size_t a = 0; a < on.size(); ++a)
          for (std::size_t b = a + 1; b < on.size(); ++b) sightings.push_back({on[a], on[b]});
    }
    StructureTwin twin = buildTwin(tracks, sightings, job.classes, job.models, job.twin);
    TwinEnvironment env = job.environment;
    env.name = core::str(env.name, "-", slotName(job, d));
    const fs::path yaml = job.out / core::str("twin-", slotName(job, d), ".yaml");
    fs::create_directories(job.out);
    core::writeFileAtomic(yaml, twinSceneYaml(twin, job.classes, env));
    r.twin_check.push_back(job.check_scene ? job.check_scene(yaml) : std::string("not checked"));
    r.twin_scores.push_back(
        job.truth ? std::optional<TwinScores>(scoreTwin(twin, job.classes, job.models, *job.truth,
                                                        T_world_map_guess, job.twin_scoring))
                  : std::nullopt);
    r.twins.push_back(std::move(twin));
  }
}

json structureJson(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  json out = json::object();
  for (std::size_t d = 0; d < r.twins.size(); ++d) {
    const StructureTwin& t = r.twins[d];
    json per_class = json::object();
    for (int c = 0; c < 6; ++c)
      if (r.observation_pose_errors[d][c][0] > 0)
        per_class[std::to_string(c + 1)] = {
            {"observations", static_cast<int>(r.observation_pose_errors[d][c][0])},
            {"median_position_error_m", r.observation_pose_errors[d][c][1]},
            {"median_angle_error_deg", r.observation_pose_errors[d][c][2] * 180 / M_PI}};
    json j = {{"scene", core::str("twin-", slotName(job, d), ".yaml")},
              {"check", r.twin_check[d].empty() ? json("valid") : json(r.twin_check[d])},
              {"objects", t.objects.size()},
              {"pipes", t.pipes.size()},
              {"tracks_without_pose", t.tracks_without_pose},
              {"tracks_too_close", t.tracks_too_close},
              {"tracks_on_pipes", t.tracks_on_pipes},
              {"connections_dropped", t.connections_dropped},
              {"observation_poses", per_class}};
    if (r.twin_scores[d]) {
      const TwinScores& s = *r.twin_scores[d];
      json classes = json::object();
      for (const auto& c : s.by_class)
        classes[std::to_string(c.class_id)] = {
            {"objects", c.objects},
            {"median_position_error_m", c.median_position_m},
            {"median_angle_error_deg", c.median_angle_rad * 180 / M_PI}};
      json objects = json::array();
      for (const auto& e : s.objects)
        objects.push_back({{"twin", t.objects[e.twin].id},
                           {"truth", job.truth->objects[e.truth].id},
                           {"class_id", e.class_id},
                           {"observations", e.observations},
                           {"position_error_m", e.position_m},
                           {"angle_error_deg", e.angle_rad * 180 / M_PI},
                           {"fused_position_error_m", e.fused_position_m},
                           {"fused_angle_error_deg", e.fused_angle_rad * 180 / M_PI},
                           {"unaligned_position_error_m", e.unaligned_position_m}});
      j["score"] = {{"true_objects", s.true_objects},
                    {"found", s.found},
                    {"object_precision", s.precision},
                    {"object_recall", s.recall},
                    {"object_f1", s.f1},
                    {"median_position_error_m", s.all.median_position_m},
                    {"median_angle_error_deg", s.all.median_angle_rad * 180 / M_PI},
                    {"objects_with_min_observations", s.all.objects},
                    {"min_observations", job.twin_scoring.min_observations},
                    {"median_fused_position_error_m", s.median_fused_position_m},
                    {"median_fused_angle_error_deg", s.median_fused_angle_rad * 180 / M_PI},
                    {"median_unaligned_position_error_m", s.median_unaligned_position_m},
                    {"by_class", classes},
                    {"true_connections", s.true_connections},
                    {"twin_connections", s.twin_connections},
                    {"connections_right", s.connections_right},
                    {"connection_precision", s.connection_precision},
                    {"connection_recall", s.connection_recall},
                    {"connection_f1", s.connection_f1},
                    {"T_world_map", core::poseJson(s.T_world_map)},
                    {"objects", objects}};
    }
    out[slotName(job, d)] = j;
  }
  return out;
}

std::string structureReport(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  if (r.twins.empty()) return "";
  std::string md =
      "## The structure rebuilt\n\nEach observation's crop posed by ICP against the "
      "database's views of its class (first guesses from the pipes entering it and from the "
      "matched view); each track's poses fused in the map (scans placed by the association) "
      "modulo the model's symmetry; objects squared onto the structure's axes and pipes joined "
      "to the ports they enter, written as a scene. Errors after the rigid alignment of the map "
      "on the world (the map frame is the first scan's navigation frame); orientation modulo the "
      "model's symmetry.\n\n| descriptor | scene | objects (true) | object F1 | median position "
      "error | median orientation error | fused, before squaring | placed by the first scan only "
      "| pipe connections right / written / true | connection F1 |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t d = 0; d < r.twins.size(); ++d) {
    const std::string slug = slotName(job, d);
    const std::string check = r.twin_check[d].empty() ? "valid" : r.twin_check[d];
    if (!r.twin_scores[d]) {
      md += core::str("| ", slotTitle(job, d), " | twin-", slug, ".yaml (", check, ") | ",
                      r.twins[d].objects.size(), " | - | - | - | - | - | - | - |\n");
      continue;
    }
    const TwinScores& s = *r.twin_scores[d];
    md += core::str(
        "| ", slotTitle(job, d), " | twin-", slug, ".yaml (", check, ") | ", s.twin_objects, " (",
        s.true_objects, ") | ", fixed(s.f1, 3), " | ", fixed(1000 * s.all.median_position_m, 1),
        " mm | ", fixed(s.all.median_angle_rad * 180 / M_PI, 2), " deg | ",
        fixed(1000 * s.median_fused_position_m, 1), " mm / ",
        fixed(s.median_fused_angle_rad * 180 / M_PI, 2), " deg | ",
        fixed(1000 * s.median_unaligned_position_m, 1), " mm | ", s.connections_right, " / ",
        s.twin_connections, " / ", s.true_connections, " | ", fixed(s.connection_f1, 3), " |\n");
  }
  md +=
      core::str("\nPose errors over the objects seen at least ", job.twin_scoring.min_observations,
                " times. Per class (first descriptor):\n\n| class | objects | median position "
                "error | median orientation error | observations posed | per observation: "
                "position / orientation |\n|---|---|---|---|---|---|\n");
  if (r.twin_scores[0])
    for (const auto& c : r.twin_scores[0]->by_class) {
      const auto& o = r.observation_pose_errors[0][c.class_id - 1];
      md += core::str("| ", className(job, c.class_id), " | ", c.objects, " | ",
                      fixed(1000 * c.median_position_m, 1), " mm | ",
                      fixed(c.median_angle_rad * 180 / M_PI, 2), " deg | ", static_cast<int>(o[0]),
                      " | ", fixed(1000 * o[1], 1), " mm / ", fixed(o[2] * 180 / M_PI, 1),
                      " deg |\n");
    }
  md +=
      "\nPer observation: the crop's own pose against the sidecar's T_scanner_object (scans "
      "as assembled, so a moving vehicle's distortion is in it).\n\n";
  for (std::size_t d = 0; d < r.twins.size(); ++d)
    if (r.twin_scores[d]) {
      const std::string slug = slotName(job, d);
      md += core::str("![rebuilt structure, ", slug, "](twin-", slug, ".png)\n\n");
    }
  return md;
}

// One row per observation, for a reader's own analysis: where it was, what it truly is and
// what each method of the headline set-up made of it.
std::string observationsCsv(const ClosedLoopJob& job,
                            const std::vector<std::vector<Observation>>& observations,
                            const TrackingResult& tracking,
                            const std::vector<EstimatedClasses>& estimates) {
  std::string csv = "scan,candidate,track,instance,class_id,group,range_m,prepared_points";
  for (const std::string& d : slotNames(job))
    for (const char* column : {"descriptor", "margin", "used", "bayesian", "semantic"})
      csv += core::str(",", d, "_", column);
  csv += "\n";
  for (std::size_t k = 0; k < observations.size(); ++k)
    for (std::size_t i = 0; i < observations[k].size(); ++i) {
      const Observation& o = observations[k][i];
      csv += core::str(job.scans[k].stem, ",", i, ",", tracking.track_of[k][i], ",", o.instance,
                       ",", o.class_id, ",\"", core::connectivityName(o.group), "\",",
                       fixed(o.position.norm(), 3), ",", o.prepared_points);
      for (std::size_t d = 0; d < estimates.size(); ++d)
        csv += core::str(",", estimates[d].descriptor[k][i], ",", fixed(o.margin[d], 4), ",",
                         static_cast<int>(estimates[d].used[k][i]), ",",
                         estimates[d].bayesian[k][i], ",", estimates[d].semantic[k][i]);
      csv += "\n";
    }
  return csv;
}

}  // namespace

namespace {

// The SLAM's scanner pose per scan as navigation.csv writes a pose (m, deg), with the graph's
// 1-sigma per axis (the first scan anchors the map: zero).
std::string trajectoryCsv(const ClosedLoopJob& job, const std::vector<ScanObjects>& scans,
                          const TrackingResult& slam, const std::vector<Eigen::Vector3d>& sigma) {
  std::string csv = "scan,t,x,y,z,roll,pitch,yaw,sigma_x,sigma_y,sigma_z\n";
  char line[320];
  for (std::size_t k = 0; k < slam.T_map_scanner.size(); ++k) {
    const Eigen::Isometry3d& T = slam.T_map_scanner[k];
    const Eigen::Vector3d p = T.translation();
    const Eigen::Vector3d a = core::rpyFromRotation(T.linear()) * (180.0 / M_PI);
    const Eigen::Vector3d s = k < sigma.size() ? sigma[k] : Eigen::Vector3d::Constant(NAN);
    std::snprintf(line, sizeof line, "%s,%.3f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f\n",
                  job.scans[k].stem.c_str(), scans[k].t_s, p.x(), p.y(), p.z(), a.x(), a.y(), a.z(),
                  s.x(), s.y(), s.z());
    csv += line;
  }
  return csv;
}

// The SLAM's objects in the map frame (anchored by the first scan's navigation pose only).
std::string objectMapCsv(const TrackingResult& slam) {
  std::string csv = "track,x,y,z,observations,first_scan,last_scan\n";
  char line[200];
  for (std::size_t t = 0; t < slam.tracks.size(); ++t) {
    const Track& track = slam.tracks[t];
    const Eigen::Vector3d& p = track.position_map;
    std::snprintf(line, sizeof line, "%zu,%.6f,%.6f,%.6f,%zu,%d,%d\n", t, p.x(), p.y(), p.z(),
                  track.observations.size(), track.observations.front().first,
                  track.observations.back().first);
    csv += line;
  }
  return csv;
}

// What runClosedLoop reads of the mission: every scan's observations read back from the scan
// pipeline's output, their positions and navigation for tracking, and the sidecars' truth.
struct MissionRead {
  std::vector<std::vector<Observation>> observations;
  std::vector<ScanObjects> objects;
  std::vector<Eigen::Isometry3d> T_true;
  std::map<int, Eigen::Vector3d> true_world;  // the objects in view, for the map figure
  std::vector<std::map<int, Eigen::Isometry3d>> true_in_scan;  // instance -> T_scanner_object
  std::vector<std::vector<TrueSighting>> in_view;  // every true object in each scan's view
  int observations_true = 0, false_detections = 0;
};

MissionRead readMission(const ClosedLoopJob& job) {
  MissionRead m;
  std::vector<core::NavigationRow> navigation;
  if (!job.navigation.empty()) navigation = core::readNavigationLog(job.navigation);
  for (const auto& s : job.scans) {
    m.observations.push_back(
        readObservations(job.recognize_dir / (s.stem + ".json"), slotNames(job)));
    const core::ScanSidecar sidecar = core::readScanSidecar(s.sidecar);
    ScanObjects o;
    o.T_world_scanner_nav = sidecar.T_world_scanner_assumed;
    o.t_s = sidecar.t_start_s;
    if (!navigation.empty() &&
        (o.t_s < navigation.front().t_s - 1e-6 || o.t_s > navigation.back().t_s + 1e-6))
      throw core::InputError(core::str("no navigation sample at scan ", s.stem, "'s start (", o.t_s,
                                       " s; the log covers ", navigation.front().t_s, " to ",
                                       navigation.back().t_s, " s)"),
                             job.navigation.string());
    if (!m.objects.empty())
      o.dvl_lost_s = core::dvlLostSeconds(navigation, m.objects.back().t_s, o.t_s);
    for (const Observation& obs : m.observations.back()) {
      o.positions.push_back(obs.position);
      o.instances.push_back(obs.instance);
      m.observations_true += obs.instance >= 0;
      m.false_detections += obs.instance < 0;
    }
    m.objects.push_back(std::move(o));
    m.T_true.push_back(sidecar.T_world_scanner_true);
    m.true_in_scan.emplace_back();
    m.in_view.emplace_back();
    for (const auto& v : sidecar.objects_in_view) {
      m.true_world.emplace(v.instance, v.T_world_object.translation());
      m.true_in_scan.back()[v.instance] = v.T_scanner_object;
      m.in_view.back().push_back({v.instance, v.class_id, v.points});
    }
  }
  return m;
}

// Every set-up's estimates per descriptor on the headline association's tracks, and their
// scores (Tables 5 and 6, by range).
std::vector<std::vector<EstimatedClasses>> estimateAndScore(const ClosedLoopJob& job,
                                                            const MissionRead& m,
                                                            const TrackingResult& tracking,
                                                            ClosedLoopResult& r) {
  const auto& observations = m.observations;
  std::vector<std::vector<EstimatedClasses>> estimates(job.setups.size());
  for (std::size_t s = 0; s < job.setups.size(); ++s) {
    if (job.ground_truth) r.scores.emplace_back();
    for (std::size_t d = 0; d < slotCount(job); ++d) {
      estimates[s].push_back(estimateClasses(observations, tracking, d, job.setups[s].models[d],
                                             job.setups[s].estimation));
      const EstimatedClasses& e = estimates[s].back();
      if (!job.ground_truth) continue;  // estimated, not scored
      r.scores[s].push_back({scoreClasses(observations, e.descriptor),
                             scoreClasses(observations, e.bayesian),
                             scoreClasses(observations, e.semantic),
                             {scoreByRange(observations, e.descriptor, job.range_edges_m),
                              scoreByRange(observations, e.bayesian, job.range_edges_m),
                              scoreByRange(observations, e.semantic, job.range_edges_m)},
                             {}});
      int k = 0;
      for (const auto* given : {&e.descriptor, &e.bayesian, &e.semantic})
        r.scores[s].back().end_to_end[k++] =
            scoreEndToEnd(observations, *given, m.in_view, job.min_points_in_view);
    }
  }

  return estimates;
}

// Each true object's final class: the last semantic estimate of its main track.
void finalClasses(const ClosedLoopJob& job, const MissionRead& m, const TrackingResult& tracking,
                  const std::vector<EstimatedClasses>& headline, ClosedLoopResult& r) {
  const auto& observations = m.observations;
  std::map<int, int> class_of;
  std::map<int, std::map<int, int>> tracks_of;  // instance -> track -> observations
  for (std::size_t k = 0; k < observations.size(); ++k)
    for (std::size_t i = 0; i < observations[k].size(); ++i) {
      const Observation& o = observations[k][i];
      if (o.instance < 0) continue;
      class_of[o.instance] = o.class_id;
      ++tracks_of[o.instance][tracking.track_of[k][i]];
    }
  std::map<int, int> seen;  // instance -> class, in view with enough points at least once
  for (const auto& scan : m.in_view)
    for (const TrueSighting& v : scan)
      if (v.points >= static_cast<std::size_t>(job.min_points_in_view))
        seen.emplace(v.instance, v.class_id);
  r.objects_in_view.assign(seen.begin(), seen.end());
  r.final_class.resize(slotCount(job));
  for (const auto& [instance, c] : class_of) {
    r.objects.emplace_back(instance, c);
    int track = -1, most = 0;
    for (const auto& [t, n] : tracks_of[instance])
      if (n > most) most = n, track = t;
    const auto& [k, i] = tracking.tracks[track].observations.back();
    for (std::size_t d = 0; d < slotCount(job); ++d)
      r.final_class[d].push_back(headline[d].semantic[k][i]);
  }
}

// metrics.json (docs/formats.md).
json metricsJson(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  json setups = json::array();
  for (std::size_t s = 0; s < job.setups.size(); ++s) {
    json per_descriptor = json::object();
    for (std::size_t d = 0; d < slotCount(job); ++d) {
      json methods = json::object();
      for (int k = 0; k < 3; ++k) {
        methods[kMethodNames[k]] = classScoresJson(method(r.scores[s][d], k));
        methods[kMethodNames[k]]["by_range"] = rangeJson(r.scores[s][d].by_range[k]);
        methods[kMethodNames[k]]["end_to_end"] = endToEndJson(r.scores[s][d].end_to_end[k]);
      }
      const ObservationModel& model = job.setups[s].models[d];
      methods["observation_model"] = observationModelJson(model);
      methods["observation_model"]["source"] = model.source;
      per_descriptor[slotName(job, d)] = methods;
    }
    const EstimationConfig& e = job.setups[s].estimation;
    setups.push_back({{"name", job.setups[s].name},
                      {"description", job.setups[s].description},
                      {"reject", e.reject},
                      {"min_prepared_points", e.min_prepared_points},
                      {"min_margin", e.min_margin},
                      {"min_group_observations", e.min_group_observations},
                      {"min_group_share", e.min_group_share},
                      {"descriptors", per_descriptor}});
  }
  json tracking_json = json::object();
  for (std::size_t a = 0; a < r.tracking_scores.size(); ++a)
    tracking_json[associationName(kAssociations[a])] = trackingJson(r.tracking_scores[a]);
  json end_of_mission = json::object();
  for (std::size_t d = 0; d < slotCount(job); ++d) {
    int right = 0;
    for (const auto& [instance, c] : r.objects_in_view)
      for (std::size_t o = 0; o < r.objects.size(); ++o)
        right += r.objects[o].first == instance && r.final_class[d][o] == c;
    const int n = static_cast<int>(r.objects_in_view.size());
    end_of_mission[slotName(job, d)] = {
        {"objects_in_view", n}, {"right", right}, {"share_right", n > 0 ? double(right) / n : 0.0}};
  }
  const EndToEndScores& seen = r.scores.back().front().end_to_end[0];
  json detection = {{"min_points_in_view", job.min_points_in_view},
                    {"sightings", seen.sightings},
                    {"detected", seen.detections},
                    {"recall", seen.detection_recall},
                    {"false_detections", r.false_detections},
                    {"false_detections_per_scan",
                     r.scans > 0 ? static_cast<double>(r.false_detections) / r.scans : 0.0}};
  json final_objects = json::array();
  for (std::size_t o = 0; o < r.objects.size(); ++o) {
    json given = json::object();
    for (std::size_t d = 0; d < slotCount(job); ++d) given[slotName(job, d)] = r.final_class[d][o];
    final_objects.push_back(
        {{"instance", r.objects[o].first}, {"class_id", r.objects[o].second}, {"semantic", given}});
  }
  json trajectories = json::object();
  for (const auto& [name, e] : r.trajectories) trajectories[name] = trajectoryJson(e);
  const IjcbbConfig& ij = job.tracking.ijcbb;
  json settings = json::object();
  for (const auto& [k, v] : job.settings) settings[k] = v;
  return {{"settings", settings},
          {"scans", r.scans},
          {"observations", r.observations},
          {"false_detections", r.false_detections},
          {"detection", detection},
          {"objects_at_end_right", end_of_mission},
          {"association", associationName(job.association)},
          {"ijcbb",
           {{"distance_tolerance_m", ij.distance_tolerance_m},
            {"max_rotation_deg", ij.max_rotation_rad * 180.0 / M_PI},
            {"max_offset_m", ij.max_offset_m},
            {"gate_widenings", ij.gate_widenings},
            {"residual_sigma_m", ij.residual_sigma_m},
            {"residual_tie", ij.residual_tie}}},
          {"icnn_gate_m", job.tracking.icnn_gate_m},
          {"tracking", tracking_json},
          {"trajectory", trajectories},
          {"slam",
           {{"pairings_undone", r.slam_pairings_undone},
            {"reject_chi2", job.slam.reject_chi2},
            {"gate_sigmas", job.slam.gate_sigmas},
            {"window_scans", job.slam.window_scans},
            {"observation_sigma_m", job.slam.observation_sigma_m}}},
          {"setups", setups},
          {"headline_setup", job.setups.back().name},
          {"objects_at_end", final_objects},
          {"structure", structureJson(job, r)},
          {"classes", "counts: rows true class 1..6, columns given class 1..6"},
          {"version", core::version()}};
}

// Figures 12 to 14, and the rebuilt structure beside the true one.
void writeFigures(const ClosedLoopJob& job, const MissionRead& m, const ClosedLoopResult& r) {
  const auto& observations = m.observations;
  const auto& objects = m.objects;
  const auto& T_true = m.T_true;
  const std::size_t h = job.setups.size() - 1;
  for (std::size_t d = 0; d < slotCount(job); ++d) {
    const std::string slug = slotName(job, d);
    const std::string title = slotTitle(job, d);
    std::vector<std::vector<double>> model(6, std::vector<double>(6));
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) model[i][j] = 100.0 * job.setups[h].models[d].P[i][j];
    core::writePng(renderHeatmap(core::str(title, " P(Z|X) (%)"),
                                 {"the observation model of set-up '" + job.setups[h].name + "'"},
                                 job.classes, model),
                   job.out / ("heatmap-" + slug + "-model.png"));
    if (!job.ground_truth) continue;  // nothing scored
    for (int k = 0; k < 3; ++k)
      core::writePng(renderScoresHeatmap(core::str(title, " ", kMethodRows[k], " (%)"),
                                         method(r.scores[h][d], k), job.classes),
                     job.out / core::str("heatmap-", slug, "-", kMethodNames[k], ".png"));
    core::writePng(renderClassBars(title, r.scores[h][d], job.classes),
                   job.out / ("bars-" + slug + ".png"));
  }
  std::vector<Eigen::Vector3d> true_map;
  if (!objects.empty() && job.ground_truth) {
    const Eigen::Isometry3d T_map_world = objects[0].T_world_scanner_nav * T_true[0].inverse();
    for (const auto& [instance, p] : m.true_world) true_map.push_back(T_map_world * p);
  }
  core::writePng(renderObjectMaps(observations, r.tracking[1], r.tracking[0], true_map),
                 job.out / "map.png");
  std::vector<TrajectoryLine> lines(4);
  lines[0].name = "truth";
  if (job.ground_truth)
    for (const auto& T : T_true) lines[0].positions.push_back(T.translation());
  const std::pair<const char*, Association> drawn[] = {{"dead reckoning", Association::kIcnn},
                                                       {"IJCBB, chained", Association::kIjcbb},
                                                       {"SLAM", Association::kSlam}};
  for (int l = 0; l < 3; ++l) {
    lines[l + 1].name = drawn[l].first;
    for (const auto& T : r.tracking[static_cast<int>(drawn[l].second)].T_map_scanner)
      lines[l + 1].positions.push_back(T.translation());
  }
  std::vector<Eigen::Vector3d> world_objects, mapped;
  for (const auto& [instance, p] : m.true_world) world_objects.push_back(p);
  for (const Track& t : r.tracking[static_cast<int>(Association::kSlam)].tracks)
    if (t.observations.size() >= 5) mapped.push_back(t.position_map);
  if (!job.ground_truth) lines.erase(lines.begin());  // no true line to draw
  core::writePng(renderTrajectories(lines, world_objects, mapped), job.out / "trajectory.png");
  for (std::size_t d = 0; d < r.twins.size(); ++d)
    if (r.twin_scores[d])
      core::writePng(renderTwin(r.twins[d], *job.truth, r.twin_scores[d]->T_world_map, job.classes),
                     job.out / core::str("twin-", slotName(job, d), ".png"));
}

}  // namespace

ClosedLoopResult runClosedLoop(const ClosedLoopJob& job) {
  PIPESCAN_CHECK(!job.setups.empty());
  for (const auto& s : job.setups) PIPESCAN_CHECK_EQ(s.models.size(), slotCount(job));
  ClosedLoopResult r;
  r.scored = job.ground_truth;
  r.scans = static_cast<int>(job.scans.size());
  for (const auto& s : job.setups) r.setups.push_back(s.name);
  const MissionRead m = readMission(job);
  r.observations = job.ground_truth ? m.observations_true : m.false_detections;
  r.false_detections = job.ground_truth ? m.false_detections : 0;
  for (Association a : kAssociations) {
    if (a == Association::kSlam) {
      const auto start = std::chrono::steady_clock::now();
      SlamResult slam = runObjectSlam(m.objects, job.slam);
      r.slam_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      r.slam_position_sigma_m = std::move(slam.position_sigma_m);
      r.slam_pairings_undone = slam.pairings_undone;
      r.tracking.push_back(std::move(slam.tracking));
    } else {
      r.tracking.push_back(trackObjects(m.objects, a, job.tracking));
    }
    if (job.ground_truth)
      r.tracking_scores.push_back(scoreTracking(m.observations, r.tracking.back(), m.T_true));
  }
  if (job.ground_truth)
    for (const auto& [name, a] :
         {std::pair{"dead_reckoning", Association::kIcnn}, std::pair{"ijcbb", Association::kIjcbb},
          std::pair{"slam", Association::kSlam}})
      r.trajectories.emplace_back(
          name, scoreTrajectory(r.tracking[static_cast<int>(a)].T_map_scanner, m.T_true));
  const TrackingResult& tracking = r.tracking[static_cast<int>(job.association)];
  const auto estimates = estimateAndScore(job, m, tracking, r);
  const auto& headline = estimates.back();
  if (job.ground_truth) finalClasses(job, m, tracking, headline, r);
  for (const EstimatedClasses& e : headline) {
    r.track_class.emplace_back();
    for (const Track& t : tracking.tracks)
      r.track_class.back().push_back(
          e.semantic[t.observations.back().first][t.observations.back().second]);
  }
  // Poses per observation against the sidecars, per track, the structure rebuilt.
  if (!job.models.empty())
    rebuildStructures(job, m.observations, tracking, headline, m.true_in_scan,
                      m.objects.empty() || !job.ground_truth
                          ? Eigen::Isometry3d::Identity()
                          : m.T_true[0] * m.objects[0].T_world_scanner_nav.inverse(),
                      r);
  fs::create_directories(job.out);
  core::writeFileAtomic(
      job.out / "metrics.json",
      (job.ground_truth ? metricsJson(job, r) : unscoredMetricsJson(job, r, structureJson(job, r)))
              .dump(1) +
          "\n");
  core::writeFileAtomic(job.out / "observations.csv",
                        observationsCsv(job, m.observations, tracking, headline));
  core::writeFileAtomic(
      job.out / "trajectory.csv",
      trajectoryCsv(job, m.objects, r.tracking[static_cast<int>(Association::kSlam)],
                    r.slam_position_sigma_m));
  core::writeFileAtomic(job.out / "slam-objects.csv",
                        objectMapCsv(r.tracking[static_cast<int>(Association::kSlam)]));
  writeFigures(job, m, r);
  core::writeFileAtomic(job.out / "report.md",
                        (job.ground_truth ? report(job, r) : unscoredReport(job, r)) + "\n" +
                            structureReport(job, r));
  return r;
}

std::string className(const ClosedLoopJob& job, int id) {
  for (const auto& c : job.classes)
    if (c.id == id) return c.name;
  return core::str("class ", id);
}

std::size_t slotCount(const ClosedLoopJob& job) {
  return job.descriptors.size() + job.classifiers.size();
}

std::string slotName(const ClosedLoopJob& job, std::size_t slot) {
  return slot < job.descriptors.size() ? descriptorName(job.descriptors[slot])
                                       : job.classifiers.at(slot - job.descriptors.size());
}

std::string slotTitle(const ClosedLoopJob& job, std::size_t slot) {
  return slot < job.descriptors.size() ? descriptorTitle(job.descriptors[slot])
                                       : job.classifiers.at(slot - job.descriptors.size());
}

std::vector<std::string> slotNames(const ClosedLoopJob& job) {
  return pipelineSlots(job.descriptors, job.classifiers);
}

PaperRow paperRow(DescriptorType descriptor, int k) {
  PaperRow p;  // the paper reports no R-Socket: class 4 stays 0
  for (const paper::ResultRow& row : paper::kTables5And6) {
    if (row.descriptor != descriptor || row.method != k) continue;
    p.average_percent = row.average_percent;
    for (std::size_t i = 0; i < 5; ++i)
      p.per_class[paper::kTable6Classes[i] - 1] = row.per_class[i];
    p.average = row.average;
  }
  return p;
}

}  // namespace pipescan::experiment
