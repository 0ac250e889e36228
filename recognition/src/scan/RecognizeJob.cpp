#include "pipescan/recognition/scan/RecognizeJob.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/core/Version.hpp"

namespace pipescan::core {
// Groups as the sidecars write them (connectivityName's words).
inline void to_json(nlohmann::json& j, Connectivity c) {
  j = connectivityName(c);
}
inline void from_json(const nlohmann::json& j, Connectivity& c) {
  const auto parsed = parseConnectivity(j.get<std::string>());
  if (!parsed) throw std::invalid_argument("unknown connectivity group " + j.dump());
  c = *parsed;
}
}  // namespace pipescan::core

namespace pipescan::recognition {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PlaneConfig, voxel_m, distance_threshold_m, min_share,
                                   normal_radius_m, normal_weight, max_planes, max_iterations,
                                   support_radius_m)
// The pipe settings under their flat names, as job keys have always held them (a job key is
// what a resumed run compares).
void to_json(nlohmann::json& j, const PipeConfig& c) {
  j = nlohmann::json::object();
  j["voxel_m"] = c.ransac.voxel_m;
  j["normal_radius_m"] = c.ransac.normal_radius_m;
  j["radius_m"] = c.radius_m;
  j["radius_tolerance_m"] = c.ransac.radius_tolerance_m;
  j["fit_tolerance_m"] = c.ransac.fit_tolerance_m;
  j["distance_threshold_m"] = c.ransac.distance_threshold_m;
  j["normal_weight"] = c.ransac.normal_weight;
  j["point_band_inner_m"] = c.point_band_inner_m;
  j["point_band_outer_m"] = c.point_band_outer_m;
  j["chunk_m"] = c.ransac.chunk_m;
  j["chunk_passes"] = c.ransac.chunk_passes;
  j["chunk_min_inliers"] = c.ransac.chunk_min_inliers;
  j["min_points"] = c.min_points;
  j["min_length_m"] = c.min_length_m;
  j["run_gap_m"] = c.ransac.run_gap_m;
  j["max_pipes"] = c.ransac.max_pipes;
  j["max_iterations"] = c.ransac.max_iterations;
  j["sample_distance_m"] = c.ransac.sample_distance_m;
  j["merge_angle_rad"] = c.merge.angle_rad;
  j["merge_offset_m"] = c.merge.offset_m;
  j["refit_offset_m"] = c.merge.refit_offset_m;
  j["merge_overlap_m"] = c.merge.overlap_m;
  j["fitting_step_m"] = c.cuts.step_m;
  j["proud_refit_min_m"] = c.cuts.proud_refit_min_m;
  j["fitting_jump_m"] = c.cuts.jump_m;
  j["jump_window_m"] = c.cuts.jump_window_m;
  j["jump_min_points"] = c.cuts.jump_min_points;
  j["jump_significance"] = c.cuts.jump_significance;
  j["step_long_side_m"] = c.cuts.step_long_side_m;
  j["body_min_radius_m"] = c.cuts.body_min_radius_m;
  j["body_max_length_m"] = c.cuts.body_max_length_m;
  j["step_rejoin_radius_m"] = c.cuts.step_rejoin_radius_m;
  j["piece_join_gap_m"] = c.cuts.piece_join_gap_m;
  j["max_extension_m"] = c.ends.max_extension_m;
  j["extension_stop_m"] = c.ends.extension_stop_m;
  j["interior_band_outer_m"] = c.ends.interior_band_outer_m;
  j["interior_band_inner_m"] = c.ends.interior_band_inner_m;
  j["interior_margin_m"] = c.ends.interior_margin_m;
  j["bridge_max_gap_m"] = c.bridge.max_gap_m;
  j["bridge_occluder_m"] = c.bridge.occluder_m;
  j["bridge_clearance_m"] = c.bridge.clearance_m;
  j["bridge_through_m"] = c.bridge.through_m;
  j["bridge_fitting_m"] = c.bridge.fitting_m;
  j["bridge_joint_fit_m"] = c.bridge.joint_fit_m;
  j["bridge_branch_axis_m"] = c.bridge.branch_axis_m;
  j["bridge_branch_end_m"] = c.bridge.branch_end_m;
}
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SegmentationConfig, line_distance_m, end_distance_m, min_gap_m,
                                   parallel_angle_rad, orthogonal_angle_rad, port_angle_rad,
                                   port_min_offset_m, cluster_distance_m, end_search_m,
                                   min_object_points, min_separation_m, crop_radius_m,
                                   cluster_tolerance_m, cluster_voxel_m, reach_m, socket_search_m,
                                   socket_step_m, socket_reference_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PoseConfig, classes, voxel_m, coarse_voxel_m, roll_seeds,
                                   pair_angle_tolerance_rad, coarse_seeds, coarse_iterations,
                                   coarse_distance_m, fine_iterations, fine_distance_m, inlier_m,
                                   pipe_angle_rad)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(EvaluationConfig, min_pipe_points, min_object_points,
                                   min_connected_pipe_points, match_distance_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ObjectMatch, candidate, instance, class_id, expected, error_m,
                                   purity, completeness, lost_to_pipes, true_group, found_group,
                                   predicted)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PipeMatch, label, instance, length_m, radius_m, points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ScanEvaluation, labelled, plane_surface_points,
                                   plane_surface_removed, object_points, object_points_removed,
                                   true_pipes, true_pipes_found, true_pipes_single_before,
                                   true_pipes_single_after, detections_before, detections_after,
                                   detections_after_correct, pipes, expected_objects,
                                   expected_found, candidates, false_candidates, matches)

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json vec(const Eigen::Vector3f& v) {
  return {v.x(), v.y(), v.z()};
}

