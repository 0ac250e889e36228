#include <cstdio>
#include <filesystem>
#include <map>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"
#include "pipescan/sim/scene/SceneExport.hpp"

namespace pipescan::tools {
namespace {

struct SceneArgs {
  CommonOptions common;
  std::filesystem::path scene;
  std::filesystem::path out;
  std::filesystem::path models = core::dataDir() / "models";
  std::vector<double> from, look_at;
  int width = 1200, height = 900;
  bool no_tank = false;
  sim::RandomSceneConfig random;
  std::vector<double> size, classes;
};

void addModelsOption(CLI::App* app, SceneArgs& args) {
  app->add_option("--models", args.models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
}

void runCheck(const SceneArgs& args) {
  const sim::Scene scene = sim::loadScene(args.scene, args.models);
  const auto truth = sim::objectTruth(scene);
  const auto box = scene.structureBounds();
  std::printf("scene:      %s (%s)\n", scene.name.c_str(), args.scene.string().c_str());
  std::printf("tank:       %.1f x %.1f m, water %.1f m deep, %s; water n = %.3f, c = %.2f /m\n",
              scene.tank.size_m.x(), scene.tank.size_m.y(), scene.tank.size_m.z(),
              scene.tank.walls ? "walls" : "no walls", scene.water.refractive_index,
              scene.water.attenuation_per_m);
  std::map<int, int> per_class;
  for (const auto& t : truth) ++per_class[t.class_id];
  std::printf("objects:    %zu\n", truth.size());
  for (const auto& [id, count] : per_class)
    std::printf("  %d %-18s %d\n", id, core::labelName(id).c_str(), count);
  double pipe_length = 0;
  for (const auto& p : scene.pipes) pipe_length += p.length();
  std::printf("pipes:      %zu, %.2f m in all\n", scene.pipes.size(), pipe_length);
  std::printf("supports:   %zu\n", scene.supports.size());
  const Eigen::Vector3d size = box.sizes();
  std::printf("structure:  %.2f x %.2f x %.2f m (x %.2f..%.2f, y %.2f..%.2f, z %.2f..%.2f)\n",
              size.x(), size.y(), size.z(), box.min().x(), box.max().x(), box.min().y(),
              box.max().y(), box.min().z(), box.max().z());
  std::printf("connectivity groups (Table 4):\n");
  for (auto group : {sim::Connectivity::kThreePipes, sim::Connectivity::kTwoOrthogonal,
                     sim::Connectivity::kTwoCollinear, sim::Connectivity::kOneOrNone}) {
    std::string ids;
    int n = 0;
    for (const auto& t : truth)
      if (t.group == group) {
        ids += (ids.empty() ? "" : ", ") + t.id;
        ++n;
      }
    std::printf("  %-38s %2d  %s\n", sim::connectivityName(group), n, ids.c_str());
  }
}

Eigen::Vector3d vec3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}

void runRandom(SceneArgs& args) {
  if (!args.size.empty()) args.random.size_m = vec3(args.size);
  if (!args.classes.empty())
    for (int i = 0; i < 6; ++i) args.random.class_weights[i] = args.classes[i];
  const std::string yaml = sim::randomSceneYaml(args.common.seed, args.random, args.models);
  core::writeFileAtomic(args.out, yaml);
  if (!args.common.quiet) std::printf("wrote %s\n", args.out.string().c_str());
}

void runExport(const SceneArgs& args) {
  const sim::Scene scene = sim::loadScene(args.scene, args.models);
  sim::exportSceneGlb(scene, args.out, !args.no_tank);
  if (!args.common.quiet) std::printf("wrote %s\n", args.out.string().c_str());
}

void runRender(const SceneArgs& args) {
  core::ThreadLimit limit(args.common.threads);
  const sim::Scene scene = sim::loadScene(args.scene, args.models);
  sim::RenderConfig config;
  config.width_px = args.width;
  config.height_px = args.height;
  sim::ViewCamera camera = sim::defaultSceneView(scene, double(args.width) / args.height);
  if (!args.from.empty()) camera.eye_m = vec3(args.from);
  if (!args.look_at.empty()) camera.look_at_m = vec3(args.look_at);
  if ((camera.eye_m - camera.look_at_m).norm() < 1e-6)
    throw core::InputError("--from and --look-at are the same point");
  core::writePng(sim::renderScene(scene, camera, config), args.out);
  if (!args.common.quiet) std::printf("wrote %s\n", args.out.string().c_str());
}

CLI::Option* addVec3(CLI::App* app, const char* name, std::vector<double>& v, const char* help) {
  return app->add_option(name, v, help)->delimiter(',')->expected(3);
}

}  // namespace

void registerSceneCommand(CLI::App& app) {
  auto* scene = app.add_subcommand("scene", commandDescription("scene"));
  scene->require_subcommand(1);
  auto args = std::make_shared<SceneArgs>();

  auto* check = scene->add_subcommand("check", "Validate a scene and print its summary");
  check->add_option("SCENE", args->scene, "Scene YAML")->required()->check(inputFile());
  addModelsOption(check, *args);
  check->callback([args] { runCheck(*args); });

  auto* random = scene->add_subcommand("random", "Write a seeded random valid structure");
  random->add_option("--out", args->out, "Scene YAML to write")->required()->check(outputFile());
  addSeedOption(random, args->common);
  addQuietOption(random, args->common);
  random->add_option("--objects", args->random.objects, "Number of objects")->capture_default_str();
  addVec3(random, "--size", args->size, "Box the structure fits in, X,Y,Z metres (1.4,1.4,1.2)");
  random->add_option("--classes", args->classes, "Relative weights of classes 1..6, W1,...,W6")
      ->delimiter(',')
      ->expected(6);
  random->add_option("--min-pipe", args->random.min_pipe_m, "Shortest pipe, m")
      ->capture_default_str();
  random->add_option("--max-pipe", args->random.max_pipe_m, "Longest pipe, m")
      ->capture_default_str();
  addModelsOption(random, *args);
  random->callback([args] { runRandom(*args); });

  auto* exp = scene->add_subcommand("export", "Write the assembled scene as binary glTF");
  exp->add_option("SCENE", args->scene, "Scene YAML")->required()->check(inputFile());
  exp->add_option("--out", args->out, "Output .glb")->required()->check(outputFile());
  exp->add_flag("--no-tank", args->no_tank, "Leave out the floor and walls");
  addModelsOption(exp, *args);
  addQuietOption(exp, args->common);
  exp->callback([args] { runExport(*args); });

  auto* render = scene->add_subcommand("render", "Ray-trace a shaded picture, objects by class");
  render->add_option("SCENE", args->scene, "Scene YAML")->required()->check(inputFile());
  render->add_option("--out", args->out, "Output .png")->required()->check(outputFile());
  addVec3(render, "--from", args->from,
          "Eye position X,Y,Z in metres (default: three-quarter view)");
  addVec3(render, "--look-at", args->look_at, "Point at the image centre X,Y,Z");
  render->add_option("--width", args->width, "Image width, pixels")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  render->add_option("--height", args->height, "Image height, pixels")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  addThreadsOption(render, args->common);
  addModelsOption(render, *args);
  addQuietOption(render, args->common);
  render->callback([args] { runRender(*args); });
}

}  // namespace pipescan::tools
