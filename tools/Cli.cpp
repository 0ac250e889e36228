#include "Cli.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Paths.hpp"

namespace pipescan::tools {
namespace {

// CLI11's NonNegativeNumber prints the whole range of a double; say it in words.
CLI::Validator nonNegative() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(value, &used);
          if (used != value.size()) return "must be a number, got '" + value + "'";
          if (!(v >= 0)) return "must not be negative, got " + value;
        } catch (const std::exception&) {
          return "must be a number, got '" + value + "'";
        }
        return {};
      },
      "NONNEGATIVE");
}

// Every number an option takes: finite, and small enough that squaring it stays finite (a
// pose of 1e300 m once reached Embree, whose BVH aborts on rays that are not finite).
constexpr double kMaxOptionMagnitude = 1e6;

CLI::Validator finiteNumber() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (end == value.c_str()) return {};  // not a number at all: CLI11 says so itself
        if (!std::isfinite(v)) return "must be a finite number, got " + value;
        if (std::fabs(v) > kMaxOptionMagnitude)
          return core::str("must be within +-", kMaxOptionMagnitude, ", got ", value);
        return {};
      },
      "");
}

CLI::Validator unsignedInteger() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos)
          return "must be a whole number 0 to 18446744073709551615, got '" + value + "'";
        if (value.size() > 20 || (value.size() == 20 && value > "18446744073709551615"))
          return "must be at most 18446744073709551615, got " + value;
        return {};
      },
      "");
}

CLI::Validator outputPath(core::OutputKind kind) {
  return CLI::Validator(
      [kind](std::string& value) -> std::string {
        const std::string problem = core::outputPathProblem(value, kind);
        return problem.empty() ? problem : value + " " + problem;
      },
      "");
}

// Every value an option takes: given, so that `--profile ''` is not the default in disguise,
// and, since any text may name a file, no part between slashes longer than a file name may be
// (the kernel's NAME_MAX, 255 bytes) and no longer than a path may be (PATH_MAX, 4096 bytes).
std::string valueProblem(const std::string& value) {
  if (value.empty()) return "must not be empty";
  if (value.size() >= 4096)
    return core::str("is ", value.size(), " bytes long, too long for a path");
  std::size_t part = 0;
  for (const char c : value) {
    part = c == '/' ? 0 : part + 1;
    if (part > 255)
      return "has a part longer than 255 bytes between slashes, too long for a file name";
  }
  return {};
}

// Why `value` names no readable input file (core::checkInputFile's reason), or "".
std::string inputFileProblem(const std::string& value,
                             std::uintmax_t max_bytes = core::kMaxInputBytes) {
  if (std::string problem = valueProblem(value); !problem.empty()) return problem;
  try {
    core::checkInputFile(value, max_bytes);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return {};
}

CLI::Validator usableValue() {
  return CLI::Validator([](std::string& value) { return valueProblem(value); }, "");
}

void hardenOptions(CLI::App* app) {
  for (CLI::Option* option : app->get_options()) {
    if (option->get_type_size_max() == 0) continue;  // a flag
    const std::string type = option->get_type_name();
    option->check(usableValue());
    if (type.rfind("FLOAT", 0) == 0) option->check(finiteNumber());
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) hardenOptions(sub);
}

}  // namespace

CLI::Validator inputFile() {
  return CLI::Validator([](std::string& value) { return inputFileProblem(value); }, "");
}

CLI::Validator largeInputFile() {
  return CLI::Validator(
      [](std::string& value) {
        return inputFileProblem(value, std::numeric_limits<std::uintmax_t>::max());
      },
      "");
}

CLI::Validator inputFolder() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (std::string problem = valueProblem(value); !problem.empty()) return problem;
        std::error_code ec;
        const auto status = std::filesystem::status(value, ec);
        if (status.type() == std::filesystem::file_type::not_found)
          return value + ": folder not found";
        if (ec) return core::str(value, ": cannot open folder (", ec.message(), ")");
        if (status.type() != std::filesystem::file_type::directory)
          return value + ": is not a folder";
        return {};
      },
      "");
}

CLI::Validator inputFileOrFolder() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        std::error_code ec;
        return std::filesystem::is_directory(value, ec) ? std::string() : inputFileProblem(value);
      },
      "");
}

CLI::Validator outputFile() {
  return outputPath(core::OutputKind::kFile);
}

CLI::Validator outputFolder() {
  return outputPath(core::OutputKind::kFolder);
}

void hardenOptions(CLI::App& app) {
  hardenOptions(&app);
}

void addQuietOption(CLI::App* app, CommonOptions& options) {
  app->add_flag("-q,--quiet", options.quiet, "No progress output on stderr");
}

void addSeedOption(CLI::App* app, CommonOptions& options) {
  app->add_option("--seed", options.seed,
                  "Seed of every random draw: same seed, same bytes, whatever --threads")
      ->check(unsignedInteger())
      ->capture_default_str();
}

void addThreadsOption(CLI::App* app, CommonOptions& options) {
  app->add_option("--threads", options.threads, "Worker threads (0 = all cores)")
      ->check(nonNegative())
      ->capture_default_str();
}

void addProfileOption(CLI::App* app, ScannerOptions& options) {
  app->add_option("--profile", options.profile,
                  "Scanner profile YAML, or a shipped one by name: paper-scanner, realistic "
                  "(default: the paper's device)")
      ->transform(
          [](const std::string& given) {
            // A bare name that is no file names a shipped profile (sim/profiles/<name>.yaml).
            // Names no file can have are left to the checks after this one to refuse.
            std::error_code ec;
            if (!valueProblem(given).empty() || given.find_first_of("/.") != std::string::npos ||
                std::filesystem::exists(given, ec))
              return given;
            const auto shipped = core::dataDir() / "sim" / "profiles" / (given + ".yaml");
            return std::filesystem::exists(shipped, ec) ? shipped.string() : given;
          },
          "", "")
      ->check(inputFile());
}

void addScannerOptions(CLI::App* app, ScannerOptions& options) {
  addProfileOption(app, options);
  app->add_option("--reconstruction", options.reconstruction, "exact (ray-based) or pinhole")
      ->check(CLI::IsMember({"exact", "pinhole"}))
      ->capture_default_str();
  app->add_option("--noise-scale", options.noise_scale,
                  "Multiplies every scanner noise source; 0 = noiseless")
      ->check(nonNegative())
      ->capture_default_str();
}

void addDeskewOption(CLI::App* app, std::string& deskew) {
  app->add_option("--deskew", deskew,
                  "Assemble each scan's lines with no motion, the navigation estimate or the truth")
      ->check(CLI::IsMember({"none", "navigation", "truth"}))
      ->capture_default_str();
}

sim::ScannerProfile scannerProfile(const ScannerOptions& options) {
  return sim::loadProfileOrBuiltin(options.profile);
}

std::unique_ptr<core::Progress> makeProgress(const CommonOptions& options, std::string label,
                                             std::size_t total) {
  return std::make_unique<core::Progress>(std::move(label), total,
                                          !options.quiet && core::stderrIsTerminal());
}

}  // namespace pipescan::tools
