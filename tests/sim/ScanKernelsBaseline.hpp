#pragma once

// The baseline build of sim/src/scanner/ScanKernels.cpp (ScanKernelsBaseline.cpp): the kernels of
// ScanKernels.hpp, in namespace kernels::baseline.

#include "../../sim/src/scanner/ScanKernels.hpp"

namespace pipescan::sim::kernels::baseline {
#include "../../sim/src/scanner/ScanKernelsApi.inc"
}  // namespace pipescan::sim::kernels::baseline
