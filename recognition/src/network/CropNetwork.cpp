#include "pipescan/recognition/network/CropNetwork.hpp"

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "TorchModule.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Paths.hpp"

namespace pipescan::recognition {

namespace fs = std::filesystem;

namespace {

// libpipescan-network.so's entry points, loaded once for the process.
struct TorchApi {
  PipescanNetworkLoad load = nullptr;
  PipescanNetworkForward forward = nullptr;
  PipescanNetworkFree free = nullptr;
};

// Where the module is: $PIPESCAN_NETWORK_MODULE, the build tree's, the installed one.
std::vector<fs::path> moduleCandidates() {
  if (const char* file = std::getenv("PIPESCAN_NETWORK_MODULE"); file && *file) return {file};
  return {PIPESCAN_NETWORK_MODULE_BUILD, PIPESCAN_NETWORK_MODULE_INSTALL};
}

// The module, loaded the first time a network is; an environment failure (exit 1) naming
// where it looked when it cannot be.
const TorchApi& torchApi() {
  static std::once_flag once;
  static TorchApi api;
  static std::string failure;
  std::call_once(once, [] {
    std::string reasons;
    for (const fs::path& file : moduleCandidates()) {
      if (!fs::exists(file)) {
        reasons += core::str(reasons.empty() ? "" : "; ", file.string(), ": no such file");
        continue;
      }
      void* module = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!module) {
        reasons += core::str(reasons.empty() ? "" : "; ", ::dlerror());
        continue;
      }
      api.load = reinterpret_cast<PipescanNetworkLoad>(::dlsym(module, "pipescan_network_load"));
      api.forward =
          reinterpret_cast<PipescanNetworkForward>(::dlsym(module, "pipescan_network_forward"));
      api.free = reinterpret_cast<PipescanNetworkFree>(::dlsym(module, "pipescan_network_free"));
      if (api.load && api.forward && api.free) return;
      reasons += core::str(reasons.empty() ? "" : "; ", file.string(), ": not pipescan's module");
    }
    failure = "cannot load the network module (libpipescan-network.so, PyTorch): " + reasons;
  });
  if (!failure.empty()) throw std::runtime_error(failure);
  return api;
}

}  // namespace

struct CropNetwork::Impl {
  fs::path file;
  CropNetworkInfo info;
  std::string fingerprint;
  void* module = nullptr;  ///< the TorchScript module, owned through the network module
  ~Impl() {
    if (module) torchApi().free(module);
  }
};

namespace {

CropNetworkInfo parseInfo(const std::string& text, const fs::path& file) {
  const auto fail = [&](const std::string& why) {
    throw core::InputError(core::str("pipescan.json: ", why), file.string());
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    fail("not JSON");
  }
  CropNetworkInfo info;
  try {
    info.architecture = j.at("architecture").get<std::string>();
    info.version = j.at("version").get<int>();
    info.input.points = j.at("points").get<int>();
    info.input.min_points = j.at("min_points").get<int>();
    info.dataset = j.value("dataset", std::string());
    info.description = j.value("description", std::string());
  } catch (const nlohmann::json::exception& e) {
    fail(core::str("missing or mistyped key (", e.what(), ")"));
  }
  if (info.architecture != "pointnet")
    fail(core::str("architecture '", core::printable(info.architecture),
                   "' is not one this build runs (pointnet)"));
  if (info.version != 1)
    fail(core::str("version ", info.version, " is not one this build reads (1)"));
  if (info.input.points < 16 || info.input.points > 4096)
    fail(core::str("points ", info.input.points, " is outside 16 to 4096"));
  if (info.input.min_points < 1 || info.input.min_points > info.input.points)
    fail(core::str("min_points ", info.input.min_points, " is outside 1 to points"));
  return info;
}

}  // namespace

CropNetwork::CropNetwork(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CropNetwork::~CropNetwork() = default;

std::shared_ptr<const CropNetwork> CropNetwork::load(const fs::path& file) {
  if (!fs::is_regular_file(file))
    throw core::InputError("no such weights file (a TorchScript crop network)", file.string());
  const TorchApi& torch = torchApi();
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  std::string info(1 << 16, '\0');
  std::size_t info_length = 0;
  char error[512] = {};
  impl->module =
      torch.load(file.c_str(), info.data(), info.size(), &info_length, error, sizeof error);
  if (!impl->module)
    throw core::InputError(
        "not a TorchScript file PyTorch 1.13 can read (truncated or another "
        "format)",
        file.string());
  if (info_length == 0)
    throw core::InputError("no pipescan.json inside: not a pipescan crop network", file.string());
  if (info_length >= info.size())
    throw core::InputError("pipescan.json: over 64 kB", file.string());
  info.resize(info_length);
  impl->info = parseInfo(info, file);
  impl->fingerprint = core::hex64(core::fnv1a(core::readFile(file)));
  auto network = std::shared_ptr<const CropNetwork>(new CropNetwork(std::move(impl)));
  // One trial crop: a module of another shape fails here, naming its file, not mid-run.
  Points line;
  for (int i = 0; i < network->info().input.points; ++i)
    line.emplace_back(0.001f * static_cast<float>(i), 0.0005f * static_cast<float>(i % 7), 2.0f);
  try {
    network->scores(line, "a trial crop");
  } catch (const core::InputError&) {
    throw;
  } catch (const std::exception&) {
    throw core::InputError("the module does not map points x 3 to six class scores", file.string());
  }
  return network;
}

const CropNetworkInfo& CropNetwork::info() const {
  return impl_->info;
}
const fs::path& CropNetwork::file() const {
  return impl_->file;
}
const std::string& CropNetwork::fingerprint() const {
  return impl_->fingerprint;
}

std::vector<double> CropNetwork::scores(const Points& crop, const std::string& crop_id) const {
  std::vector<float> input = cropNetworkInput(crop, impl_->info.input);
  if (input.empty())
    throw core::InputError(core::str(crop_id, ": ", crop.size(), " points, fewer than the ",
                                     impl_->info.input.min_points, " the network needs"));
  double l[6];
  char error[512] = {};
  if (torchApi().forward(impl_->module, input.data(), impl_->info.input.points, l, 6, error,
                         sizeof error) != 0)
    throw std::runtime_error(core::str(impl_->file.string(), ": ", error));
  double top = l[0];
  for (int c = 1; c < 6; ++c) top = std::max(top, l[c]);
  std::vector<double> p(6);
  double sum = 0;
  for (int c = 0; c < 6; ++c) sum += p[c] = std::exp(l[c] - top);  // softmax
  for (double& v : p) v = std::max(1e-4, std::round(v / sum * 1e4) * 1e-4);
  return p;
}

fs::path defaultCropNetworkFile() {
  return core::dataDir() / "learning" / "crop-pointnet.pt";
}

CropClassifier networkClassifier(std::shared_ptr<const CropNetwork> network,
                                 const std::string& name) {
  CropClassifier c;
  c.name = name;
  c.classify = [network](const Points& crop, const std::string& crop_id) {
    return network->scores(crop, crop_id);
  };
  c.fingerprint = network->fingerprint();
  return c;
}

}  // namespace pipescan::recognition
