#include <cstdio>

#include "pipescan/core/Version.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/sim/Render.hpp"

int main() {
  const auto model = pipescan::models::buildBuiltin(pipescan::models::kElbow);
  pipescan::sim::RenderConfig config;
  config.width_px = 64;
  config.height_px = 48;
  const auto image = pipescan::sim::renderModelPreview(model, config);
  std::printf("pipescan %s: %s has %zu triangles, preview %zu colours\n", pipescan::core::version(),
              model.name.c_str(), model.mesh.triangles.size(), image.distinctColors());
  return image.distinctColors() > 2 ? 0 : 1;
}
