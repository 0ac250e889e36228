// Bayesian (Algorithm 4) and semantic (Algorithm 5, Table 4) estimation, and the observation
// model P(Z|X): computed by hand, per margin band, written and read back.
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
using Eigen::Isometry3d;
using Eigen::Vector3d;

recognition::ObservationModel smallModel() {
  // Class 1 is recognised as 1 with 0.6, as 6 with 0.3; class 6 as 6 with 0.5, as 1 with 0.4;
  // the rest spread evenly.
  recognition::ObservationModel m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m.P[i][j] = i == j ? 0.5 : 0.1;
  m.P[0] = {0.6, 0.025, 0.025, 0.025, 0.025, 0.3};
  m.P[5] = {0.4, 0.025, 0.025, 0.025, 0.025, 0.5};
  return m;
}

TEST(Bayes, PosteriorMatchesTheHandComputedOne) {
  // Algorithm 4 with a uniform prior, observations z = 6 then z = 1:
  // P(X = 1) ~ 0.3 * 0.6 = 0.18, P(X = 6) ~ 0.5 * 0.4 = 0.20, P(X = 2..5) ~ 0.1 * 0.1 = 0.01.
  const auto m = smallModel();
  recognition::ClassPosterior p;
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 0);
  p.update(m.P, 6);
  p.update(m.P, 1);
  const auto P = p.probabilities({1, 2, 3, 4, 5, 6});
  const double sum = 0.18 + 0.20 + 4 * 0.01;
  EXPECT_NEAR(P[0], 0.18 / sum, 1e-12);
  EXPECT_NEAR(P[5], 0.20 / sum, 1e-12);
  EXPECT_NEAR(P[2], 0.01 / sum, 1e-12);
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 6);
  // A third z = 1: 0.108 against 0.08, class 1 now.
  p.update(m.P, 1);
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 1);
  // Two hundred observations do not underflow (logs).
  for (int k = 0; k < 200; ++k) p.update(m.P, 1);
  EXPECT_NEAR(p.probabilities({1, 2, 3, 4, 5, 6})[0], 1.0, 1e-9);
}

