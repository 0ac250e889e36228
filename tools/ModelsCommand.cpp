#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/models/Catalog.hpp"
#include "pipescan/models/ModelFile.hpp"
#include "pipescan/sim/scene/Render.hpp"

namespace pipescan::tools {
namespace {

struct GenerateArgs {
  CommonOptions common;
  std::filesystem::path out;
};

struct CheckArgs {
  std::filesystem::path file;
  std::filesystem::path sidecar;
};

void runGenerate(const GenerateArgs& args) {
  core::ThreadLimit limit(args.common.threads);
  auto progress = makeProgress(args.common, "models", 7);
  const auto models = models::generateBuiltinCatalog(args.out);
  progress->advance();
  for (const auto& m : models) {
    core::writePng(sim::renderModelPreview(m), args.out / (m.slug + ".png"));
    progress->advance();
  }
  progress->finish();
  if (!args.common.quiet)
    std::printf("wrote %zu models, catalog.json and previews to %s\n", models.size(),
                args.out.string().c_str());
}

void runCheck(const CheckArgs& args) {
  const auto sidecar =
      args.sidecar.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.sidecar);
  const models::Model m = models::loadModel(args.file, sidecar);
  const models::MeshReport r = models::analyze(m.mesh);
  const models::Bounds b = models::bounds(m.mesh);
  const Eigen::Vector3d size = b.size() * 1e3;
  std::printf("file:         %s\n", args.file.string().c_str());
  std::printf("class:        %d %s (slug %s)\n", m.class_id, m.name.c_str(), m.slug.c_str());
  std::printf("size:         %.2f x %.2f x %.2f mm (x y z, Z up)\n", size.x(), size.y(), size.z());
  std::printf("triangles:    %zu (%zu vertices, %zu degenerate)\n", r.triangles, r.vertices,
              r.degenerate_triangles);
  std::printf("watertight:   %s (%zu boundary edges, %zu non-manifold)\n",
              r.watertight() ? "yes" : "no", r.boundary_edges, r.non_manifold_edges);
  std::printf("orientation:  %s (%zu misoriented edges, signed volume %.1f cm^3)\n",
              r.orientedOutward() ? "consistent, outward" : "NOT consistent or inward",
              r.misoriented_edges, r.signed_volume_m3 * 1e6);
  std::printf("ports:        %zu\n", m.ports.size());
  for (const auto& p : m.ports)
    std::printf("  %-6s at (%.1f, %.1f, %.1f) mm, axis (%.3f, %.3f, %.3f), pipe %.1f mm\n",
                p.name.c_str(), p.position_m.x() * 1e3, p.position_m.y() * 1e3,
                p.position_m.z() * 1e3, p.axis.x(), p.axis.y(), p.axis.z(),
                p.pipe_diameter_m * 1e3);
  if (!r.watertight() || !r.orientedOutward())
    std::printf("warning: the scanner can use this mesh, but it is not a closed outward solid\n");
}

}  // namespace

void registerModelsCommand(CLI::App& app) {
  auto* models = app.add_subcommand("models", commandDescription("models"));
  models->require_subcommand(1);

  auto generate_args = std::make_shared<GenerateArgs>();
  auto* generate = models->add_subcommand(
      "generate", "Build the six objects: DIR/<slug>.glb, DIR/catalog.json, DIR/<slug>.png");
  generate->add_option("--out", generate_args->out, "Output folder")
      ->required()
      ->check(outputFolder());
  addQuietOption(generate, generate_args->common);
  addThreadsOption(generate, generate_args->common);
  generate->callback([generate_args] { runGenerate(*generate_args); });

  auto check_args = std::make_shared<CheckArgs>();
  auto* check = models->add_subcommand(
      "check", "Load a model through assimp and print size, triangles, topology and ports");
  check->add_option("FILE", check_args->file, "Mesh file (glb, gltf, stl, obj, ply, ...)")
      ->required()
      ->check(inputFile());
  check
      ->add_option("--sidecar", check_args->sidecar,
                   "YAML with class id, name, unit scale and ports (models/README.md)")
      ->check(inputFile());
  check->callback([check_args] { runCheck(*check_args); });
}

}  // namespace pipescan::tools
