#include "DescriptorOptions.hpp"

#include "Cli.hpp"
#include "pipescan/experiment/ScanInputs.hpp"

namespace pipescan::tools {

void addDescriptorOptions(CLI::App* cmd, std::string& descriptor, std::filesystem::path& network,
                          bool closed_loop) {
  cmd->add_option("--descriptor", descriptor,
                  "What classifies each crop, comma-separated: cvfh, ourcvfh, pointnet (the "
                  "learned classifier, docs/learned.md), all (cvfh and ourcvfh)")
      ->check(CLI::Validator(
          [closed_loop](std::string& value) {
            return experiment::descriptorListProblem(value, closed_loop);
          },
          "LIST"))
      ->capture_default_str();
  cmd->add_option("--network", network,
                  "pointnet's weights (TorchScript; default: the shipped "
                  "learning/crop-pointnet.pt)")
      ->check(inputFile());
}

}  // namespace pipescan::tools
