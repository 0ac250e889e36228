// The scan pipeline itself (recognition::recognizeScan: planes, pipes, segmentation, every crop
// described and classified) on any cloud: it must end in success or core::InputError, never a
// crash, a hang or unbounded memory. Input: a PCD file (read by core::readPcd), or else raw
// points: byte 0 picks a scale 10^(b/8 - 16) m (b = 255: 1e30 m, past float's square), then
// x y z as little-endian int16 triples times that scale, so that dense, flat, collinear,
// repeated and huge clouds are all a few bytes away.
#include <cmath>
#include <cstring>

#include "../tests/support/FlatDatabase.hpp"
#include "FuzzTarget.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"

namespace {

using namespace pipescan;

recognition::Points rawPoints(const std::uint8_t* data, std::size_t size) {
  recognition::Points points;
  if (size < 7) return points;
  const double scale = data[0] == 255 ? 1e30 : std::pow(10.0, data[0] / 8.0 - 16.0);
  for (std::size_t at = 1; at + 6 <= size; at += 6) {
    std::int16_t q[3];
    std::memcpy(q, data + at, sizeof q);
    points.emplace_back(static_cast<float>(q[0] * scale), static_cast<float>(q[1] * scale),
                        static_cast<float>(q[2] * scale));
  }
  return points;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  fuzz::expectInputErrorOrSuccess([&] {
    recognition::Points points;
    if (bytes.substr(0, 1) == "#" || bytes.substr(0, 7) == "VERSION") {
      for (const auto& p : core::readPcd(fuzz::scratchFile("scan.pcd", bytes)))
        points.emplace_back(p.x, p.y, p.z);
    } else {
      points = rawPoints(data, size);
    }
    static const recognition::ViewDatabase db = test::flatDatabase();
    recognition::recognizeScan(points, db);
  });
  return 0;
}
