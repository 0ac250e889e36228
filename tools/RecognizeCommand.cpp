#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "DescriptorOptions.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/experiment/ScanInputs.hpp"
#include "pipescan/recognition/scan/RecognizeJob.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;

struct RecognizeArgs {
  CommonOptions common;
  fs::path input;
  fs::path db;
  fs::path out;
  std::string descriptor = "all";
  fs::path network;
  bool png = false;
};

void runRecognizeCommand(const RecognizeArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  recognition::RecognizeJob job;
  job.scans = experiment::scanInputs(a.input);
  job.out = a.out;
  job.png = a.png;
  job.pipeline.descriptors = experiment::pipelineDescriptors(a.descriptor);
  job.pipeline.classifiers = experiment::descriptorClassifiers(a.descriptor, a.network);
  for (const auto& s : job.scans)
    if (fs::absolute(s.cloud).parent_path() == fs::absolute(a.out))
      throw core::InputError("--out must not be the folder of the scans it reads", a.out.string());
  const recognition::ViewDatabase db = recognition::loadDatabase(a.db);
  auto progress = makeProgress(a.common, "recognize", job.scans.size());
  const auto result = recognition::runRecognize(db, job, *progress);
  progress->finish();
  if (a.common.quiet) return;
  if (!a.common.quiet)
    std::printf("wrote %s: %zu scans (%d from an earlier run)\n", a.out.string().c_str(),
                job.scans.size(), result.reused);
  if (result.summary.scans > 0)
    std::printf("%s", recognition::evaluationTable(result.summary).c_str());
}

}  // namespace

void registerRecognizeCommand(CLI::App& app) {
  auto a = std::make_shared<RecognizeArgs>();
  auto* cmd = app.add_subcommand("recognize", commandDescription("recognize"));
  cmd->add_option("input", a->input, "A PCD (x y z in the sensor frame) or a mission folder")
      ->required()
      ->check(inputFileOrFolder());
  cmd->add_option("--db", a->db, "View database folder (pipescan views)")
      ->required()
      ->check(inputFolder());
  cmd->add_option("--out", a->out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  addDescriptorOptions(cmd, a->descriptor, a->network, false);
  cmd->add_flag("--png", a->png, "Also a picture per scan like the paper's Figure 6");
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runRecognizeCommand(*a); });
}

}  // namespace pipescan::tools
