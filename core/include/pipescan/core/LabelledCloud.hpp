#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace pipescan::core {

/// One measured point of the labelled cloud: the contract between sim and recognition.
/// On disk (binary PCD, or PLY) the fields are named exactly
/// `x y z intensity label instance line t gx gy gz`.
struct LabelledPoint {
  float x = 0, y = 0, z = 0;     ///< measured position, metres, in the cloud's frame
  float intensity = 0;           ///< relative return strength (1 = albedo 1, normal, 1 m, clear)
  std::uint32_t label = 0;       ///< core::Label of the surface hit (0: unknown, real scans)
  std::uint32_t instance = 0;    ///< object / pipe / support instance id (0: none)
  std::uint32_t line = 0;        ///< laser line index within the scan
  float t = 0;                   ///< seconds from the scan's start
  float gx = 0, gy = 0, gz = 0;  ///< the true surface point of this measurement, same frame
};

using LabelledCloud = std::vector<LabelledPoint>;

/// Silences PCL's console for the whole process: its warnings and errors (a voxel grid's leaf
/// too small, a reader's complaint) would reach the user despite --quiet and beside the one
/// line our own error says. Each entry point (the command's module, the Python module) calls it.
void quietPclConsole();

/// Binary PCD written with PCL (PCDWriter), atomically.
void writePcd(const LabelledCloud& cloud, const std::filesystem::path& path);
/// Binary little-endian PLY written with PCL (PLYWriter), atomically.
void writePly(const LabelledCloud& cloud, const std::filesystem::path& path);
/// Reads a PCD with at least x y z; the other fields are read when present (a real scan may
/// have only x y z [intensity]). Throws InputError naming the file when it cannot be read.
LabelledCloud readPcd(const std::filesystem::path& path);

}  // namespace pipescan::core
