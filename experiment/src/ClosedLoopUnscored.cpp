#include "ClosedLoopUnscored.hpp"

#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/Version.hpp"

namespace pipescan::experiment {

namespace {

using nlohmann::json;
using recognition::Association;
using recognition::Track;

const recognition::TrackingResult& headlineTracking(const ClosedLoopJob& job,
                                                    const ClosedLoopResult& r) {
  return r.tracking[static_cast<int>(job.association)];
}

// How far the SLAM moved each scan from where navigation alone put it: RMS and largest, m.
std::pair<double, double> slamCorrection(const ClosedLoopResult& r) {
  const auto& dr = r.tracking[static_cast<int>(Association::kIcnn)].T_map_scanner;
  const auto& slam = r.tracking[static_cast<int>(Association::kSlam)].T_map_scanner;
  double sum = 0, max = 0;
  const std::size_t n = std::min(dr.size(), slam.size());
  for (std::size_t k = 0; k < n; ++k) {
    const double d = (dr[k].translation() - slam[k].translation()).norm();
    sum += d * d;
    max = std::max(max, d);
  }
  return {n > 0 ? std::sqrt(sum / n) : 0.0, max};
}

}  // namespace

json unscoredMetricsJson(const ClosedLoopJob& job, const ClosedLoopResult& r,
                         const json& structure) {
  json settings = json::object();
  for (const auto& [k, v] : job.settings) settings[k] = v;
  json tracking = json::object();
  for (std::size_t a = 0; a < r.tracking.size(); ++a)
    tracking[recognition::associationName(static_cast<Association>(a))] = {
        {"tracks", r.tracking[a].tracks.size()}};
  json objects = json::array();
  const auto& tracks = headlineTracking(job, r).tracks;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    json semantic = json::object();
    for (std::size_t d = 0; d < slotCount(job); ++d)
      semantic[slotName(job, d)] = r.track_class[d][t];
    const Eigen::Vector3d& p = tracks[t].position_map;
    objects.push_back({{"track", t},
                       {"observations", tracks[t].observations.size()},
                       {"first_scan", tracks[t].observations.front().first},
                       {"last_scan", tracks[t].observations.back().first},
                       {"position_map_m", {p.x(), p.y(), p.z()}},
                       {"semantic", semantic}});
  }
  json setups = json::array();
  for (const auto& s : job.setups) {
    json models = json::object();
    for (std::size_t d = 0; d < slotCount(job); ++d)
      models[slotName(job, d)] = {{"source", s.models[d].source}};
    setups.push_back({{"name", s.name}, {"description", s.description}, {"descriptors", models}});
  }
  const auto [rms, max] = slamCorrection(r);
  return {{"settings", settings},
          {"ground_truth", false},
          {"scans", r.scans},
          {"detections", r.observations},
          {"association", recognition::associationName(job.association)},
          {"tracking", tracking},
          {"slam",
           {{"pairings_undone", r.slam_pairings_undone},
            {"correction_of_navigation_rms_m", rms},
            {"correction_of_navigation_max_m", max}}},
          {"setups", setups},
          {"headline_setup", job.setups.back().name},
          {"objects", objects},
          {"structure", structure},
          {"classes", "class ids 1..6 as the database names them; 0: no class yet"},
          {"version", core::version()}};
}

std::string unscoredReport(const ClosedLoopJob& job, const ClosedLoopResult& r) {
  std::string md = "# " + job.title + "\n\n";
  for (const auto& n : job.notes) md += n + "\n\n";
  md += core::str(
      "**No ground truth**: this mission was recorded, not simulated, so nothing below is "
      "scored. The classes are the estimates of set-up '",
      job.setups.back().name, "' on the ", recognition::associationName(job.association),
      " association's tracks; compare them with what the structure really holds.\n\n");
  const auto [rms, max] = slamCorrection(r);
  md += core::str(r.scans, " scans, ", r.observations, " detections, ",
                  headlineTracking(job, r).tracks.size(),
                  " tracks. The object SLAM moved the "
                  "scans from where navigation put them by ",
                  core::fixed(rms, 3), " m RMS (", core::fixed(max, 3), " m at most); ",
                  r.slam_pairings_undone, " pairings undone by its residual test.\n\n");
  md += "## Objects (tracks seen at least twice)\n\n| track | observations | scans | x | y | z |";
  for (std::size_t d = 0; d < slotCount(job); ++d) md += core::str(" ", slotTitle(job, d), " |");
  md += "\n|---|---|---|---|---|---|";
  for (std::size_t d = 0; d < slotCount(job); ++d) md += "---|";
  md += "\n";
  const auto& tracks = headlineTracking(job, r).tracks;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (tracks[t].observations.size() < 2) continue;
    const Eigen::Vector3d& p = tracks[t].position_map;
    md += core::str("| ", t, " | ", tracks[t].observations.size(), " | ",
                    tracks[t].observations.front().first, " to ",
                    tracks[t].observations.back().first, " | ", core::fixed(p.x(), 3), " | ",
                    core::fixed(p.y(), 3), " | ", core::fixed(p.z(), 3), " |");
    for (std::size_t d = 0; d < slotCount(job); ++d)
      md += " " + (r.track_class[d][t] == 0 ? "none" : className(job, r.track_class[d][t])) + " |";
    md += "\n";
  }
  md +=
      "\nPositions in the map frame (the first scan's navigation frame). Every track, with "
      "each observation's class, is in observations.csv; the SLAM's trajectory in "
      "trajectory.csv.\n\n![trajectories](trajectory.png)\n\n![objects](map.png)\n";
  return md;
}

}  // namespace pipescan::experiment
