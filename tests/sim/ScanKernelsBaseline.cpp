// The scanner's kernels once more, built for the x86-64 baseline alone (no clones) into
// namespace kernels::baseline, so that ScanKernelsTest can compare them bit for bit with the
// clone the loader picks on this machine.
#define PIPESCAN_SCAN_KERNELS_BASELINE 1
#include "../../sim/src/scanner/ScanKernels.cpp"