json jobKey(const ViewDatabase& db, const RecognizeJob& job) {
  json scans = json::array();
  for (const ScanInput& s : job.scans) scans.push_back({s.stem, fs::absolute(s.cloud).string()});
  json descriptors = json::array();
  for (DescriptorType t : job.pipeline.descriptors) descriptors.push_back(descriptorName(t));
  json key = {{"database", fs::absolute(db.dir).string()},
              {"database_key", core::readFile(db.dir / "database.key")},
              {"scans", scans},
              {"png", job.png},
              {"planes", job.pipeline.planes},
              {"pipes", job.pipeline.pipes},
              {"segmentation", job.pipeline.segmentation},
              {"descriptors", descriptors},
              {"k", job.pipeline.classify.k},
              {"poses", job.poses ? json(job.pipeline.pose) : json(false)},
              {"evaluation", job.evaluation},
              {"version", core::version()}};
  // A classifier is known by its name: a changed one needs a new name (or a new folder).
  if (!job.pipeline.classifiers.empty())
    key["classifiers"] = classifierNames(job.pipeline.classifiers);
  if (const auto f = classifierFingerprints(job.pipeline.classifiers); !f.empty())
    key["classifier_fingerprints"] = f;
  return key;
}

// A finished scan from a killed run: its JSON parses and carries this job's key.
std::optional<ScanEvaluation> finished(const fs::path& file, const std::string& key, bool png,
                                       const fs::path& picture) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  if (png && !fs::is_regular_file(picture, ec)) return std::nullopt;
  try {
    const json j = json::parse(core::readFile(file));
    if (j.at("job").get<std::string>() != key) return std::nullopt;
    return evaluationFromJson(j.at("evaluation"));
  } catch (const std::exception&) {
    return std::nullopt;  // damaged: made again
  }
}

std::string markdown(const EvaluationSummary& s, const RecognizeJob& job) {
  std::string out = "# Scan pipeline evaluation\n\n";
  out += core::str(job.scans.size(), " scans, ", s.scans,
                   " of them labelled; made by `pipescan recognize` (the targets beside the "
                   "figures; the paper on real data: 51 % mean recall with CVFH).\n\n```\n");
  out += evaluationTable(s);
  out += "```\n";
  return out;
}

}  // namespace

