#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/recognition/pose/ObjectPose.hpp"
#include "pipescan/recognition/scan/CropClassifier.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"
#include "pipescan/recognition/scan/Planes.hpp"
#include "pipescan/recognition/scan/Segmentation.hpp"

namespace pipescan::recognition {

/// The scan pipeline of Figure 1 (§2.2 to §2.5): planes, pipes, semantic segmentation, then
/// every crop described and classified against a view database.
struct PipelineConfig {
  PlaneConfig planes;
  PipeConfig pipes;
  SegmentationConfig segmentation;
  std::vector<DescriptorType> descriptors = {DescriptorType::kCvfh, DescriptorType::kOurCvfh};
  ClassifyConfig classify;
  PoseConfig pose;  ///< used when recognizeScan is given the models
  /// Classifiers from outside, each asked for every crop the descriptors describe; their
  /// answers follow the descriptors' in RecognisedObject::classes.
  std::vector<CropClassifier> classifiers;
};

/// One candidate and what recognition made of it.
struct RecognisedObject {
  ObjectCandidate candidate;
  std::size_t prepared_points = 0;  ///< after the database's preprocessing
  /// Per descriptor of the config, in its order, then per classifier; empty when the crop
  /// could not be described.
  std::vector<std::optional<Classification>> classes;
  std::string not_described;  ///< why, when it was not
  /// The crop's pose for each class the descriptors gave it (first given first).
  std::vector<ObjectPose> poses;
};

/// Wall-clock seconds per stage (for `pipescan bench pipeline`; never written into data files).
struct PipelineTimes {
  double planes_s = 0, pipes_s = 0, segmentation_s = 0;
  double crops_s = 0;  ///< every crop preprocessed, described and classified (in parallel)
  double poses_s = 0;  ///< every described crop posed (with models only)
};

struct ScanRecognition {
  PlaneResult planes;
  PipeResult pipes;
  std::vector<RecognisedObject> objects;
  PipelineTimes times;
};

/// Runs the whole pipeline on one scan's points (sensor frame, sensor at the origin). Crops are
/// preprocessed and described with the database's own settings (a crop described otherwise
/// would be compared with views it does not resemble). With `models` (buildModelClouds of
/// the same database) each described crop is also posed for every class it was given.
/// `source` names the scan in errors.
ScanRecognition recognizeScan(const Points& points, const ViewDatabase& db,
                              const PipelineConfig& config = {}, const std::string& source = "scan",
                              const std::vector<ModelCloud>& models = {});

/// The PoseQuery of a candidate: its location, the directions of the pipes that enter it
/// (from the extremity nearest it toward the other) and the matched view's pose.
PoseQuery poseQuery(const ObjectCandidate& candidate, const std::vector<Pipe>& pipes,
                    const std::optional<Eigen::Isometry3d>& view_guess);

}  // namespace pipescan::recognition
