#include <cstdio>

#include "pipescan/core/Version.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"
#include "pipescan/sim/scene/Render.hpp"

int main() {
  const auto model = pipescan::models::buildBuiltin(pipescan::models::kElbow);
  pipescan::sim::RenderConfig config;
  config.width_px = 64;
  config.height_px = 48;
  const auto image = pipescan::sim::renderModelPreview(model, config);
  std::printf("pipescan %s: %s has %zu triangles, preview %zu colours\n", pipescan::core::version(),
              model.name.c_str(), model.mesh.triangles.size(), image.distinctColors());
  // The recognition library (PCL inside) links and runs too: a pipe's axis distance.
  pipescan::recognition::Pipe pipe;
  const float d = pipescan::recognition::axisDistance(pipe, Eigen::Vector3f(0, 0.5f, 0));
  std::printf("a point 0.5 m off a pipe's axis: %.2f m\n", d);
  return image.distinctColors() > 2 && d == 0.5f ? 0 : 1;
}
