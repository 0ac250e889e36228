#pragma once

// The baseline build of sim/src/ScanKernels.cpp (ScanKernelsBaseline.cpp): the kernels of
// ScanKernels.hpp, in namespace kernels::baseline.

#include "../../sim/src/ScanKernels.hpp"

namespace pipescan::sim::kernels::baseline {
#include "../../sim/src/ScanKernelsApi.inc"
}  // namespace pipescan::sim::kernels::baseline
