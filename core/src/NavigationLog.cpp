#include "pipescan/core/NavigationLog.hpp"

#include <algorithm>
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
// The DVL's bottom lock per sample (1 locked, 0 lost); logs without the column had it always.
constexpr const char* kHeaderWithDvl =
    "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw,dvl";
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
  if (!std::getline(in, line) || (line != kHeader && line != kHeaderWithDvl))
    throw InputError(str("the first line is not the navigation header '", kHeaderWithDvl, "'"),
                     name, 1);
  const int columns = line == kHeader ? 13 : 14;
  std::vector<NavigationRow> out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    double v[14] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    const char* p = line.c_str();
    for (int k = 0; k < columns; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(p, &end);
      const bool last = k == columns - 1;
      const bool true_pose = k >= 1 && k <= 6;  // NaN there: a log without ground truth
      if (end == p || !(std::isfinite(v[k]) || (true_pose && std::isnan(v[k]))) ||
          (!last && *end != ',') || (last && *end != '\0'))
        throw InputError(
            str("expected ", columns, " comma-separated numbers, column ", k + 1, " is not one"),
            name, number);
      p = end + 1;
    }
    const int nans =
        static_cast<int>(std::count_if(v + 1, v + 7, [](double x) { return std::isnan(x); }));
    if (nans != 0 && nans != 6)
      throw InputError("the true pose (columns 2 to 7) is either all numbers or all nan", name,
                       number);
    if (nans == 6) std::fill(v + 1, v + 7, 0.0);
    if (v[13] != 0 && v[13] != 1)
      throw InputError(str("column 14 (dvl) is ", v[13], ", not 0 or 1"), name, number);
    if (!out.empty() && !(v[0] > out.back().t_s))
      throw InputError(str("time ", v[0], " s does not follow ", out.back().t_s, " s"), name,
                       number);
    out.push_back({v[0], nans == 0, pose(v + 1), pose(v + 7), v[13] == 1});
  }
  if (out.empty()) throw InputError("no navigation samples", name);
  return out;
}

double dvlLostSeconds(const std::vector<NavigationRow>& log, double t0_s, double t1_s) {
  double lost = 0;
  for (std::size_t k = 1; k < log.size(); ++k)
    if (!log[k].dvl_locked && log[k].t_s > t0_s && log[k].t_s <= t1_s)
      lost += log[k].t_s - log[k - 1].t_s;
  return lost;
}

}  // namespace pipescan::core
