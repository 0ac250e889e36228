// `pipescan benchmark`: the split's structures prepared, the workflow's cells run through
// Snakemake (workflow/benchmark.smk) on this machine or on Slurm, then read and reported.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/experiment/Benchmark.hpp"
#include "pipescan/experiment/CommandClassifier.hpp"
#include "pipescan/experiment/ScanInputs.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path splitFile(const std::string& split) {
  if (split == "dev" || split == "test") return core::dataDir() / "benchmark" / (split + ".yaml");
  if (fs::path(split).extension() == ".yaml" && fs::is_regular_file(split)) return split;
  throw core::InputError(
      core::str("split: '", core::printable(split), "' is not dev, test or a split file (.yaml)"));
}

std::vector<BenchmarkTrack> chosenTracks(const BenchmarkOptions& o) {
  const fs::path file = core::dataDir() / "benchmark" / "tracks.yaml";
  std::vector<BenchmarkTrack> all = loadBenchmarkTracks(file), out;
  std::string names;
  for (const auto& t : all) {
    names += (names.empty() ? "" : ", ") + t.name;
    if (o.track == "all" || o.track == t.name) out.push_back(t);
  }
  if (out.empty())
    throw core::InputError(
        core::str("track: '", core::printable(o.track), "' is not one of ", names, " or all"));
  return out;
}

void validateOptions(const BenchmarkOptions& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw core::InputError(what);
  };
  need(!o.out.empty(), "out: an output folder is needed");
  for (const std::string& c : o.classifier_commands) (void)splitClassifierCommand(c);
  if (const std::string problem = descriptorListProblem(o.descriptor, true); !problem.empty())
    need(false, "descriptor: " + problem);
  (void)descriptorClassifiers(o.descriptor, o.network);  // a bad weights file, before any cell
  need(o.executor == "local" || o.executor == "slurm",
       core::str("executor: '", core::printable(o.executor), "' is not local or slurm"));
  need(o.structures >= 0 && o.structures <= 10000, "structures must be 0 (all) to 10000");
  need(o.scans >= 0 && o.scans <= 100000, "scans must be 0 (all) to 100000");
  need(o.cores >= 1 && o.cores <= 1024, "cores must be 1 to 1024");
  need(o.calibration_structures >= 1 && o.calibration_structures <= 20,
       "calibration_structures must be 1 to 20");
  need(o.calibration_scans >= 1 && o.calibration_scans <= 1000,
       "calibration_scans must be 1 to 1000");
}

// Each structure's scene text, generated or read, checked before anything is written.
std::vector<std::string> sceneTexts(const BenchmarkSplit& split, const fs::path& models) {
  std::vector<std::string> out;
  sim::ModelLibrary library(models);
  for (const BenchmarkStructure& s : split.structures) {
    std::string text;
    if (!s.mission.empty()) {  // no scene: the folder's scans are the input
      try {
        (void)scanInputs(s.mission);  // no mission, or one without scans
      } catch (const core::InputError& e) {
        throw core::InputError(core::str("structure ", s.name, ": ", e.what()),
                               split.file.string());
      }
      out.push_back("");
      continue;
    }
    try {
      text = s.random ? sim::randomSceneYaml(s.seed, *s.random, models) : core::readFile(s.scene);
      (void)sim::parseScene(text, s.random ? fs::path(s.name + ".yaml") : s.scene, library);
      (void)sim::loadMission(s.orbit);
      (void)sim::loadMission(s.survey);
    } catch (const core::InputError& e) {
      throw core::InputError(core::str("structure ", s.name, ": ", e.what()), split.file.string());
    } catch (const std::runtime_error& e) {
      throw core::InputError(core::str("structure ", s.name, ": ", e.what()), split.file.string());
    }
    out.push_back(std::move(text));
  }
  return out;
}

