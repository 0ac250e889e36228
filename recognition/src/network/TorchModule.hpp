#pragma once

// The C interface of libpipescan-network.so, the one piece of pipescan that links PyTorch. It is
// loaded (dlopen) the first time a network is asked for: libtorch's libraries take seconds to
// load and register their operators, which every other command would pay at start otherwise.

#include <cstddef>

extern "C" {

/// Loads a TorchScript file on the CPU; its pipescan.json goes to `info` (up to `info_size`
/// bytes, `*info_length` the full length, 0 when absent). Returns null with a reason in
/// `error` when PyTorch cannot read the file.
void* pipescan_network_load(const char* file, char* info, std::size_t info_size,
                            std::size_t* info_length, char* error, std::size_t error_size);
/// Runs the module on one crop of `points` x 3 floats; writes `classes` logits. Returns 0, or
/// -1 with a reason in `error` (the module does not map points x 3 to that many outputs).
int pipescan_network_forward(void* network, const float* input, int points, double* logits,
                             int classes, char* error, std::size_t error_size);
void pipescan_network_free(void* network);

using PipescanNetworkLoad = decltype(&pipescan_network_load);
using PipescanNetworkForward = decltype(&pipescan_network_forward);
using PipescanNetworkFree = decltype(&pipescan_network_free);
}
