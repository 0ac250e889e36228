#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/scanner/ScanOutput.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/SingleScan.hpp"

namespace pipescan::tools {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct ScanArgs {
  CommonOptions common;
  std::filesystem::path scene;
  std::filesystem::path out;
  ScannerOptions scanner;
  std::filesystem::path png;
  std::filesystem::path models = core::dataDir() / "models";
  std::vector<double> from, look_at, velocity;
  double yaw_rate_deg_s = 0.0;
  std::string deskew = "none";
  std::string color = "label";
};

Eigen::Vector3d vec3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}

void runScan(const ScanArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::ScannerProfile profile = scannerProfile(a.scanner);
  const auto model = sim::parseReconstruction(a.scanner.reconstruction);
  sim::SingleScanRequest request;
  if (!a.from.empty()) request.from_m = vec3(a.from);
  if (!a.look_at.empty()) request.look_at_m = vec3(a.look_at);
  if (!a.velocity.empty()) request.velocity_mps = vec3(a.velocity);
  request.yaw_rate_rad_s = a.yaw_rate_deg_s * kDeg;
  request.config.noise_scale = a.scanner.noise_scale;
  request.config.reconstruction = model;
  request.config.deskew = sim::parseDeskew(a.deskew);
  request.config.seed = a.common.seed;
  sim::singleScanPose(scene, request);  // a bad pose stops the run before the assembly

  auto progress = makeProgress(a.common, "scan", 3);
  const sim::RayScene rays(scene);
  const sim::Scanner scanner(profile, scene.water, model);
  progress->advance();
  const sim::Scan scan = sim::singleScan(scene, rays, scanner, request);
  progress->advance();
  nlohmann::json meta = {
      {"scene", a.scene.string()},
      {"profile", sim::profileJson(profile)},
      {"profile_file", a.scanner.profile.string()},
      {"seed", a.common.seed},
      {"noise_scale", a.scanner.noise_scale},
      {"reconstruction", a.scanner.reconstruction},
      {"deskew", a.deskew},
      {"velocity_mps", a.velocity.empty() ? std::vector<double>{0, 0, 0} : a.velocity},
      {"yaw_rate_deg_s", a.yaw_rate_deg_s}};
  sim::writeScan(scan, a.out, meta);
  if (!a.png.empty()) {
    // The cloud, its sidecar and the picture are one output: a picture that cannot be written
    // (a full disk) takes the other two with it.
    try {
      core::writePng(sim::renderScan(scan, a.color == "error" ? sim::ScanColor::kError
                                                              : sim::ScanColor::kLabel),
                     a.png);
    } catch (...) {
      std::error_code ignored;
      std::filesystem::remove(a.out, ignored);
      std::filesystem::remove(std::filesystem::path(a.out).replace_extension(".json"), ignored);
      throw;
    }
  }
  progress->finish();
  if (!a.common.quiet)
    std::printf("wrote %s: %zu points from %zu laser rays over %d lines\n", a.out.string().c_str(),
                scan.points.size(), scan.laser_rays, profile.lines);
}

}  // namespace

void registerScanCommand(CLI::App& app) {
  auto a = std::make_shared<ScanArgs>();
  auto* scan = app.add_subcommand("scan", commandDescription("scan"));
  scan->add_option("SCENE", a->scene, "Scene YAML")->required()->check(inputFile());
  scan->add_option("--out", a->out,
                   "Output cloud (.pcd binary, or .ply); a .json sidecar beside it")
      ->required()
      ->check(outputFile());
  scan->add_option("--from", a->from, "Scanner position X,Y,Z, m (default: 3 m off the structure)")
      ->check(CLI::Range(-1e4, 1e4).description(""))
      ->delimiter(',')
      ->expected(3);
  scan->add_option("--look-at", a->look_at, "Point the optical axis aims at, X,Y,Z")
      ->check(CLI::Range(-1e4, 1e4).description(""))
      ->delimiter(',')
      ->expected(3);
  addScannerOptions(scan, a->scanner);
  scan->add_option("--velocity", a->velocity,
                   "Constant velocity during the scan, VX,VY,VZ m/s (world)")
      ->check(CLI::Range(-50.0, 50.0).description(""))
      ->delimiter(',')
      ->expected(3);
  scan->add_option("--yaw-rate", a->yaw_rate_deg_s, "Constant yaw rate during the scan, deg/s")
      ->check(CLI::Range(-3600.0, 3600.0).description(""))
      ->capture_default_str();
  scan->add_option("--deskew", a->deskew, "none (motion distorts the scan) or truth")
      ->check(CLI::IsMember({"none", "truth"}))
      ->capture_default_str();
  scan->add_option("--png", a->png, "Also write a picture of the scan")->check(outputFile());
  scan->add_option("--color", a->color, "Picture colours: label or error")
      ->check(CLI::IsMember({"label", "error"}))
      ->capture_default_str();
  scan->add_option("--models", a->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addSeedOption(scan, a->common);
  addThreadsOption(scan, a->common);
  addQuietOption(scan, a->common);
  scan->callback([a] { runScan(*a); });
}

}  // namespace pipescan::tools