// `value` as one word of a POSIX shell command line.
std::string shellQuoted(const std::string& value) {
  std::string out = "'";
  for (char c : value) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The workflow's config: every cell with its inputs, every track's environment.
json workflowConfig(const BenchmarkOptions& o, const BenchmarkSplit& split,
                    const std::vector<BenchmarkTrack>& tracks) {
  json t = json::object(), cells = json::object();
  for (const BenchmarkTrack& track : tracks) {
    t[track.name] = {{"profile", track.profile.empty() ? "" : fs::absolute(track.profile).string()},
                     {"water", track.water.empty() ? "" : fs::absolute(track.water).string()}};
    for (const BenchmarkStructure& s : split.structures) {
      const fs::path mission = track.mission == "survey" ? s.survey : s.orbit;
      const fs::path scene = fs::absolute(o.out) / "structures" / (s.name + ".yaml");
      // What the cell's closed loop runs: the structure's scene with the track's mission, or
      // a mission folder as it is.
      cells[track.name + "/" + s.name] = {
          {"track", track.name},
          {"input", s.mission.empty() ? scene.string()
                                      : (fs::absolute(s.mission) / "manifest.json").string()},
          {"mission_args",
           s.mission.empty()
               ? core::str(shellQuoted(scene.string()), " --trajectory ",
                           shellQuoted(fs::absolute(mission).string()))
               : core::str("--mission ", shellQuoted(fs::absolute(s.mission).string()))},
          {"seed", s.seed}};
    }
  }
  // The classifiers as the rules pass them on: each option and value quoted for the shell.
  std::string classifiers;
  for (const std::string& c : o.classifier_commands)
    classifiers += " --classifier-cmd " + shellQuoted(c);
  if (!o.classifier_commands.empty())
    classifiers += core::str(" --classifier-timeout ", o.classifier_timeout_s);
  if (o.descriptor != "all") classifiers += " --descriptor " + shellQuoted(o.descriptor);
  if (!o.network.empty())
    classifiers += " --network " + shellQuoted(fs::absolute(o.network).string());
  return {{"pipescan", fs::absolute(o.pipescan).string()},
          {"classifier_options", classifiers},
          {"out", fs::absolute(o.out).string()},
          {"scans", o.scans},
          {"seed", o.seed},
          {"calibration_structures", o.calibration_structures},
          {"calibration_scans", o.calibration_scans},
          {"tracks", t},
          {"cells", cells}};
}

// Snakemake with the executor's profile; its output goes to DIR/logs/snakemake.log.
int runWorkflow(const BenchmarkOptions& o) {
  const fs::path out = fs::absolute(o.out);
  const fs::path workflow = core::dataDir() / "workflow";
  const std::string cores = std::to_string(o.cores);
  std::vector<std::string> args = {"snakemake", "-s", (workflow / "benchmark.smk").string(),
                                   "--configfile", (out / "config.json").string(), "--directory",
                                   out.string(), "--profile",
                                   (workflow / "profiles" / o.executor).string(), "--quiet",
                                   // A finished cell is redone only when an input changed
                                   // (benchmark.key guards the settings), not because the
                                   // workflow's text or the command's version did.
                                   "--rerun-triggers", "mtime"};
  if (o.executor == "local") args.insert(args.end(), {"--cores", cores});
  const fs::path log = out / "logs" / "snakemake.log";
  fs::create_directories(log.parent_path());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error(core::str("snakemake: cannot fork (", std::strerror(errno), ")"));
  if (pid == 0) {
    // Snakemake stops when this command dies (it lets the running jobs finish, then exits):
    // a killed benchmark leaves nothing running for long, and its rerun resumes.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2);
    execvp("snakemake", argv.data());
    std::fprintf(stderr, "snakemake: cannot run it (%s)\n", std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw std::runtime_error(core::str(log.string(),
                                       ": snakemake could not be run; "
                                       "scripts/install-deps.sh installs it"));
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// A failed cell's last log lines, for the report.
std::string logTail(const fs::path& log, int lines) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) all.push_back(line);
  std::string out;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0;
       i < all.size(); ++i)
    out += all[i] + "\n";
  return out.empty() ? std::string("(no log: the cell did not start; see logs/snakemake.log)\n")
                     : out;
}

// Wall-clock seconds: each job (Snakemake's benchmark files) and each stage of each cell
// (closed-loop --times), apart from the results.
std::string timesCsv(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".tsv") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string csv = "job,stage,seconds,max_rss_mb\n";
  for (const fs::path& f : files) {
    std::ifstream in(f);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    std::istringstream fields(row);
    std::string seconds, hms, rss;
    fields >> seconds >> hms >> rss;
    csv += core::str(f.stem().string(), ",all,", seconds, ",", rss, "\n");
  }
  std::vector<fs::path> stages;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".csv") stages.push_back(e.path());
  std::sort(stages.begin(), stages.end());
  for (const fs::path& f : stages) {
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const auto comma = line.rfind(',');
      if (comma != std::string::npos)
        csv += core::str(f.stem().string(), ",", line.substr(0, comma), ",", line.substr(comma + 1),
                         ",\n");
    }
  }
  return csv;
}

}  // namespace

