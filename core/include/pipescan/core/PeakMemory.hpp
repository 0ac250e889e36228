#pragma once

namespace pipescan::core {

/// The process's peak resident set since start or since the last resetPeakMemory(), in MB
/// (10^6 bytes): Linux's VmHWM. NaN where /proc does not tell it.
double peakMemoryMb();

/// Starts a new peak from the current resident set (Linux's clear_refs 5), so that a stage
/// after another reports its own peak. Returns false where the kernel refuses it; the next
/// peak is then the process's since its start.
bool resetPeakMemory();

}  // namespace pipescan::core
