#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/core/Progress.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/recognition/scoring/ScanEvaluation.hpp"

namespace pipescan::recognition {

/// One scan to recognise: a PCD and, for a simulated scan, its sidecar (the ground truth).
struct ScanInput {
  std::string stem;  ///< names the outputs: DIR/<stem>.json, DIR/<stem>.png
  std::filesystem::path cloud;
  std::optional<std::filesystem::path> sidecar;
};

/// `pipescan recognize`: every scan through the pipeline, in parallel, into one folder.
struct RecognizeJob {
  std::vector<ScanInput> scans;
  std::filesystem::path out;
  bool png = false;   ///< also DIR/<stem>.png, a picture like the paper's Figure 6
  bool poses = true;  ///< each described crop posed against the database's models
  PipelineConfig pipeline;
  EvaluationConfig evaluation;
};

struct RecognizeResult {
  std::vector<ScanEvaluation> evaluations;  ///< per scan, in the job's order
  EvaluationSummary summary;
  int reused = 0;  ///< scans a killed run had finished already
};

/// Runs the job. Each scan's JSON is written atomically after its picture, so a killed run
/// rerun with the same job keeps the scans it finished; the folder then receives
/// evaluation.json and evaluation.md (the summary over the labelled scans). Same bytes
/// whatever the thread count. Throws core::InputError naming the file for a bad scan.
RecognizeResult runRecognize(const ViewDatabase& db, const RecognizeJob& job,
                             core::Progress& progress = core::Progress::silent());

/// One scan's result as written to DIR/<stem>.json (without the evaluation): each crop's class
/// per descriptor, then per classifier of `classifiers` (the pipeline's, by name).
nlohmann::json recognitionJson(const ScanRecognition& result, const ViewDatabase& db,
                               const std::vector<DescriptorType>& descriptors,
                               const std::vector<std::string>& classifiers = {});
nlohmann::json evaluationJson(const ScanEvaluation& evaluation);
ScanEvaluation evaluationFromJson(const nlohmann::json& j);
nlohmann::json summaryJson(const EvaluationSummary& summary);

/// The scan seen from the sensor: planes light, other points grey, pipes blue with their
/// extremities in green, each crop in its own colour, object locations in red (Figure 6).
core::Image renderRecognition(const Points& points, const ScanRecognition& result);

}  // namespace pipescan::recognition