json recognitionJson(const ScanRecognition& r, const ViewDatabase& db,
                     const std::vector<DescriptorType>& descriptors,
                     const std::vector<std::string>& classifiers) {
  json planes = json::array();
  for (const Plane& p : r.planes.planes)
    planes.push_back(
        {{"coefficients",
          {p.coefficients[0], p.coefficients[1], p.coefficients[2], p.coefficients[3]}},
         {"points", p.points}});
  auto pipeJson = [](const Pipe& p) {
    return json{{"point", vec(p.point)},  {"direction", vec(p.direction)},
                {"radius_m", p.radius},   {"ends", {vec(p.ends[0]), vec(p.ends[1])}},
                {"length_m", p.length()}, {"inliers", p.inliers.size()}};
  };
  json pipes = json::array();
  for (const Pipe& p : r.pipes.pipes) pipes.push_back(pipeJson(p));
  json objects = json::array();
  for (const RecognisedObject& o : r.objects) {
    const ObjectCandidate& c = o.candidate;
    json recognition = json::object();
    for (std::size_t d = 0; d < o.classes.size(); ++d) {
      const Classification& k = *o.classes[d];
      json ranking = json::array();
      for (const ClassScore& s : k.ranking)
        ranking.push_back({{"class_id", s.class_id},
                           {"class", db.objectClass(s.class_id).name},
                           {"distance", s.distance},
                           {"votes", s.votes}});
      if (d >= descriptors.size()) {  // a classifier's: its distance is 1 / share of its scores
        recognition[classifiers.at(d - descriptors.size())] = {
            {"class_id", k.class_id},
            {"class", db.objectClass(k.class_id).name},
            {"distance", k.distance},
            {"ranking", ranking}};
        continue;
      }
      recognition[descriptorName(descriptors[d])] = {{"class_id", k.class_id},
                                                     {"class", db.objectClass(k.class_id).name},
                                                     {"distance", k.distance},
                                                     {"view", db.views[k.view].cloud},
                                                     {"ranking", ranking}};
    }
    json j = {{"position_m", vec(c.position)},
              {"at_intersection", c.at_intersection},
              {"pipes", c.pipes},
              {"ports", c.ports},
              {"collinear_pairs", c.collinear_pairs},
              {"orthogonal_pairs", c.orthogonal_pairs},
              {"group", c.group},
              {"crop_points", c.crop.size()},
              {"prepared_points", o.prepared_points},
              {"recognition", recognition}};
    if (!o.not_described.empty()) j["not_described"] = o.not_described;
    if (!o.poses.empty()) {
      json poses = json::array();
      for (const ObjectPose& p : o.poses) {
        json pose = core::poseJson(p.T_sensor_object);
        pose["class_id"] = p.class_id;
        pose["rms_m"] = p.rms_m;
        pose["overlap"] = p.overlap;
        pose["pipe_angle_deg"] = p.pipe_angle_rad * 180.0 / M_PI;
        pose["seeds"] = p.seeds;
        poses.push_back(pose);
      }
      j["poses"] = poses;  // T_sensor_object per class given
    }
    objects.push_back(j);
  }
  return {{"planes", planes},
          {"detections_before_merging", r.pipes.detections.size()},
          {"pipes", pipes},
          {"objects", objects}};
}

json evaluationJson(const ScanEvaluation& e) {
  return e;
}
ScanEvaluation evaluationFromJson(const json& j) {
  return j.get<ScanEvaluation>();
}

json summaryJson(const EvaluationSummary& s) {
  json confusion = json::object();
  for (std::size_t d = 0; d < s.descriptors.size(); ++d)
    confusion[descriptorName(s.descriptors[d])] = {{"counts", s.confusion[d]},
                                                   {"not_described", s.not_described[d]},
                                                   {"mean_recall_percent", s.mean_recall[d]}};
  return {{"scans", s.scans},
          {"candidates", s.totals.candidates},
          {"expected_objects", s.totals.expected_objects},
          {"plane_points_removed", s.plane_removed},
          {"object_points_lost_to_planes", s.object_lost},
          {"pipe_recall", s.pipe_recall},
          {"pipe_precision", s.pipe_precision},
          {"pipes_found_once_before_merging", s.single_before},
          {"pipes_found_once_after_merging", s.single_after},
          {"object_recall", s.object_recall},
          {"false_candidate_share", s.false_share},
          {"median_localisation_error_m", s.median_error_m},
          {"median_crop_purity", s.median_purity},
          {"median_crop_completeness", s.median_completeness},
          {"median_object_points_taken_as_pipe_inliers", s.median_lost_to_pipes},
          {"connectivity_group_right", s.connectivity_correct},
          {"classes", "rows true class 1..6, columns recognised class 1..6"},
          {"confusion", confusion}};
}

core::Image renderRecognition(const Points& points, const ScanRecognition& r) {
  constexpr int kSize = 900;
  core::Image image(kSize, kSize, {255, 255, 255});
  // Perspective from the sensor (x right, y down, z ahead), scaled to hold every point.
  float extent = 1e-3f;
  for (const auto& p : points)
    if (p.z() > 0.05f)
      extent = std::max({extent, std::abs(p.x() / p.z()), std::abs(p.y() / p.z())});
  const float f = 0.48f * kSize / extent;
  auto pixel = [&](const Eigen::Vector3f& p, int& u, int& v) {
    if (!(p.z() > 0.05f)) return false;
    u = static_cast<int>(std::lround(kSize / 2 + f * p.x() / p.z()));
    v = static_cast<int>(std::lround(kSize / 2 + f * p.y() / p.z()));
    return u >= 0 && v >= 0 && u < kSize && v < kSize;
  };
  std::vector<core::Rgb> colour(points.size(), core::Rgb{150, 150, 150});
  for (std::size_t i = 0; i < points.size(); ++i)
    if (r.planes.plane_of[i] >= 0) colour[i] = {225, 225, 225};
  for (const Pipe& p : r.pipes.pipes)
    for (std::size_t i : p.inliers) colour[i] = {70, 110, 220};
  static const core::Rgb kPalette[] = {{230, 120, 20}, {40, 170, 60},  {170, 50, 190},
                                       {200, 40, 40},  {20, 170, 170}, {150, 110, 30},
                                       {240, 90, 160}, {90, 90, 20}};
  for (std::size_t k = 0; k < r.objects.size(); ++k)
    for (std::size_t i : r.objects[k].candidate.crop) colour[i] = kPalette[k % 8];
  int u, v;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (pixel(points[i], u, v)) image.set(u, v, colour[i]);
  for (const Pipe& p : r.pipes.pipes)
    for (const auto& e : p.ends)
      if (pixel(e, u, v)) image.fillRect(u - 3, v - 3, 7, 7, {0, 160, 0});
  for (std::size_t k = 0; k < r.objects.size(); ++k)
    if (pixel(r.objects[k].candidate.position, u, v)) {
      image.fillRect(u - 5, v - 5, 11, 11, {220, 0, 0});
      image.drawText(u + 8, v - 8, std::to_string(k), {0, 0, 0}, 2);
    }
  image.drawText(10, 10, "planes light grey, pipes blue, ends green, objects red, crops coloured",
                 {0, 0, 0}, 2);
  return image;
}