TEST(Semantic, ConnectivityRestrictsTheClassesAsTable4Says) {
  using core::Connectivity;
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kThreePipes), (std::vector<int>{3, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kTwoOrthogonal),
            (std::vector<int>{2, 3, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kTwoCollinear),
            (std::vector<int>{1, 3, 5, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kOneOrNone).size(), 6u);
  recognition::ConnectivityEvidence e;
  e.add(Connectivity::kOneOrNone);
  EXPECT_EQ(e.compatible().size(), 6u);
  e.add(Connectivity::kTwoCollinear);
  EXPECT_EQ(e.compatible(), (std::vector<int>{1, 3, 5, 6}));
  EXPECT_EQ(e.compatible(2).size(), 6u);  // seen once: not yet with two required
  // Seen with two orthogonal pipes too: a tee whose third pipe was out of view before.
  e.add(Connectivity::kTwoOrthogonal);
  EXPECT_EQ(e.compatible(), (std::vector<int>{3, 6}));
  // The Bayesian estimate of the hand-computed case picks 6 among all, and among {2, 3} (no
  // observation favours either) the lower id.
  const auto m = smallModel();
  recognition::ClassPosterior p;
  p.update(m.P, 6);
  p.update(m.P, 1);
  EXPECT_EQ(p.mostLikely({1, 3, 5}), 1);
  EXPECT_EQ(p.mostLikely({2, 3}), 2);
  const auto P = p.probabilities({1, 3, 5});
  EXPECT_NEAR(P[0] + P[2] + P[4], 1.0, 1e-12);
  EXPECT_EQ(P[5], 0.0);
}

TEST(Estimation, EachMethodGivesItsClassPerObservation) {
  // One object (a Ball-Valve, connected to 2 collinear pipes) seen three times: recognised as
  // 6, 6, 1. The descriptor says 6, 6, 1; Bayes 6, 6, 6 (below); semantic the same, 1 and 6
  // both being compatible with 2 collinear pipes.
  std::vector<std::vector<recognition::Observation>> scans(3);
  const int z[] = {6, 6, 1};
  recognition::ScanObjects s;
  std::vector<recognition::ScanObjects> objects;
  for (int k = 0; k < 3; ++k) {
    recognition::Observation o;
    o.group = core::Connectivity::kTwoCollinear;
    o.described = {z[k]};
    o.margin = {1.5};
    o.prepared_points = 500;
    o.instance = 7;
    o.class_id = 1;
    scans[k].push_back(o);
    s.positions = {Vector3d(0, 0, 2)};
    s.instances = {7};
    objects.push_back(s);
  }
  const auto tracking = recognition::trackObjects(objects, recognition::Association::kTruth);
  ASSERT_EQ(tracking.tracks.size(), 1u);
  const auto e = recognition::estimateClasses(scans, tracking, 0, smallModel());
  EXPECT_EQ(e.descriptor, (std::vector<std::vector<int>>{{6}, {6}, {1}}));
  // z = 6, 6: P(1) ~ 0.09, P(6) ~ 0.25; then z = 1: 0.054 against 0.1.
  EXPECT_EQ(e.bayesian, (std::vector<std::vector<int>>{{6}, {6}, {6}}));
  EXPECT_EQ(e.semantic, e.bayesian);
  // Rejection leaves out views with a margin under its threshold.
  scans[0][0].margin = {1.01};
  scans[1][0].margin = {1.01};
  recognition::EstimationConfig reject;
  reject.reject = true;
  const auto r = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(r.used, (std::vector<std::vector<char>>{{0}, {0}, {1}}));
  // Until a view is kept the track gives the descriptor's class; then the posterior's.
  EXPECT_EQ(r.bayesian, (std::vector<std::vector<int>>{{6}, {6}, {1}}));
  recognition::EstimationConfig nothing_before = reject;
  nothing_before.descriptor_until_kept = false;
  const auto n = recognition::estimateClasses(scans, tracking, 0, smallModel(), nothing_before);
  EXPECT_EQ(n.bayesian, (std::vector<std::vector<int>>{{0}, {0}, {1}}));
  EXPECT_EQ(n.semantic, n.bayesian);
  // The semantic estimate: a 3-pipe object cannot be a Ball-Valve.
  for (auto& scan : scans) scan[0].group = core::Connectivity::kThreePipes;
  // Bayes alone, from z = 1: class 1 (0.6); among {3, 6} z = 1 says 6 (0.4 against 0.1).
  const auto sem = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(sem.bayesian[2][0], 1);
  EXPECT_EQ(sem.semantic[2][0], 6);
  // Before a view is kept, a descriptor class the groups rule out is no estimate.
  scans[0][0].described = {1};
  const auto ruled_out = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(ruled_out.bayesian[0][0], 1);
  EXPECT_EQ(ruled_out.semantic[0][0], 0);
  EXPECT_EQ(ruled_out.semantic[1][0], 6);
}

// A model whose two margin bands disagree, P(Z, B | X) with half of every class's views in
// each band: a sure view (margin 1.2 or more) of class 1 is class 1 with 0.9 of the band's
// mass; an unsure one is 1 or 6 alike (0.45 each) whatever the class is.
recognition::ObservationModel bandedModel() {
  recognition::ObservationModel m = smallModel();
  recognition::ObservationModel::Band unsure{1.05, 10, {}}, sure{1.2, 10, {}};
  for (int i = 0; i < 6; ++i) {
    unsure.P[i] = {0.225, 0.0125, 0.0125, 0.0125, 0.0125, 0.225};
    for (int j = 0; j < 6; ++j) sure.P[i][j] = i == j ? 0.45 : 0.01;
  }
  m.bands = {unsure, sure};
  return m;
}

TEST(Estimation, EachViewIsReadThroughItsMarginsBand) {
  const auto m = bandedModel();
  EXPECT_EQ(&m.forMargin(1.0), &m.bands[0].P);  // below every band: the first
  EXPECT_EQ(&m.forMargin(1.1), &m.bands[0].P);
  EXPECT_EQ(&m.forMargin(1.2), &m.bands[1].P);
  EXPECT_EQ(&m.forMargin(9.0), &m.bands[1].P);
  recognition::ObservationModel plain = m;
  plain.bands.clear();
  EXPECT_EQ(&plain.forMargin(9.0), &plain.P);
  // One object seen as 6 twice without margin (1.1), then as 1 with a clear one (1.6).
  std::vector<std::vector<recognition::Observation>> scans(3);
  std::vector<recognition::ScanObjects> objects;
  const int z[] = {6, 6, 1};
  const double margin[] = {1.1, 1.1, 1.6};
  for (int k = 0; k < 3; ++k) {
    recognition::Observation o;
    o.described = {z[k]};
    o.margin = {margin[k]};
    o.prepared_points = 500;
    o.instance = 3;
    o.class_id = 1;
    scans[k].push_back(o);
    recognition::ScanObjects s;
    s.positions = {Vector3d(0, 0, 2)};
    s.instances = {3};
    objects.push_back(s);
  }
  const auto tracking = recognition::trackObjects(objects, recognition::Association::kTruth);
  recognition::EstimationConfig reject;
  reject.reject = true;
  // Through the bands the unsure views favour nothing and the sure one decides: class 1.
  const auto banded = recognition::estimateClasses(scans, tracking, 0, m, reject);
  EXPECT_EQ(banded.bayesian[2][0], 1);
  // One matrix for all (smallModel): 0.3 * 0.3 * 0.6 = 0.054 for 1 against 0.1 for 6.
  const auto one = recognition::estimateClasses(scans, tracking, 0, plain, reject);
  EXPECT_EQ(one.bayesian[2][0], 6);
}

TEST(ObservationModel, IsCountedOnTheViewsThatCountPerMarginBand) {
  // Scan 0: an Elbow taken for a 3-Way without margin, an Elbow right with a clear one, a
  // crop not described, a false detection. Scan 1: an Elbow right, too small to count.
  auto view = [](int class_id, int described, double margin, std::size_t points) {
    recognition::Observation o;
    o.class_id = class_id;
    o.described = {described};
    o.margin = {margin};
    o.prepared_points = points;
    return o;
  };
  const std::vector<std::vector<recognition::Observation>> scans = {
      {view(2, 6, 1.1, 400), view(2, 2, 1.5, 400), view(3, 0, 1.0, 400), view(0, 1, 2.0, 400)},
      {view(2, 2, 2.0, 100)}};
  // Every described view of known class, one matrix: Elbow rows 1 x 6 and 2 x 2.
  const auto every = recognition::measureObservationModel(scans, 0, {}, {}, "test");
  EXPECT_TRUE(every.bands.empty());
  EXPECT_DOUBLE_EQ(every.P[1][1], 3.0 / 9);
  EXPECT_DOUBLE_EQ(every.P[1][5], 2.0 / 9);
  EXPECT_DOUBLE_EQ(every.P[2][2], 1.0 / 6);  // the R-Tee crop was not described
  EXPECT_EQ(every.source, "test");
  // The views rejection keeps (150 points, margin 1.05), in bands from 1.05 and from 1.2.
  recognition::EstimationConfig reject;
  reject.reject = true;
  const auto banded = recognition::measureObservationModel(scans, 0, reject, {1.2}, "test");
  ASSERT_EQ(banded.bands.size(), 2u);
  EXPECT_DOUBLE_EQ(banded.bands[0].min_margin, 1.05);
  EXPECT_DOUBLE_EQ(banded.bands[1].min_margin, 1.2);
  EXPECT_EQ(banded.bands[0].views, 1u);
  EXPECT_EQ(banded.bands[1].views, 1u);
  // P(Z, B | X): the Elbow row over both bands together, (1 + 6) + (1 + 6) with Laplace's one.
  EXPECT_DOUBLE_EQ(banded.bands[0].P[1][5], 2.0 / 14);
  EXPECT_DOUBLE_EQ(banded.bands[1].P[1][1], 2.0 / 14);
  for (int i = 0; i < 6; ++i) {
    double sum = 0;
    for (const auto& b : banded.bands)
      for (double v : b.P[i]) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-12) << "class " << i + 1;
  }
  EXPECT_DOUBLE_EQ(banded.P[1][1], 2.0 / 8);  // both kept views, one matrix
}

