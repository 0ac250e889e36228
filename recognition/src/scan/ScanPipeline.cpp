#include "pipescan/recognition/scan/ScanPipeline.hpp"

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

ScanRecognition recognizeScan(const Points& points, const ViewDatabase& db,
                              const PipelineConfig& config, const std::string& source) {
  checkPoints(points, source);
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
    } catch (const core::InputError& e) {
      // A crop too small to describe is an answer about this candidate, not a failed scan.
      r.classes.clear();
      r.not_described = e.reason();
    }
  });
  out.times.crops_s = clock.lap();
  return out;
}

}  // namespace pipescan::recognition
