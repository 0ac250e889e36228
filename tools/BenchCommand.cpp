#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Median.hpp"
#include "pipescan/core/NavigationLog.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/core/PeakMemory.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scanner/ScanBenchmark.hpp"

namespace pipescan::tools {
namespace {

struct BenchArgs {
  CommonOptions common;
  std::filesystem::path scene = core::dataDir() / "scenes" / "test-structure.yaml";
  std::filesystem::path models = core::dataDir() / "models";
  std::filesystem::path trajectory = core::dataDir() / "scenes" / "test-mission.yaml";
  int repeats = 9;
  bool json = false;
  ScannerOptions scanner;  // bench scan: --profile
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The recognition targets: a level-1 database of the six models, then a six-class
// matrix of 100 test views per class with CVFH and OUR-CVFH.
void runBenchRecognition(const BenchArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::ObjectViewRenderer sim(a.models, sim::ViewMode::kIdeal);
  const experiment::SimViewRenderer renderer(sim);
  recognition::DatabaseConfig config;
  config.classes = experiment::catalogClasses(sim);
  const auto dir =
      std::filesystem::temp_directory_path() / core::str("pipescan-bench-views-", ::getpid());
  std::filesystem::remove_all(dir);
  auto start = std::chrono::steady_clock::now();
  const auto db = recognition::buildDatabase(renderer, config, dir);
  const double build_s = secondsSince(start);
  recognition::ConfusionConfig cc = recognition::confusionDefaults(db, 0.007);
  cc.views_per_class = 100;
  start = std::chrono::steady_clock::now();
  const auto m = recognition::computeConfusion(
      db, renderer, {recognition::DescriptorType::kCvfh, recognition::DescriptorType::kOurCvfh},
      cc);
  const double confusion_s = secondsSince(start);
  std::filesystem::remove_all(dir);
  const int threads = a.common.threads == 0 ? core::hardwareThreads() : a.common.threads;
  if (a.json) {
    std::printf("%s\n", nlohmann::json{{"database_views", db.views.size()},
                                       {"database_s", build_s},
                                       {"confusion_s", confusion_s},
                                       {"test_views", 100 * db.config.classes.size()},
                                       {"cvfh_mean_recall", m[0].meanDiagonal()},
                                       {"ourcvfh_mean_recall", m[1].meanDiagonal()},
                                       {"threads", threads}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf("recognition: ideal database, level 1, %d threads\n", threads);
  std::printf("  %-34s %10zu\n", "database views", db.views.size());
  std::printf("  %-34s %10.2f s\n", "build database (render + describe)", build_s);
  std::printf("  %-34s %10.2f s\n", "confusion, 6 x 100 views, 2 descr.", confusion_s);
  std::printf("  %-34s %10.1f %%\n", "CVFH mean recall", m[0].meanDiagonal());
  std::printf("  %-34s %10.1f %%\n", "OUR-CVFH mean recall", m[1].meanDiagonal());
}

struct PipelineTiming {
  std::size_t scans = 0, points_per_scan = 0;
  double scan_s = 0, planes_s = 0, pipes_s = 0, segmentation_s = 0, crops_s = 0, poses_s = 0;
  double parallel_s_per_scan = 0;
  double peak_mb = 0;
};

// The first scans of the default mission with this scanner, as the pipeline reads them.
std::vector<recognition::Points> missionScans(const BenchArgs& a,
                                              const sim::ScannerProfile& profile,
                                              const std::filesystem::path& dir) {
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::MissionSpec mission = sim::loadMission(a.trajectory);
  sim::MissionConfig options;
  options.max_scans = a.repeats;
  sim::runMission(scene, mission, profile, dir, options);
  std::vector<recognition::Points> scans;
  for (const auto& m : core::readMissionScans(dir))
    scans.push_back(recognition::cloudPoints(core::readPcd(m.cloud)));
  return scans;
}

// One scan at a time (the latency of one scan, stage by stage), then all at once (the
// throughput).
PipelineTiming timePipeline(const std::vector<recognition::Points>& scans,
                            const recognition::ViewDatabase& db,
                            const std::vector<recognition::ModelCloud>& models) {
  core::resetPeakMemory();
  std::vector<double> total, planes, pipes, segmentation, describe, pose;
  PipelineTiming t;
  t.scans = scans.size();
  for (const auto& p : scans) {
    t.points_per_scan += p.size();
    const auto start = std::chrono::steady_clock::now();
    const auto r = recognition::recognizeScan(p, db, {}, "scan", models);
    total.push_back(secondsSince(start));
    planes.push_back(r.times.planes_s);
    pipes.push_back(r.times.pipes_s);
    segmentation.push_back(r.times.segmentation_s);
    describe.push_back(r.times.crops_s);
    pose.push_back(r.times.poses_s);
  }
  t.points_per_scan /= std::max<std::size_t>(scans.size(), 1);
  const auto start = std::chrono::steady_clock::now();
  core::parallelFor(scans.size(), [&](std::size_t i) {
    (void)recognition::recognizeScan(scans[i], db, {}, "scan", models);
  });
  t.parallel_s_per_scan = secondsSince(start) / static_cast<double>(scans.size());
  using core::median;
  t.scan_s = median(total);
  t.planes_s = median(planes);
  t.pipes_s = median(pipes);
  t.segmentation_s = median(segmentation);
  t.crops_s = median(describe);
  t.poses_s = median(pose);
  t.peak_mb = core::peakMemoryMb();
  return t;
}

nlohmann::json pipelineJson(const PipelineTiming& t) {
  return {{"scans", t.scans},
          {"points_per_scan", t.points_per_scan},
          {"scan_s", t.scan_s},
          {"stages_s",
           {{"planes", t.planes_s},
            {"pipes", t.pipes_s},
            {"segmentation", t.segmentation_s},
            {"describe_and_classify", t.crops_s},
            {"poses", t.poses_s}}},
          {"parallel_s_per_scan", t.parallel_s_per_scan},
          {"mission_100_s", 100 * t.parallel_s_per_scan},
          {"peak_rss_mb", t.peak_mb}};
}

void printPipeline(const PipelineTiming& t, const std::string& scanner) {
  std::printf("%s: %zu points a scan\n", scanner.c_str(), t.points_per_scan);
  std::printf("  %-40s %8.3f s\n", "one scan, median", t.scan_s);
  std::printf("  %-40s %8.3f s   (target < 0.5 s)\n", "  without the poses", t.scan_s - t.poses_s);
  std::printf("  %-40s %8.3f s\n", "  planes (§2.2)", t.planes_s);
  std::printf("  %-40s %8.3f s\n", "  pipes (§2.3, Algorithm 1)", t.pipes_s);
  std::printf("  %-40s %8.3f s\n", "  segmentation (§2.4, Algorithm 2)", t.segmentation_s);
  std::printf("  %-40s %8.3f s\n", "  crops: preprocess, CVFH, OUR-CVFH, match", t.crops_s);
  std::printf("  %-40s %8.3f s\n", "  poses: ICP per crop and class", t.poses_s);
  std::printf("  %-40s %8.3f s\n", "a scan, scans in parallel", t.parallel_s_per_scan);
  std::printf("  %-40s %8.1f s   (target < 60 s)\n", "100 scans at that rate",
              100 * t.parallel_s_per_scan);
  std::printf("  %-40s %8.0f MB\n", "peak resident memory", t.peak_mb);
}

// The scan pipeline's speed targets: scans of the default mission through planes, pipes,
// segmentation, both descriptors and the poses; with --profile also the same stations seen by
// that scanner, and the ratio of the two.
void runBenchPipeline(const BenchArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const auto dir =
      std::filesystem::temp_directory_path() / core::str("pipescan-bench-pipeline-", ::getpid());
  std::filesystem::remove_all(dir);
  const auto clean_scans = missionScans(a, sim::ScannerProfile{}, dir / "mission");
  std::vector<recognition::Points> profile_scans;
  if (!a.scanner.profile.empty())
    profile_scans = missionScans(a, scannerProfile(a.scanner), dir / "mission-profile");
  const sim::ObjectViewRenderer sim(a.models, sim::ViewMode::kIdeal);
  const experiment::SimViewRenderer renderer(sim);
  recognition::DatabaseConfig config;
  config.classes = experiment::catalogClasses(sim);
  const auto db = recognition::buildDatabase(renderer, config, dir / "views");
  const auto models = recognition::buildModelClouds(db);  // each crop posed too
  std::filesystem::remove_all(dir);
  const PipelineTiming clean = timePipeline(clean_scans, db, models);
  PipelineTiming other;
  if (!profile_scans.empty()) other = timePipeline(profile_scans, db, models);
  const int threads = a.common.threads == 0 ? core::hardwareThreads() : a.common.threads;
  const std::string name = a.scanner.profile.string();
  if (a.json) {
    nlohmann::json j = pipelineJson(clean);
    j["threads"] = threads;
    if (!profile_scans.empty()) {
      j["profile"] = pipelineJson(other);
      j["profile"]["name"] = name;
      j["profile_ratio"] = other.parallel_s_per_scan / clean.parallel_s_per_scan;
    }
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("scan pipeline on the first %zu scans of %s, %d threads\n", clean.scans,
              a.trajectory.string().c_str(), threads);
  printPipeline(clean, "the paper's scanner");
  if (profile_scans.empty()) return;
  printPipeline(other, "profile " + name);
  std::printf("  %-40s %8.2f   (target <= 1.5)\n", "profile / paper's scanner, in parallel",
              other.parallel_s_per_scan / clean.parallel_s_per_scan);
}

void runBenchMission(const BenchArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::MissionSpec mission = sim::loadMission(a.trajectory);
  const sim::ScannerProfile profile;
  std::vector<double> seconds;
  sim::MissionSummary s;
  core::resetPeakMemory();
  for (int r = 0; r < a.repeats; ++r) {
    // A fresh folder each time: a reused one would resume instead of simulating.
    const auto dir = std::filesystem::temp_directory_path() /
                     core::str("pipescan-bench-mission-", ::getpid(), "-", r);
    std::filesystem::remove_all(dir);
    const auto start = std::chrono::steady_clock::now();
    s = sim::runMission(scene, mission, profile, dir);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::filesystem::remove_all(dir);
  }
  const double peak_mb = core::peakMemoryMb();
  std::sort(seconds.begin(), seconds.end());
  const double median = seconds[seconds.size() / 2];
  const int threads = a.common.threads == 0 ? core::hardwareThreads() : a.common.threads;
  if (a.json) {
    std::printf("%s\n", nlohmann::json{{"scans", s.scans},
                                       {"mission_s", median},
                                       {"scan_ms", 1e3 * median / s.scans},
                                       {"points_per_scan", s.points / s.scans},
                                       {"mb_per_scan", s.cloud_bytes / 1e6 / s.scans},
                                       {"jumps", s.jumps},
                                       {"peak_rss_mb", peak_mb},
                                       {"threads", threads},
                                       {"repeats", a.repeats}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf("mission %s over %s, %d repeats (median), %d threads\n",
              a.trajectory.string().c_str(), a.scene.string().c_str(), a.repeats, threads);
  std::printf("  %-28s %12d\n", "scans", s.scans);
  std::printf("  %-28s %12.2f s\n", "whole mission, written", median);
  std::printf("  %-28s %12.1f ms\n", "per scan", 1e3 * median / s.scans);
  std::printf("  %-28s %12zu\n", "points per scan", s.points / s.scans);
  std::printf("  %-28s %12.2f MB\n", "PCD per scan", s.cloud_bytes / 1e6 / s.scans);
  std::printf("  %-28s %12zu\n", "navigation jumps", s.jumps);
  std::printf("  %-28s %12.0f MB\n", "peak resident memory", peak_mb);
}

void runBenchScan(const BenchArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  core::resetPeakMemory();  // the scene, its Embree scene and the scans
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::RayScene rays(scene);
  const sim::ScannerProfile profile = scannerProfile(a.scanner);
  const sim::Scanner scanner(profile, scene.water, sim::ReconstructionModel::kExact);
  // The default scan: 3 m from the structure's centre, as `pipescan scan` takes it.
  const Eigen::Vector3d target = scene.structureBounds().center();
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.8, -2.75, 1.0);
  const auto r = sim::benchmarkScan(rays, scanner, sim::lookAtScanner(eye, target), a.repeats);
  const double peak_mb = core::peakMemoryMb();
  if (a.json) {
    nlohmann::json stages;
    for (int i = 0; i < sim::ScanStages::kCount; ++i)
      stages[sim::ScanStages::kNames[i]] = r.stages.ms[i];
    std::printf("%s\n", nlohmann::json{{"points", r.points},
                                       {"scan_ms", r.scan_ms},
                                       {"stages_ms", stages},
                                       {"bare_embree_ms", r.bare_embree_ms},
                                       {"ratio", r.ratio},
                                       {"laser_rays", r.laser_rays},
                                       {"occlusion_rays", r.occlusion_rays},
                                       {"peak_rss_mb", peak_mb},
                                       {"threads", a.common.threads == 0 ? core::hardwareThreads()
                                                                         : a.common.threads},
                                       {"repeats", a.repeats}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf("scan of %s from %.2f m, %d repeats (medians), %d threads\n",
              a.scene.string().c_str(), (eye - target).norm(), a.repeats,
              a.common.threads == 0 ? core::hardwareThreads() : a.common.threads);
  std::printf("  %-28s %12zu\n", "points", r.points);
  std::printf("  %-28s %12zu\n", "laser rays", r.laser_rays);
  std::printf("  %-28s %12zu\n", "occlusion rays", r.occlusion_rays);
  std::printf("  %-28s %12.2f ms\n", "scan (full simulation)", r.scan_ms);
  std::printf("  %-28s %12.2f ms\n", "bare Embree, same rays", r.bare_embree_ms);
  std::printf("  %-28s %12.2f\n", "ratio", r.ratio);
  std::printf("  %-28s %12.1f x\n", "faster than the device (2 s)", 2000.0 / r.scan_ms);
  std::printf("  %-28s %12.0f MB\n", "peak resident memory", peak_mb);
  std::printf("stages of a scan (thread time, mean of %d; %.1f ms in all)\n", a.repeats,
              r.stages.total());
  for (int i = 0; i < sim::ScanStages::kCount; ++i)
    std::printf("  %-28s %12.2f ms\n", sim::ScanStages::kNames[i], r.stages.ms[i]);
}

struct TimedRun {
  StageTimes stages;
  double total_s = 0;
  double peak_mb = 0;
};

TimedRun timedClosedLoop(const std::filesystem::path& out, int threads,
                         const std::filesystem::path& db = {},
                         const std::filesystem::path& calibration = {}) {
  TimedRun run;
  core::resetPeakMemory();
  run.stages = timeDefaultClosedLoop(out, threads, db, calibration);
  run.peak_mb = core::peakMemoryMb();
  for (const auto& [stage, s] : run.stages) run.total_s += s;
  return run;
}

nlohmann::json runJson(const TimedRun& run, double vehicle_s) {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, s] : run.stages) stages[stage] = s;
  return {{"total_s", run.total_s},
          {"stages_s", stages},
          {"peak_rss_mb", run.peak_mb},
          {"faster_than_vehicle", vehicle_s / run.total_s}};
}

void printRun(const char* title, const TimedRun& run, double target_s, double vehicle_s) {
  std::printf("%s\n", title);
  for (const auto& [stage, s] : run.stages) std::printf("  %-34s %8.1f s\n", stage.c_str(), s);
  std::printf("  %-34s %8.1f s  (target <= %.0f s)\n", "whole run", run.total_s, target_s);
  std::printf("  %-34s %8.1f x  (the mission's clock: %.0f s)\n", "faster than the vehicle",
              vehicle_s / run.total_s, vehicle_s);
  std::printf("  %-34s %8.0f MB\n", "peak resident memory", run.peak_mb);
}

// From nothing (a fresh folder), then warm: a second run reusing the first's view database and
// calibration, as the runs of a sweep do. Both folders are removed after.
void runBenchClosedLoop(const BenchArgs& a) {
  const auto dir =
      std::filesystem::temp_directory_path() / core::str("pipescan-bench-closed-loop-", ::getpid());
  std::filesystem::remove_all(dir);
  const TimedRun cold = timedClosedLoop(dir / "cold", a.common.threads);
  const TimedRun warm =
      timedClosedLoop(dir / "warm", a.common.threads, dir / "cold" / "views-scanner-crops",
                      dir / "cold" / "calibration");
  const auto log = core::readNavigationLog(dir / "cold" / "mission" / "navigation.csv");
  const double vehicle_s = log.empty() ? 0.0 : log.back().t_s - log.front().t_s;
  std::filesystem::remove_all(dir);
  const int threads = a.common.threads == 0 ? core::hardwareThreads() : a.common.threads;
  if (a.json) {
    std::printf("%s\n", nlohmann::json{{"total_s", cold.total_s},
                                       {"cold", runJson(cold, vehicle_s)},
                                       {"warm", runJson(warm, vehicle_s)},
                                       {"vehicle_s", vehicle_s},
                                       {"threads", threads}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf(
      "closed loop on the defaults (test structure, test mission, improved set-up), %d "
      "threads\n",
      threads);
  printRun("from nothing cached", cold, 45, vehicle_s);
  printRun("warm: the view database and calibration of the run above reused", warm, 15, vehicle_s);
}

}  // namespace

void registerBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", commandDescription("bench"));
  bench->require_subcommand(1);
  auto a = std::make_shared<BenchArgs>();
  auto* scan =
      bench->add_subcommand("scan", "Time the default scan against bare Embree on the same rays");
  scan->add_option("SCENE", a->scene, "Scene YAML")->check(inputFile())->capture_default_str();
  scan->add_option("--repeats", a->repeats, "Timed repeats (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  scan->add_flag("--json", a->json,
                 "One JSON object: points, scan_ms, bare_embree_ms, ratio, stages_ms");
  scan->add_option("--models", a->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addProfileOption(scan, a->scanner);
  addThreadsOption(scan, a->common);
  scan->callback([a] { runBenchScan(*a); });

  auto m = std::make_shared<BenchArgs>();
  m->repeats = 3;
  auto* mission = bench->add_subcommand(
      "mission", "Time the default 100-scan mission, written to a temporary folder");
  mission->add_option("SCENE", m->scene, "Scene YAML")->check(inputFile())->capture_default_str();
  mission->add_option("--trajectory", m->trajectory, "Mission YAML")
      ->check(inputFile())
      ->capture_default_str();
  mission->add_option("--repeats", m->repeats, "Timed repeats (the median is reported)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  mission->add_flag("--json", m->json, "One JSON object: scans, mission_s, scan_ms, mb_per_scan");
  mission->add_option("--models", m->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addThreadsOption(mission, m->common);
  mission->callback([m] { runBenchMission(*m); });

  auto pl = std::make_shared<BenchArgs>();
  pl->repeats = 10;
  auto* pipeline = bench->add_subcommand(
      "pipeline",
      "Time the scan pipeline (planes, pipes, segmentation, CVFH + OUR-CVFH) on mission scans");
  pipeline->add_option("--scans", pl->repeats, "Scans of the default mission timed")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  pipeline->add_flag("--json", pl->json,
                     "One JSON object: scan_s, stages_s, mission_100_s, peak_rss_mb (and the "
                     "profile's under profile)");
  pipeline->add_option("--models", pl->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addProfileOption(pipeline, pl->scanner);
  addThreadsOption(pipeline, pl->common);
  pipeline->callback([pl] { runBenchPipeline(*pl); });

  auto r = std::make_shared<BenchArgs>();
  auto* recognition = bench->add_subcommand(
      "recognition", "Time building the level-1 view database and a 6 x 100-view confusion matrix");
  recognition->add_flag("--json", r->json, "One JSON object: database_s, confusion_s, recalls");
  recognition->add_option("--models", r->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addThreadsOption(recognition, r->common);
  recognition->callback([r] { runBenchRecognition(*r); });

  auto cl = std::make_shared<BenchArgs>();
  auto* closed = bench->add_subcommand(
      "closed-loop",
      "Time the whole default closed loop (database, mission, pipeline, calibration, "
      "tracking, estimation) from nothing cached and warm, stage by stage");
  closed->add_flag("--json", cl->json,
                   "One JSON object: cold and warm runs (total_s, stages_s, peak_rss_mb)");
  addThreadsOption(closed, cl->common);
  closed->callback([cl] { runBenchClosedLoop(*cl); });
}

}  // namespace pipescan::tools
