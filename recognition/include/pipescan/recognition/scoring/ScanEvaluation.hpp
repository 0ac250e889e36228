#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"

namespace pipescan::recognition {

/// The scan pipeline scored against a labelled cloud's ground truth. Only
/// the evaluation reads the label and instance fields; the pipeline never does.
struct EvaluationConfig {
  std::size_t min_pipe_points = 300;    ///< true pipes with fewer points are not expected
  std::size_t min_object_points = 200;  ///< true objects with fewer points are not expected ...
  std::size_t min_connected_pipe_points =
      50;                          ///< ... nor those with no connected pipe this visible
  double match_distance_m = 0.15;  ///< a candidate this close to a true object's origin is it
};

/// One candidate matched to a true object.
struct ObjectMatch {
  int candidate = 0;  ///< index into ScanRecognition::objects
  int instance = 0;
  int class_id = 0;
  bool expected = false;     ///< counts toward detection recall (enough points, a pipe in view)
  double error_m = 0;        ///< candidate location to the object's origin
  double purity = 0;         ///< share of the crop's points that are the object's
  double completeness = 0;   ///< share of the object's points that are in the crop
  double lost_to_pipes = 0;  ///< share of the object's points taken as pipe inliers
  core::Connectivity true_group = core::Connectivity::kOneOrNone;
  core::Connectivity found_group = core::Connectivity::kOneOrNone;
  std::vector<int> predicted;  ///< per descriptor of the pipeline: class id, 0 if not described
};

/// What a detected pipe (after merging) is: the label and instance most of its inliers carry.
struct PipeMatch {
  unsigned label = 0;
  unsigned instance = 0;
  double length_m = 0;
  double radius_m = 0;
  std::size_t points = 0;
};

struct ScanEvaluation {
  bool labelled = false;  ///< false: the cloud has no labels, nothing below is set
  // Planes (§2.2).
  std::size_t plane_surface_points = 0, plane_surface_removed = 0;  ///< floor and wall
  std::size_t object_points = 0, object_points_removed = 0;         ///< objects lost to planes
  // Pipes (§2.3): true pipes with enough points; detections before and after Algorithm 1.
  int true_pipes = 0, true_pipes_found = 0;
  int true_pipes_single_before = 0, true_pipes_single_after = 0;  ///< found exactly once
  int detections_before = 0, detections_after = 0, detections_after_correct = 0;
  std::vector<PipeMatch> pipes;  ///< per detected pipe after merging
  // Objects (§2.4).
  int expected_objects = 0, expected_found = 0;
  int candidates = 0, false_candidates = 0;
  std::vector<ObjectMatch> matches;
};

/// Scores one scan. `truth` holds the sidecar's objects in view (their origins); objects with
/// labelled points that it lacks are placed at the centroid of their points.
ScanEvaluation evaluateScan(const core::LabelledCloud& cloud,
                            const std::vector<core::ObjectInView>& truth,
                            const ScanRecognition& result, const EvaluationConfig& config = {});

/// Many scans' evaluations added up (in the order given), with the medians and the class
/// confusion of the expected objects' crops per descriptor.
struct EvaluationSummary {
  int scans = 0;
  ScanEvaluation totals;                      ///< counts summed (matches concatenated)
  double plane_removed = 0, object_lost = 0;  ///< shares
  double pipe_recall = 0, pipe_precision = 0, single_before = 0, single_after = 0;
  double object_recall = 0, false_share = 0;
  double median_error_m = 0, median_purity = 0, median_completeness = 0, median_lost_to_pipes = 0;
  double connectivity_correct = 0;  ///< share of matches whose group equals the truth's
  std::vector<DescriptorType> descriptors;
  std::vector<std::array<std::array<int, 6>, 6>> confusion;  ///< [descriptor][true-1][found-1]
  std::vector<int> not_described;  ///< per descriptor: expected objects whose crop was not
  /// Mean of the per-class recalls over the classes present, percent, per descriptor.
  std::vector<double> mean_recall;
};

EvaluationSummary summarize(const std::vector<ScanEvaluation>& scans,
                            const std::vector<DescriptorType>& descriptors);

/// The summary as a table for the terminal, with the speed and recall targets beside the figures.
std::string evaluationTable(const EvaluationSummary& summary);

}  // namespace pipescan::recognition
