// Class scores (accuracy, recall, precision) and tracking scores against hand counts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/recognition/estimation/ClassEstimation.hpp"
#include "pipescan/recognition/estimation/ObjectEstimation.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"
#include "pipescan/recognition/tracking/Ijcbb.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan {
namespace {

namespace fs = std::filesystem;

TEST(Scoring, AccuracyRecallAndPrecisionByHand) {
  // Class 1: 3 observations given 1, 1, 6; class 6: 1 observation given 6; one false detection
  // given 6. Class 1: recall 2/3, precision 2/2; class 6: recall 1/1, precision 1/3.
  std::vector<std::vector<recognition::Observation>> scans(1);
  std::vector<std::vector<int>> given(1);
  auto add = [&](int truth, int g) {
    recognition::Observation o;
    o.class_id = truth;
    o.instance = truth > 0 ? truth : -1;
    scans[0].push_back(o);
    given[0].push_back(g);
  };
  add(1, 1), add(1, 1), add(1, 6), add(6, 6), add(0, 6);
  const auto s = recognition::scoreClasses(scans, given);
  EXPECT_EQ(s.observations, 4);
  EXPECT_EQ(s.false_detections, 1);
  EXPECT_DOUBLE_EQ(s.recall[0], 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(s.recall[5], 1.0);
  EXPECT_DOUBLE_EQ(s.precision[5], 1.0 / 3);
  // Accuracy over all 5: class 1 wrong once (FN), class 6 wrong twice (FP).
  EXPECT_DOUBLE_EQ(s.accuracy[0], 4.0 / 5);
  EXPECT_DOUBLE_EQ(s.accuracy[5], 3.0 / 5);
  EXPECT_FALSE(s.present[1]);
  EXPECT_DOUBLE_EQ(s.mean_recall_percent, (200.0 / 3 + 100.0) / 2);
}

TEST(Scoring, TrackingCountsPairingsPurityAndFragmentation) {
  // Two scans of objects 1 and 2; the tracker swapped them in the second scan.
  std::vector<std::vector<recognition::Observation>> scans(
      2, std::vector<recognition::Observation>(2));
  scans[0][0].instance = scans[1][0].instance = 1;
  scans[0][1].instance = scans[1][1].instance = 2;
  recognition::TrackingResult t;
  t.tracks.resize(2);
  t.tracks[0].observations = {{0, 0}, {1, 1}};
  t.tracks[1].observations = {{0, 1}, {1, 0}};
  t.track_of = {{0, 1}, {1, 0}};
  const auto s = recognition::scoreTracking(scans, t, {});
  EXPECT_EQ(s.pairings, 2);
  EXPECT_EQ(s.pairings_correct, 0);
  EXPECT_EQ(s.pairings_possible, 2);
  EXPECT_DOUBLE_EQ(s.purity, 0.5);
  EXPECT_DOUBLE_EQ(s.fragmentation, 2.0);
}

TEST(Scoring, EndToEndCountsMissedObjectsAsWrong) {
  // Scan 0 sees objects 1 (Elbow, 500 points), 2 (Ball-Valve, 300) and 3 (R-Tee, 150: under
  // the 200 of a sighting); the pipeline cropped 1 and 3 and a false detection. Scan 1 sees 1
  // and 2, both cropped.
  auto obs = [](int instance, int class_id) {
    recognition::Observation o;
    o.instance = instance;
    o.class_id = class_id;
    return o;
  };
  const std::vector<std::vector<recognition::Observation>> scans = {
      {obs(1, 2), obs(-1, 0), obs(3, 3)}, {obs(2, 1), obs(1, 2)}};
  const std::vector<std::vector<recognition::TrueSighting>> in_view = {
      {{1, 2, 500}, {2, 1, 300}, {3, 3, 150}}, {{1, 2, 500}, {2, 1, 300}}};
  // The method: object 1 right in scan 0 and wrong in scan 1, object 2 right in scan 1.
  const std::vector<std::vector<int>> given = {{2, 5, 3}, {1, 6}};
  const auto e = recognition::scoreEndToEnd(scans, given, in_view, 200);
  EXPECT_EQ(e.sightings, 4);   // object 3 has too few points to count
  EXPECT_EQ(e.detections, 3);  // object 2 missed in scan 0
  EXPECT_EQ(e.right, 2);
  EXPECT_DOUBLE_EQ(e.detection_recall, 0.75);
  EXPECT_DOUBLE_EQ(e.recognition, 0.5);
  EXPECT_EQ(e.in_view[1], 2);  // Elbow: 2 sightings, 1 right
  EXPECT_EQ(e.correct[1], 1);
  EXPECT_EQ(e.in_view[0], 2);  // Ball-Valve: missed once, right once
  EXPECT_EQ(e.correct[0], 1);
  EXPECT_DOUBLE_EQ(e.mean_class_recognition, 0.5);
  // The paper's measure over the same views counts only what was detected: 2 of 3 right.
  const auto paper = recognition::scoreClasses(scans, given);
  EXPECT_EQ(paper.observations, 4);  // object 3 included: it was detected
}

TEST(Scoring, PairingsWithFalseDetectionsCountAsWrongOverAll) {
  // Object 1 in both scans, and a false detection in both that the tracker paired too.
  std::vector<std::vector<recognition::Observation>> scans(
      2, std::vector<recognition::Observation>(2));
  scans[0][0].instance = scans[1][0].instance = 1;
  recognition::TrackingResult t;
  t.tracks.resize(2);
  t.tracks[0].observations = {{0, 0}, {1, 0}};
  t.tracks[1].observations = {{0, 1}, {1, 1}};
  t.track_of = {{0, 1}, {0, 1}};
  const auto s = recognition::scoreTracking(scans, t, {});
  EXPECT_EQ(s.pairings, 1);
  EXPECT_EQ(s.pairings_correct, 1);
  EXPECT_EQ(s.pairings_with_false, 1);
  EXPECT_DOUBLE_EQ(s.pairing_precision, 1.0);
  EXPECT_DOUBLE_EQ(s.pairing_precision_all, 0.5);
}

}  // namespace
}  // namespace pipescan
