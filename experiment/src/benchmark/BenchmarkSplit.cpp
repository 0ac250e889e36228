// The split and track files of benchmark/ (their format: benchmark/README.md).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/experiment/Benchmark.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;

namespace {

// Errors name the file, the line and the key.
class SplitReader {
 public:
  explicit SplitReader(fs::path file) : file_(std::move(file)) {}

  YAML::Node root() const {
    core::checkInputFile(file_);
    try {
      YAML::Node n = YAML::LoadFile(file_.string());
      if (!n.IsMap()) fail(n, "the file must be a YAML mapping");
      return n;
    } catch (const YAML::Exception& e) {
      throw core::InputError(core::str("YAML syntax: ", e.msg), file_.string(), e.mark.line + 1);
    }
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    throw core::InputError(what, file_.string(), n.Mark().line >= 0 ? n.Mark().line + 1 : 0);
  }
  void allowKeys(const YAML::Node& n, const std::set<std::string>& keys,
                 const std::string& where) const {
    if (!n.IsMap()) fail(n, where + " must be a mapping");
    for (const auto& kv : n)
      if (!keys.count(kv.first.as<std::string>()))
        fail(kv.first, core::str(where, ": unknown key '", kv.first.as<std::string>(), "'"));
  }
  template <typename T>
  T get(const YAML::Node& n, const std::string& key) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      const char* want = std::is_same_v<T, std::string>     ? "a text"
                         : std::is_same_v<T, std::uint64_t> ? "a whole number, 0 or more"
                         : std::is_same_v<T, int>           ? "a whole number"
                         : std::is_same_v<T, double>        ? "a number"
                                                            : "a list of numbers";
      fail(n, core::str(key, ": ", n.IsScalar() ? "'" + n.Scalar() + "'" : std::string("the value"),
                        " is not ", want));
    }
  }
  // A file the split names, relative to the split's folder; it must exist.
  fs::path file(const YAML::Node& n, const std::string& key) const {
    const fs::path p = file_.parent_path() / get<std::string>(n, key);
    if (!fs::is_regular_file(p)) fail(n, core::str(key, ": no file ", p.string()));
    return p.lexically_normal();
  }

 private:
  fs::path file_;
};

sim::RandomSceneConfig randomConfig(const SplitReader& r, const YAML::Node& n) {
  r.allowKeys(n, {"objects", "size", "classes", "min_pipe", "max_pipe"}, "random");
  sim::RandomSceneConfig c;
  if (n["objects"]) c.objects = r.get<int>(n["objects"], "objects");
  if (c.objects < 1 || c.objects > 40) r.fail(n["objects"], "objects must be 1 to 40");
  if (n["size"]) {
    const auto v = r.get<std::vector<double>>(n["size"], "size");
    // The structure stands in the 16 x 8 x 5 m tank of the random scenes.
    if (v.size() != 3 || !(v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] <= 5 && v[1] <= 5 && v[2] <= 4))
      r.fail(n["size"], "size must be 3 lengths of 0 to 5, 5 and 4 m (the tank holds it)");
    c.size_m = {v[0], v[1], v[2]};
  }
  if (n["classes"]) {
    const auto v = r.get<std::vector<double>>(n["classes"], "classes");
    if (v.size() != 6) r.fail(n["classes"], "classes must be 6 weights");
    for (int i = 0; i < 6; ++i) {
      if (!(v[i] >= 0 && std::isfinite(v[i]))) r.fail(n["classes"], "weights must be >= 0");
      c.class_weights[i] = v[i];
    }
  }
  if (n["min_pipe"]) c.min_pipe_m = r.get<double>(n["min_pipe"], "min_pipe");
  if (n["max_pipe"]) c.max_pipe_m = r.get<double>(n["max_pipe"], "max_pipe");
  if (!(c.min_pipe_m > 0 && c.min_pipe_m <= c.max_pipe_m && c.max_pipe_m < 5))
    r.fail(n, "min_pipe and max_pipe must satisfy 0 < min_pipe <= max_pipe < 5 m");
  return c;
}

}  // namespace

