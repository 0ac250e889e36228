// libpipescan-network.so: PyTorch's side of CropNetwork (TorchModule.hpp says why it is apart).
#include "TorchModule.hpp"

#include <ATen/Parallel.h>
#include <torch/csrc/jit/python/update_graph_executor_opt.h>
#include <torch/csrc/jit/runtime/graph_executor.h>
#include <torch/script.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <string>

namespace {

void copyOut(const std::string& text, char* out, std::size_t size) {
  if (size == 0) return;
  const std::size_t n = std::min(text.size(), size - 1);
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

// One intra-op thread and the plain graph executor, set once for the process: the pipeline
// runs crops on its own threads, and the profiling executor would re-optimise the graph
// while they run.
void configureOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    at::set_num_threads(1);
    torch::jit::getProfilingMode() = false;
    torch::jit::setGraphExecutorOptimize(false);
  });
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void* pipescan_network_load(
    const char* file, char* info, std::size_t info_size, std::size_t* info_length, char* error,
    std::size_t error_size) {
  configureOnce();
  try {
    torch::jit::ExtraFilesMap extra{{"pipescan.json", ""}};
    auto module = std::make_unique<torch::jit::Module>(torch::jit::load(file, torch::kCPU, extra));
    module->eval();
    *info_length = extra["pipescan.json"].size();
    copyOut(extra["pipescan.json"], info, info_size);
    return module.release();
  } catch (const std::exception& e) {
    copyOut(e.what(), error, error_size);
    return nullptr;
  }
}

extern "C" __attribute__((visibility("default"))) int pipescan_network_forward(
    void* network, const float* input, int points, double* logits, int classes, char* error,
    std::size_t error_size) {
  try {
    const torch::InferenceMode inference;
    // from_blob does not copy and never writes: the input stays the caller's.
    const torch::Tensor x =
        torch::from_blob(const_cast<float*>(input), {1, points, 3}, torch::kFloat32);
    const torch::Tensor out = static_cast<torch::jit::Module*>(network)
                                  ->forward({x})
                                  .toTensor()
                                  .to(torch::kFloat64)
                                  .contiguous()
                                  .reshape({-1});
    if (out.numel() != classes) {
      copyOut(std::to_string(out.numel()) + " outputs, not " + std::to_string(classes), error,
              error_size);
      return -1;
    }
    std::memcpy(logits, out.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(classes));
    return 0;
  } catch (const std::exception& e) {
    copyOut(e.what(), error, error_size);
    return -1;
  }
}

extern "C" __attribute__((visibility("default"))) void pipescan_network_free(void* network) {
  delete static_cast<torch::jit::Module*>(network);
}