TEST(ObservationModel, LoadsWhatItWritesAndNamesABadFile) {
  test::TempDir dir;
  auto m = smallModel();
  m.source = "test";
  recognition::writeObservationModel(m, "cvfh", dir.path() / "model.json");
  const auto back = recognition::loadObservationModel(dir.path() / "model.json");
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(back.P[i][j], m.P[i][j], 1e-15);
  EXPECT_TRUE(back.bands.empty());
  // With margin bands: each band's start, views and matrix come back.
  const auto banded = bandedModel();
  recognition::writeObservationModel(banded, "cvfh", dir.path() / "banded.json");
  const auto bands = recognition::loadObservationModel(dir.path() / "banded.json");
  ASSERT_EQ(bands.bands.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b) {
    EXPECT_EQ(bands.bands[b].min_margin, banded.bands[b].min_margin);
    EXPECT_EQ(bands.bands[b].views, banded.bands[b].views);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(bands.bands[b].P[i][j], banded.bands[b].P[i][j], 1e-15);
  }
  // Bands normalised one by one (P(Z | X, B)) are refused: a class's cells sum to 2.
  auto conditional = banded;
  for (auto& b : conditional.bands)
    for (auto& row : b.P)
      for (double& v : row) v *= 2;
  recognition::writeObservationModel(conditional, "cvfh", dir.path() / "conditional.json");
  try {
    (void)recognition::loadObservationModel(dir.path() / "conditional.json");
    ADD_FAILURE() << "a model of P(Z | X, B) per band loaded";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("over the bands, not 1"), std::string::npos) << e.what();
  }
  // Bands out of order are refused, naming the key.
  std::string text = core::readFile(dir.path() / "banded.json");
  const auto at = text.find("\"min_margin\": 1.2");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, std::string("\"min_margin\": 1.2").size(), "\"min_margin\": 1.0");
  core::writeFileAtomic(dir.path() / "unordered.json", text);
  try {
    recognition::loadObservationModel(dir.path() / "unordered.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bands[1].min_margin"), std::string::npos) << e.what();
  }
  // A negative count of views is refused too (it would read as a huge one).
  text = core::readFile(dir.path() / "banded.json");
  const auto views = text.find("\"views\": 10");
  ASSERT_NE(views, std::string::npos) << text;
  text.replace(views, std::string("\"views\": 10").size(), "\"views\": -3");
  core::writeFileAtomic(dir.path() / "negative.json", text);
  EXPECT_THROW(recognition::loadObservationModel(dir.path() / "negative.json"), core::InputError);
  core::writeFileAtomic(dir.path() / "bad.json", R"({"class_ids": [1,2,3,4,5,6], "P": [[1]]})");
  try {
    recognition::loadObservationModel(dir.path() / "bad.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  // A class listed twice would leave another class's row empty (log 0 in the filter).
  core::writeFileAtomic(dir.path() / "twice.json",
                        R"({"class_ids": [1,1,3,4,5,6], "P": [[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1],[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1],[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1]]})");
  EXPECT_THROW(recognition::loadObservationModel(dir.path() / "twice.json"), core::InputError);
  // Counts to probabilities: Laplace's rule.
  std::array<std::array<int, 6>, 6> counts{};
  counts[0][0] = 4;
  const auto c = recognition::observationModelFromCounts(counts, "counts");
  EXPECT_DOUBLE_EQ(c.P[0][0], 5.0 / 10);
  EXPECT_DOUBLE_EQ(c.P[0][1], 1.0 / 10);
  EXPECT_DOUBLE_EQ(c.P[1][1], 1.0 / 6);
}

// One object seen from scans placed along a line: views 0 and 1 from one direction, then one
// from 90 degrees off. Its classes per view.
struct Sightings {
  std::vector<std::vector<recognition::Observation>> scans;
  recognition::TrackingResult tracking;
};

Sightings sightings(const std::vector<int>& z, const std::vector<double>& yaw_deg) {
  Sightings s;
  std::vector<recognition::ScanObjects> objects;
  for (std::size_t k = 0; k < z.size(); ++k) {
    recognition::Observation o;
    o.described = {z[k]};
    o.margin = {2.0};
    o.prepared_points = 500;
    o.position = Vector3d(0, 0, 2);
    o.instance = 7;
    o.class_id = 2;
    s.scans.push_back({o});
    recognition::ScanObjects so;
    so.positions = {o.position};
    so.instances = {7};
    objects.push_back(so);
  }
  s.tracking = recognition::trackObjects(objects, recognition::Association::kTruth);
  for (std::size_t k = 0; k < z.size(); ++k)
    s.tracking.T_map_scanner[k].linear() =
        Eigen::AngleAxisd(yaw_deg[k] * M_PI / 180, Vector3d::UnitY()).toRotationMatrix();
  return s;
}

TEST(Estimation, ViewsFromTheSameDirectionWeighLess) {
  // Seen as 6 twice from one direction, then as 2 from 90 deg off. Independent views: 6 wins
  // (two votes against one); with a view within 20 deg of a counted direction weighing the
  // angle over 20 deg, the repeated view weighs 0 and the two directions tie 1 to 1, so the
  // lower id of the two, 2, is the most likely class.
  const Sightings s = sightings({6, 6, 2}, {0, 0, 90});
  recognition::ObservationModel m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m.P[i][j] = i == j ? 0.5 : 0.1;
  recognition::EstimationConfig independent, novel;
  novel.novel_view_deg = 20;
  EXPECT_EQ(recognition::estimateClasses(s.scans, s.tracking, 0, m, independent).bayesian[2][0], 6);
  EXPECT_EQ(recognition::estimateClasses(s.scans, s.tracking, 0, m, novel).bayesian[2][0], 2);
  // Half the angle, half the weight: 6 at 10 deg off gives 6 1.5 votes against 1.
  const Sightings half = sightings({6, 6, 2}, {0, 10, 90});
  EXPECT_EQ(recognition::estimateClasses(half.scans, half.tracking, 0, m, novel).bayesian[2][0], 6);
  // A constant weight changes no decision (the posterior's argmax under a uniform prior).
  recognition::ClassPosterior a, b;
  for (int z : {6, 6, 2}) a.update(m.P, z), b.update(m.P, z, 0.3);
  EXPECT_EQ(a.mostLikely({1, 2, 3, 4, 5, 6}), b.mostLikely({1, 2, 3, 4, 5, 6}));
}

TEST(Estimation, TheTruthFieldsChangeNoEstimate) {
  // The estimation reads what the pipeline said; instance and class_id are for scoring. With
  // them stripped (every view a "false detection") every class of every method is the same.
  Sightings s = sightings({6, 2, 2, 6, 2}, {0, 30, 60, 90, 120});
  s.scans[2][0].group = core::Connectivity::kTwoOrthogonal;
  s.scans[3][0].margin = {1.01};
  recognition::EstimationConfig reject;
  reject.reject = true;
  reject.novel_view_deg = 20;
  recognition::ObservationModel m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m.P[i][j] = i == j ? 0.5 : 0.1;
  const auto with = recognition::estimateClasses(s.scans, s.tracking, 0, m, reject);
  for (auto& scan : s.scans)
    for (auto& o : scan) o.instance = -1, o.class_id = 0;
  const auto without = recognition::estimateClasses(s.scans, s.tracking, 0, m, reject);
  EXPECT_EQ(with.descriptor, without.descriptor);
  EXPECT_EQ(with.bayesian, without.bayesian);
  EXPECT_EQ(with.semantic, without.semantic);
  EXPECT_EQ(with.used, without.used);
}
}  // namespace
}  // namespace pipescan
