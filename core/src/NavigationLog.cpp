#include "pipescan/core/NavigationLog.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Rpy.hpp"

namespace pipescan::core {

namespace {

constexpr const char* kHeader =
    "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw";
constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(const double* v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T.linear() = rotationFromRpy(v[3] * kDeg, v[4] * kDeg, v[5] * kDeg);
  return T;
}

}  // namespace

std::vector<NavigationRow> readNavigationLog(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::istringstream in(readFile(file));
  std::string line;
  if (!std::getline(in, line) || line != kHeader)
    throw InputError(str("the first line is not the navigation header '", kHeader, "'"), name, 1);
  std::vector<NavigationRow> out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    double v[13];
    const char* p = line.c_str();
    for (int k = 0; k < 13; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(p, &end);
      if (end == p || !std::isfinite(v[k]) || (k < 12 && *end != ',') || (k == 12 && *end != '\0'))
        throw InputError(str("expected 13 comma-separated numbers, column ", k + 1, " is not one"),
                         name, number);
      p = end + 1;
    }
    if (!out.empty() && !(v[0] > out.back().t_s))
      throw InputError(str("time ", v[0], " s does not follow ", out.back().t_s, " s"), name,
                       number);
    out.push_back({v[0], pose(v + 1), pose(v + 7)});
  }
  if (out.empty()) throw InputError("no navigation samples", name);
  return out;
}

}  // namespace pipescan::core
