#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// Pipe detection (§2.3, Algorithm 1): cylinders of the known radius found by RANSAC with
/// normals, split into runs along their axis, duplicated detections of one pipe merged, then
/// cut at fittings and joined across occlusions. Lengths in m, angles in rad.
struct PipeConfig {
  double radius_m = 0.032;  ///< the pipes' known radius (64 mm PVC, §2.3)
  /// A scan point belongs to a detected pipe when, along the run, its distance from the axis
  /// is within these of the known radius (the voxel copy only proposes the model): less than
  /// half the sockets' 6.5 mm step outside, less than the R-Socket spigot's 7 mm step inside.
  double point_band_inner_m = 0.005;
  double point_band_outer_m = 0.0035;
  int min_points = 300;  ///< scan points a merged pipe needs
  /// Shorter pipes are fittings' sockets and bodies, m. Structures hold pipes from 10 cm
  /// between fittings, seen 8 to 10 cm long and found shorter (RANSAC's ends stop short of the
  /// sockets); a fitting's socket or run that fits a pipe-sized cylinder is stopped by its
  /// radius instead (cuts.body_min_radius_m).
  double min_length_m = 0.065;

  /// Algorithm 1, line 4 (DetectPipes): RANSAC cylinders of the known radius with normals, on a
  /// voxel copy in overlapping chunks, split into runs along their axis.
  struct Ransac {
    double voxel_m = 0.012;            ///< voxel grid of the copy RANSAC runs on
    double normal_radius_m = 0.024;    ///< normals of that copy (2 voxels: about 12 neighbours)
    double radius_tolerance_m = 0.01;  ///< RANSAC samples radii within this of the known radius ...
    /// ... and a refined fit further than this from it is no pipe (a fitting's socket or body
    /// seen from one side fits a cylinder of about the pipe's radius with a shifted axis).
    double fit_tolerance_m = 0.004;
    /// RANSAC inlier test: distance to the surface plus normal_weight x the normal's angle (rad).
    double distance_threshold_m = 0.012;
    double normal_weight = 0.05;
    double chunk_m = 0.4;  ///< RANSAC runs in cubes of this size (see ransacRuns)
    /// Grids of chunks, each shifted by 1 / chunk_passes of a chunk: a pipe cut by one grid's
    /// chunk boundary lies whole in a chunk of the next (docs/recognition.md, "Scan pipeline").
    int chunk_passes = 2;
    int chunk_min_inliers = 40;  ///< voxel points a RANSAC round needs in a chunk
    double run_gap_m = 0.05;     ///< inliers further apart along the axis are separate runs
    int max_pipes = 40;          ///< RANSAC rounds per chunk at most
    int max_iterations = 200;    ///< RANSAC iterations per round (samples drawn near each other)
    double sample_distance_m = 0.1;  ///< RANSAC's two samples at most this far apart
  } ransac;

  /// Algorithm 1, lines 5-10: Colinear() and Overlapped() detections of one pipe merged.
  struct Merge {
    // Algorithm 1's Colinear() and Overlapped(); chunk pieces of one pipe fit a little apart.
    double angle_rad = 0.15;  ///< axes within this angle are parallel ...
    double offset_m = 0.03;   ///< ... and collinear when each passes this close to the other
    double overlap_m = 0.03;  ///< runs overlap, or leave a gap below this, along the axis
    /// A piece cut from a merged pipe whose inliers lie further than this from the merged axis's
    /// cylinder (median of |distance - radius|), m, gets its own axis (refitAxis): 0 = never.
    /// A pipe's own fit leaves about 2 mm at 3 to 4 m.
    double refit_offset_m = 0.004;
  } merge;

  /// Beyond Algorithm 1: a merged pipe cut where a fitting joined it to the pipes beside it
  /// (splitAtFittings), and fittings' bodies that fit a pipe-sized cylinder refused.
  struct FittingCuts {
    /// A merged pipe is cut where its inliers stand this much proud of its own surface (half
    /// the sockets' 6.5 mm step): a fitting joined to the pipes beside it.
    double step_m = 0.003;
    /// ... unless they stand proud over at least this along it and their own circle fit is
    /// no wider than step_rejoin_radius_m (a socket's is 38.5 mm): the pipe beyond a fitting
    /// that the merged axis misses, m (0: every proud slice is cut).
    double proud_refit_min_m = 0.05;
    /// ... and where the median distance from the axis of the jump_window_m on either side of
    /// a point differs by more than this, m: a fitting's body fitted with the pipe beside it
    /// under one compromise axis (the R-Tee's 35 mm body 3 mm proud of the pipe, or the pipe 2
    /// to 3 mm inside an axis fitted to the tee, then 4 to 6 mm proud); 0 turns it off.
    double jump_m = 0.002;
    double jump_window_m = 0.03;     ///< each side's window along the axis, m
    int jump_min_points = 20;        ///< inliers each window needs for the test
    double jump_significance = 3.0;  ///< ... and the step this many standard errors of the medians
    /// ... and one side shorter than this, m (0: any): a step between two long pieces is the
    /// scan's own skew or a leaning axis through one pipe, not a fitting.
    double step_long_side_m = 0.15;
    /// A piece shorter than body_max_length_m whose own cylinder fit (Levenberg-Marquardt on its
    /// points alone) is wider than this is a fitting's body, not a pipe, m (0: off): pipes are
    /// 32 mm, the R-Tee's body 35 mm, the sockets 38.5 mm.
    double body_min_radius_m = 0.034;
    double body_max_length_m = 0.2;  ///< ... the R-Tee's run with its sockets is 17 cm, m
    /// Pieces a step cut apart that both fit a circle no wider than this are one pipe again
    /// (0: every step stays cut), m.
    double step_rejoin_radius_m = 0.034;
    /// ... and so are pipe-sized pieces that could each be a pipe on their own (min_length_m,
    /// min_points) that proud slices cut apart, when their facing ends are closer than this (0:
    /// never), m: a support's leg under a pipe cuts 3 to 5 cm out of it. (Pipes found apart are
    /// not joined: a pipe's end can reach 7 cm into a Ball-Valve's socket, and two such ends are
    /// 5 cm apart across it. The middle of an R-Tee's run between its sockets, 7 to 8 cm, keeps
    /// only a few of its surface's points within the band.)
    double piece_join_gap_m = 0.05;
  } cuts;