BenchmarkResult runBenchmark(const BenchmarkOptions& o, core::Progress& progress) {
  validateOptions(o);
  const std::vector<BenchmarkTrack> tracks = chosenTracks(o);
  BenchmarkSplit split = loadBenchmarkSplit(splitFile(o.split));
  if (o.structures > 0 && static_cast<std::size_t>(o.structures) < split.structures.size())
    split.structures.resize(static_cast<std::size_t>(o.structures));
  const std::vector<std::string> scenes = sceneTexts(split, core::dataDir() / "models");
  const json config = workflowConfig(o, split, tracks);

  // What changes a cell's bytes besides its own inputs (each closed loop's folder key guards
  // those): a run of other tracks or fewer structures resumes into the same folder.
  const json keyed = {{"split", split.name},
                      {"scans", o.scans},
                      {"seed", o.seed},
                      {"calibration", {o.calibration_structures, o.calibration_scans}}};
  json key = keyed;
  if (!o.classifier_commands.empty()) key["classifiers"] = o.classifier_commands;
  if (o.descriptor != "all") key["descriptor"] = o.descriptor;
  for (const auto& c : descriptorClassifiers(o.descriptor, o.network))
    key["network"] = c.fingerprint;
  core::claimOutputFolder(o.out, core::hex64(core::fnv1a(key.dump())), "benchmark.key",
                          {"structures"});
  fs::create_directories(o.out / "structures");
  // A structure file is a cell's input: rewritten only when it changed, so that a rerun
  // redoes the cells whose structure changed and no other.
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (!split.structures[i].mission.empty()) continue;
    const fs::path file = o.out / "structures" / (split.structures[i].name + ".yaml");
    if (!fs::exists(file) || core::readFile(file) != scenes[i])
      core::writeFileAtomic(file, scenes[i]);
  }
  core::writeFileAtomic(o.out / "config.json", config.dump(1) + "\n");
  progress.reset(core::str("benchmark ", split.name, ": ", split.structures.size() * tracks.size(),
                           " cells (Snakemake, ", o.executor, "; logs/snakemake.log)"),
                 1);
  (void)runWorkflow(o);  // failed cells are read as such below; the others finished
  progress.advance();
  progress.finish();

  BenchmarkResult r;
  for (const BenchmarkTrack& t : tracks)
    for (const BenchmarkStructure& s : split.structures) {
      const fs::path metrics = o.out / "cells" / t.name / s.name / "metrics.json";
      BenchmarkCell cell;
      if (fs::exists(metrics)) {
        cell = readBenchmarkCell(metrics, t.name, s.name);
      } else {
        cell.track = t.name;
        cell.structure = s.name;
        const fs::path log = o.out / "logs" / "cells" / t.name / (s.name + ".log");
        cell.failure =
            logTail(fs::exists(log) ? log : o.out / "logs" / "calibration" / (t.name + ".log"), 5);
        ++r.failed;
      }
      r.cells.push_back(std::move(cell));
    }
  writeBenchmarkReport(o, split, tracks, r);
  core::writeFileAtomic(o.out / "times.csv", timesCsv(o.out / "logs" / "times"));
  return r;
}

}  // namespace pipescan::experiment