namespace {
RecognizeResult runClaimed(const ViewDatabase& db, const RecognizeJob& job, const std::string& key,
                           core::Progress& progress);
}  // namespace

RecognizeResult runRecognize(const ViewDatabase& db, const RecognizeJob& job,
                             core::Progress& progress) {
  const std::string key = core::hex64(core::fnv1a(jobKey(db, job).dump()));
  std::error_code ec;
  const bool created = !fs::exists(job.out, ec);
  core::claimOutputFolder(job.out, key, "recognize.key", {});
  try {
    return runClaimed(db, job, key, progress);
  } catch (const core::InputError&) {
    // Bad input leaves nothing behind: a folder this run made holds only its key then.
    if (created &&
        std::distance(fs::directory_iterator(job.out, ec), fs::directory_iterator()) == 1)
      fs::remove_all(job.out, ec);
    throw;
  }
}

namespace {

RecognizeResult runClaimed(const ViewDatabase& db, const RecognizeJob& job, const std::string& key,
                           core::Progress& progress) {
  RecognizeResult out;
  out.evaluations.resize(job.scans.size());
  std::vector<char> reused(job.scans.size(), 0);
  std::vector<std::optional<core::InputError>> errors(job.scans.size());
  const std::vector<ModelCloud> models =
      job.poses ? buildModelClouds(db) : std::vector<ModelCloud>{};
  progress.reset("recognize", job.scans.size());
  core::parallelFor(job.scans.size(), [&](std::size_t i) {
    const ScanInput& s = job.scans[i];
    const fs::path json_path = job.out / (s.stem + ".json");
    const fs::path png_path = job.out / (s.stem + ".png");
    try {
      if (auto done = finished(json_path, key, job.png, png_path)) {
        out.evaluations[i] = *done;
        reused[i] = 1;
        progress.advance();
        return;
      }
      const core::LabelledCloud cloud = core::readPcd(s.cloud);
      const core::ScanSidecar truth =
          s.sidecar ? core::readScanSidecar(*s.sidecar) : core::ScanSidecar{};
      const Points points = cloudPoints(cloud);
      const ScanRecognition r = recognizeScan(points, db, job.pipeline, s.cloud.string(), models);
      out.evaluations[i] = evaluateScan(cloud, truth.objects_in_view, r, job.evaluation);
      if (job.png) core::writePng(renderRecognition(points, r), png_path);
      json j = recognitionJson(r, db, job.pipeline.descriptors,
                               classifierNames(job.pipeline.classifiers));
      j["scan"] = s.cloud.filename().string();
      j["job"] = key;
      j["evaluation"] = evaluationJson(out.evaluations[i]);
      core::writeFileAtomic(json_path, j.dump(1) + "\n");
    } catch (const core::InputError& e) {
      errors[i] = e;  // the first scan's error is reported, whatever the thread count
    }
    progress.advance();
  });
  for (const auto& e : errors)
    if (e) throw *e;
  for (char r : reused) out.reused += r;
  out.summary = summarize(out.evaluations, job.pipeline.descriptors);
  if (out.summary.scans > 0) {
    json summary = summaryJson(out.summary);
    summary["evaluation"] = job.evaluation;
    core::writeFileAtomic(job.out / "evaluation.json", summary.dump(1) + "\n");
    core::writeFileAtomic(job.out / "evaluation.md", markdown(out.summary, job));
  }
  return out;
}

}  // namespace

}  // namespace pipescan::recognition
