#include "pipescan/recognition/scan/ScanPipeline.hpp"

#include <algorithm>
#include <chrono>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition {
namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

PoseQuery poseQuery(const ObjectCandidate& candidate, const std::vector<Pipe>& pipes,
                    const std::optional<Eigen::Isometry3d>& view_guess) {
  PoseQuery q;
  q.position = candidate.position;
  q.at_intersection = candidate.at_intersection;
  q.view_guess = view_guess;
  for (int i : candidate.pipes) {
    const Pipe& p = pipes[static_cast<std::size_t>(i)];
    const bool first_nearer =
        (p.ends[0] - candidate.position).norm() <= (p.ends[1] - candidate.position).norm();
    const Eigen::Vector3f d = first_nearer ? p.ends[1] - p.ends[0] : p.ends[0] - p.ends[1];
    if (d.norm() > 1e-6f) {
      q.pipe_directions.push_back(d.normalized());
      q.pipe_ends.push_back(first_nearer ? p.ends[0] : p.ends[1]);
    }
  }
  return q;
}

ScanRecognition recognizeScan(const Points& points, const ViewDatabase& db,
                              const PipelineConfig& config, const std::string& source,
                              const std::vector<ModelCloud>& models) {
  checkPoints(points, source);
  for (DescriptorType t : config.descriptors) requireDescriptor(db, t);
  ScanRecognition out;
  Stopwatch clock;
  out.planes = segmentPlanes(points, config.planes);  // §2.2
  out.times.planes_s = clock.lap();
  out.pipes = detectPipes(points, out.planes.remaining, config.pipes);  // §2.3
  out.times.pipes_s = clock.lap();
  const auto candidates =
      segmentObjects(points, out.planes.remaining, out.pipes.pipes, config.segmentation);  // §2.4
  out.times.segmentation_s = clock.lap();
  // §2.5: the crops are independent, so they are described side by side; each result has its
  // slot, so the output does not depend on the threads.
  out.objects.resize(candidates.size());
  core::parallelFor(candidates.size(), [&](std::size_t k) {
    const ObjectCandidate& c = candidates[k];
    RecognisedObject& r = out.objects[k];
    r.candidate = c;
    Points crop;
    crop.reserve(c.crop.size());
    for (std::size_t i : c.crop) crop.push_back(points[i]);
    try {
      if (crop.empty()) throw core::InputError("the crop has no points");
      const PreparedCloud prepared = preprocess(crop, db.config.preprocess);
      r.prepared_points = prepared.points.size();
      for (DescriptorType t : config.descriptors)
        r.classes.push_back(
            classify(describe(prepared, t, db.config.descriptors), db, t, config.classify));
      const std::string crop_id = core::str(source, " crop ", k);
      for (const CropClassifier& c : config.classifiers)
        r.classes.push_back(classificationFromScores(c.classify(crop, crop_id), c.name, crop_id));
    } catch (const core::InputError& e) {
      // A crop too small to describe is an answer about this candidate, not a failed scan.
      r.classes.clear();
      r.not_described = e.reason();
    }
  });
  out.times.crops_s = clock.lap();

  // Each described crop posed for the classes it was given (the first descriptor's
  // matched view as a guess), then the next ones of the first descriptor's ranking; every
  // (crop, class) pair is a task of its own, its result in its slot.
  struct PoseTask {
    std::size_t object;
    const ModelCloud* model;
    std::optional<Eigen::Isometry3d> guess;
  };
  std::vector<PoseTask> tasks;
  for (std::size_t k = 0; k < out.objects.size() && !models.empty(); ++k) {
    const RecognisedObject& r = out.objects[k];
    if (r.classes.empty()) continue;
    std::vector<int> wanted;
    auto want = [&](int class_id, std::optional<Eigen::Isometry3d> guess) {
      if (static_cast<int>(wanted.size()) >= config.pose.classes ||
          std::find(wanted.begin(), wanted.end(), class_id) != wanted.end())
        return;
      wanted.push_back(class_id);
      const auto model = std::find_if(models.begin(), models.end(),
                                      [&](const ModelCloud& m) { return m.class_id == class_id; });
      if (model != models.end()) tasks.push_back({k, &*model, guess});
    };
    for (const auto& c : r.classes)
      want(c->class_id, c->from_view
                            ? std::optional<Eigen::Isometry3d>(db.views[c->view].T_sensor_object)
                            : std::nullopt);
    for (const ClassScore& c : r.classes.front()->ranking) want(c.class_id, std::nullopt);
  }
  std::vector<ObjectPose> poses(tasks.size());
  core::parallelFor(tasks.size(), [&](std::size_t t) {
    const ObjectCandidate& c = out.objects[tasks[t].object].candidate;
    Points crop;
    crop.reserve(c.crop.size());
    for (std::size_t i : c.crop) crop.push_back(points[i]);
    poses[t] = estimatePose(crop, poseQuery(c, out.pipes.pipes, tasks[t].guess), *tasks[t].model,
                            config.pose);
  });
  for (std::size_t t = 0; t < tasks.size(); ++t)
    out.objects[tasks[t].object].poses.push_back(poses[t]);
  out.times.poses_s = clock.lap();
  return out;
}

}  // namespace pipescan::recognition