BenchmarkSplit loadBenchmarkSplit(const fs::path& file) {
  const SplitReader r(file);
  const YAML::Node root = r.root();
  r.allowKeys(root, {"split", "rule", "defaults", "structures"}, "split file");
  BenchmarkSplit split;
  split.file = file;
  split.name = root["split"] ? r.get<std::string>(root["split"], "split") : file.stem().string();
  fs::path orbit, survey;
  if (const YAML::Node d = root["defaults"]) {
    r.allowKeys(d, {"orbit", "survey"}, "defaults");
    if (d["orbit"]) orbit = r.file(d["orbit"], "defaults.orbit");
    if (d["survey"]) survey = r.file(d["survey"], "defaults.survey");
  }
  const YAML::Node list = root["structures"];
  if (!list || !list.IsSequence() || list.size() == 0)
    r.fail(list ? list : root, "structures: a non-empty list is needed");
  std::map<std::string, int> names;
  std::map<std::uint64_t, int> seeds;
  for (const YAML::Node& n : list) {
    r.allowKeys(n, {"name", "seed", "random", "scene", "mission", "orbit", "survey"},
                "a structure");
    BenchmarkStructure s;
    if (!n["name"] || !n["seed"]) r.fail(n, "a structure needs a name and a seed");
    s.name = r.get<std::string>(n["name"], "name");
    if (s.name.empty() ||
        s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-") != std::string::npos)
      r.fail(n["name"], core::str("name '", s.name, "': lower-case letters, digits and '-' only"));
    s.seed = r.get<std::uint64_t>(n["seed"], "seed");
    const int line = n.Mark().line + 1;
    if (!names.emplace(s.name, line).second)
      r.fail(n["name"],
             core::str("name '", s.name, "' is listed twice (first on line ", names[s.name], ")"));
    if (!seeds.emplace(s.seed, line).second)
      r.fail(n["seed"],
             core::str("seed ", s.seed, " is listed twice (first on line ", seeds[s.seed], ")"));
    if (!!n["random"] + !!n["scene"] + !!n["mission"] != 1)
      r.fail(n, "a structure needs exactly one of random, scene, mission");
    if (n["random"]) s.random = randomConfig(r, n["random"]);
    if (n["scene"]) s.scene = r.file(n["scene"], "scene");
    if (n["mission"]) {  // a mission folder, simulated or recorded: run as it is
      s.mission = file.parent_path() / r.get<std::string>(n["mission"], "mission");
      if (!fs::is_regular_file(s.mission / "manifest.json"))
        r.fail(n["mission"],
               core::str("mission: no mission folder (manifest.json) at ", s.mission.string()));
      split.structures.push_back(std::move(s));
      continue;
    }
    s.orbit = n["orbit"] ? r.file(n["orbit"], "orbit") : orbit;
    s.survey = n["survey"] ? r.file(n["survey"], "survey") : survey;
    if (s.orbit.empty() || s.survey.empty())
      r.fail(n, core::str("structure ", s.name, ": no orbit or survey mission (nor defaults)"));
    split.structures.push_back(std::move(s));
  }
  return split;
}

std::vector<BenchmarkTrack> loadBenchmarkTracks(const fs::path& file) {
  const SplitReader r(file);
  const YAML::Node root = r.root();
  r.allowKeys(root, {"tracks"}, "tracks file");
  const YAML::Node tracks = root["tracks"];
  if (!tracks || !tracks.IsMap() || tracks.size() == 0)
    r.fail(tracks ? tracks : root, "tracks: a non-empty mapping is needed");
  std::vector<BenchmarkTrack> out;
  for (const auto& kv : tracks) {
    BenchmarkTrack t;
    t.name = kv.first.as<std::string>();
    const YAML::Node& n = kv.second;
    r.allowKeys(n, {"mission", "profile", "water"}, "track " + t.name);
    t.mission = n["mission"] ? r.get<std::string>(n["mission"], "mission") : "orbit";
    if (t.mission != "orbit" && t.mission != "survey")
      r.fail(n["mission"], core::str("mission '", t.mission, "' is not orbit or survey"));
    if (n["profile"]) t.profile = r.file(n["profile"], "profile");
    if (n["water"]) t.water = r.file(n["water"], "water");
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace pipescan::experiment
