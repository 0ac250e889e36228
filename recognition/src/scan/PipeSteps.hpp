#pragma once

// Internal to recognition/src/scan: the steps of pipe detection around Algorithm 1 (§2.3) and
// the cylinder geometry they share. detectPipes (Pipes.hpp) runs them in order; the tests call
// them one by one.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "pipescan/recognition/scan/Pipes.hpp"

namespace pipescan::recognition::pipes {

/// The surface along a pipe's axis is read in slices this long, m: a socket (3 cm deep) spans
/// three, the scan's lines (4.5 mm apart at 3 m) leave none empty.
constexpr float kSliceM = 0.01f;

/// A point against a pipe's axis: its offset from `pipe.point` and how far along the axis it
/// lies, m. How far it lies off the pipe-sized surface is asked only of points in range (the
/// loops over a scan's candidates test `t` first).
struct AxisPoint {
  Eigen::Vector3f d;
  float t;
  /// Distance from the axis minus `radius`, m.
  float offSurface(const Pipe& pipe, float radius) const {
    return (d - t * pipe.direction).norm() - radius;
  }
};
inline AxisPoint onAxis(const Pipe& pipe, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = p - pipe.point;
  return {d, pipe.direction.dot(d)};
}

/// The pipe's extremities: its inliers projected on the axis, minimum and maximum (§2.3); the
/// axis point moves to their middle.
void setExtent(Pipe& pipe, const Points& points);
/// The radius of the circle fitted to the pipe's own points across its axis, m.
float refitRadius(const Pipe& pipe, const Points& points);
/// The median of |e|.
float medianAbs(std::vector<float> e);
/// Median distance of points[indices] from the pipe-sized cylinder about `line`'s axis, m.
float offSurface(const Pipe& line, const std::vector<std::size_t>& indices, const Points& points,
                 const PipeConfig& config);

/// The pipe-sized cylinder that fits a pipe's inliers best, from its axis.
struct AxisFit {
  Eigen::Vector3f point, direction;
  float before = 0, after = 0;  ///< median |distance to the axis - radius|, m, before and after
  float shift = 0;              ///< how far the axis moved at the pipe's middle, m
};
/// Levenberg-Marquardt on the points' distances to the axis, the radius known; no fit when the
/// axis already fits within `good_enough`, m.
AxisFit fitAxis(const Pipe& pipe, const Points& points, const PipeConfig& config,
                float good_enough = 0);
/// A short piece whose own fit is wider than a pipe: a fitting's body or run.
bool fittingPiece(const Pipe& pipe, const Points& points, const PipeConfig& config);
/// Where p projects on the pipe's axis, from its point, m.
float along(const Pipe& pipe, const Eigen::Vector3f& p);
/// Algorithm 1, line 6: Colinear(Pj, Pk), and with Overlapped(Pj, Pk).
bool collinear(const Pipe& a, const Pipe& b, const PipeConfig& config);
bool duplicates(const Pipe& a, const Pipe& b, const PipeConfig& config);

/// Gives each pipe the free `candidates` on its surface away from its ends, in the wider band
/// (PipeConfig::Ends::interior_band_outer_m).
void absorbInterior(std::vector<Pipe>& pipes, const Points& points,
                    const std::vector<std::size_t>& candidates, const PipeConfig& config = {});

/// Pushes each pipe's ends along its axis over the free `candidates` on its surface, up to the
/// first slice that stands proud of it (PipeConfig::Ends::max_extension_m).
void extendToFittings(std::vector<Pipe>& pipes, const Points& points,
                      const std::vector<std::size_t>& candidates, const PipeConfig& config = {});

/// Joins collinear pipes across a gap of at most PipeConfig::GapBridging::max_gap_m that the scan
/// explains with a pipe: one pipe-sized cylinder fits both (PipeConfig::GapBridging::joint_fit_m),
/// and along its axis each ray of `points` (the whole scan, sensor at the origin) that would
/// meet the pipe's surface in the gap either meets it there, with no socket or spigot on it,
/// or stops well before it at an occluder away from the axis, or there is no ray; a ray that
/// passes through where the pipe would be, or meets something on its line, keeps them apart.
/// The free `candidates` on the surface in the gap join the pipe.
void bridgeGaps(std::vector<Pipe>& pipes, const Points& points,
                const std::vector<std::size_t>& candidates, const PipeConfig& config = {});

/// Algorithm 1, lines 5-10: merges the collinear, overlapping detections of one pipe.
std::vector<Pipe> mergePipes(std::vector<Pipe> detections, const Points& points,
                             const PipeConfig& config = {});

/// Beyond Algorithm 1: a merged pipe cut where 1 cm slices of its inliers stand
/// `fitting_step_m` proud of its own surface (a fitting's socket joined to the pipes beside it),
/// the proud points leaving it, unless they are pipe the axis misses (`proud_refit_min_m`),
/// and where the surface under its axis steps (a fitting's body beside a pipe), unless both
/// sides are long or both pipe-sized (`step_rejoin_radius_m`); pipe-sized pieces closer than
/// `piece_join_gap_m` are one again.
std::vector<Pipe> splitAtFittings(const Pipe& pipe, const Points& points,
                                  const PipeConfig& config = {});

/// A piece of a merged pipe whose inliers lie further than PipeConfig::Merge::refit_offset_m
/// (median) from the pipe-sized cylinder about its axis gets the pipe-sized cylinder that fits them
/// best (Levenberg-Marquardt on point and direction, the radius known), unless that moves the axis
/// further than Algorithm 1's collinear test allows; its ends follow.
void refitAxis(Pipe& pipe, const Points& points, const PipeConfig& config = {});

}  // namespace pipescan::recognition::pipes