  /// Beyond Algorithm 1: the points a pipe owns away from its ends and beyond them (absorbInterior,
  /// extendToFittings).
  struct Ends {
    /// A pipe's ends may be pushed outward along its axis, 1 cm slice by slice, while the points
    /// there lie on its surface and not proud of it (a socket: the object starts), up to this
    /// far, m. Off (0): the walk takes a fitting's socket rim and spigot as readily as the pipe,
    /// and the crops lose as many object points as they shed pipe points.
    double max_extension_m = 0.0;
    /// ... stopping at the first slice whose median stands this proud of the surface, m: the
    /// sockets stand 6.5 mm proud, the pipe's own points beyond a RANSAC end up to 3 mm (the
    /// scanner's noise is skewed outward there).
    double extension_stop_m = 0.0045;
    /// Away from its ends (further than interior_margin_m) a pipe has no socket on it, so its
    /// noisier points up to this far outside its surface are its own too, m (at 3 to 4 m the
    /// scanner puts a tenth of a pipe's points 3.5 to 9 mm proud of it, and they went into the
    /// crops of the objects beside).
    double interior_band_outer_m = 0.009;
    double interior_band_inner_m = 0.009;  ///< ... and inside it (no spigot there either)
    double interior_margin_m = 0.05;
  } ends;

  /// Beyond Algorithm 1: collinear pipes joined across a gap the scan explains with a pipe
  /// (bridgeGaps).
  struct GapBridging {
    /// Two collinear pipes whose facing ends are at most this far apart are one pipe when
    /// nothing the scanner saw contradicts it along the gap (0: never), m: a leg or an object in
    /// front of a pipe hides a piece of it, and Algorithm 1 alone leaves two pipes (and two
    /// free ends that look like objects). See bridgeGaps.
    double max_gap_m = 0.25;
    /// A return this much nearer than the pipe's surface on its ray, and further than
    /// bridge_clearance_m from the axis, is an occluder: it hides the gap, m.
    double occluder_m = 0.05;
    /// ... nearer than that to the axis it is something on the pipe's line (a valve's body, a
    /// butterfly valve's disc is 0.12 m across): the gap is not bridged, m.
    double clearance_m = 0.15;
    /// A return this much beyond the pipe's surface on its ray sees through the gap: there is no
    /// pipe, m.
    double through_m = 0.03;
    /// A 1 cm slice of the gap whose median surface return lies further than this outside the
    /// pipe's surface (a socket, 6.5 mm proud; a body) or inside it (a spigot, 7 mm) is a
    /// fitting, m.
    double fitting_m = 0.003;
    /// Two pieces are one pipe only if one pipe-sized cylinder fits both: the median distance of
    /// each one's points from its surface at most this, m (the scan's noise at 4 m: 2 to 3 mm).
    double joint_fit_m = 0.004;
    /// A third pipe whose axis passes this close to the gap's, inside the gap, ... , m
    double branch_axis_m = 0.04;
    /// ... with an end this close to the gap, enters a fitting there (an R-Tee's branch): the
    /// gap is not bridged, m (Algorithm 2's tau_d for lines and for ends).
    double branch_end_m = 0.22;
  } bridge;
};

struct Pipe {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();       ///< on the axis
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  ///< unit, from ends[0] to ends[1]
  float radius = 0;                                      ///< fitted, m
  std::array<Eigen::Vector3f, 2> ends;                   ///< extremities, on the axis
  std::vector<std::size_t> inliers;                      ///< scan point indices, ascending

  float length() const { return (ends[1] - ends[0]).norm(); }
};

struct PipeResult {
  std::vector<Pipe> detections;  ///< Algorithm 1, line 4: every run found, before merging
  std::vector<Pipe> pipes;       ///< line 10: after merging, no duplicates
};

/// Finds the pipes among `points[candidates]` (the scan without its planes).
PipeResult detectPipes(const Points& points, const std::vector<std::size_t>& candidates,
                       const PipeConfig& config = {});

/// Distance from p to the infinite axis of `pipe`.
float axisDistance(const Pipe& pipe, const Eigen::Vector3f& p);

}  // namespace pipescan::recognition
