#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "pipescan/core/Connectivity.hpp"
#include "pipescan/recognition/database/Preprocess.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"

namespace pipescan::recognition {

/// Semantic object segmentation (§2.4, Algorithm 2): objects where pipes meet or end, cropped
/// without their pipes.
struct SegmentationConfig {
  double line_distance_m = 0.04;  ///< tau_d of line 9: axes closer than this are coplanar
  /// tau_d of lines 10-13: an intersection joins two pipes when it lies this close to an end
  /// of each (the object's size: the longest port-to-centre distance plus a margin).
  double end_distance_m = 0.22;
  /// Collinear pipes whose facing ends are closer than this are one pipe cut short (by a gap
  /// in its inliers, a support under it): no object between them. The shortest collinear
  /// object, the R-Tee's run, holds its pipes' ends 17 cm apart (8 cm seen with its sockets).
  double min_gap_m = 0.05;
  double parallel_angle_rad = 0.15;    ///< axes within this angle are parallel (collinear pipes)
  double orthogonal_angle_rad = 0.35;  ///< axes within this of 90 degrees are orthogonal
  /// Connected pipes that leave an object within this angle of each other are one port: two
  /// pieces of one pipe, or a fitting's body (a valve's union nut, 10 to 27 degrees off its
  /// run) taken for a pipe beside the real one. A fitting's ports are 90 or 180 degrees apart.
  double port_angle_rad = 0.5;
  /// A connected pipe whose middle is within this of the object along its axis runs through
  /// the object rather than leaving it: a piece of the object's own body, no port.
  double port_min_offset_m = 0.03;
  double cluster_distance_m = 0.2;  ///< line 16: intersections closer than this are one object
  /// Line 17: an object at a free pipe end is sought among the points up to this far beyond it.
  double end_search_m = 0.25;
  int min_object_points = 60;  ///< a free end with fewer points beyond it holds no object
  /// Objects' origins are further apart than this (the shortest pipe and two ports): a free
  /// end's object nearer an object found already is that object.
  double min_separation_m = 0.2;
  double crop_radius_m = 0.2;  ///< CropObject: the largest object's half diagonal (butterfly valve)
  /// Crop: points within this of each other are one surface; the crop keeps the surfaces that
  /// reach the object's location.
  double cluster_tolerance_m = 0.025;
  double cluster_voxel_m = 0.01;  ///< ... found on a voxel copy of this leaf
  double reach_m = 0.12;  ///< a surface belongs to the object when it comes this close to it
  /// Sockets: a joined pipe's inliers up to this deep from its end may be the fitting's ...
  double socket_search_m = 0.08;
  /// ... while they stand this much proud of the pipe's own surface (half the 6.5 mm step).
  double socket_step_m = 0.003;
  /// The pipe's own surface near the end: a straight line through the medians of the 1 cm
  /// slices this far beyond socket_search_m (an axis a degree or two off the pipe makes the
  /// distance from it a ramp along the pipe; a socket is a step above the ramp); 0: the
  /// median of every inlier deeper than socket_search_m.
  double socket_reference_m = 0.12;
};

/// A pipe pair joined through an object (Algorithm 2, lines 1-15).
struct Connection {
  Eigen::Vector3f intersection = Eigen::Vector3f::Zero();
  int end_a = 0, end_b = 0;  ///< the pipes' extremities nearest the object (0 or 1)
  bool collinear = false;    ///< parallel axes (a valve or a tee's run), else orthogonal
  bool continued = false;    ///< collinear ends closer than min_gap_m: one pipe, no object
};

/// Line 1, Connected(P_i, P_j): the intersection of two pipes' axes when they are coplanar and
/// an extremity of each is near it. Parallel axes (which have no intersection) are connected
/// through the gap between their facing extremities.
std::optional<Connection> connected(const Pipe& a, const Pipe& b,
                                    const SegmentationConfig& config = {});

struct ObjectCandidate {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< scan frame, m
  bool at_intersection = false;  ///< from line 16 (pipes meet), else line 17 (a free end)
  std::vector<int> pipes;        ///< connected pipes, indices into the pipe list
  int ports = 0;                 ///< directions the connected pipes leave the object in
  int collinear_pairs = 0;       ///< pairs of ports that are collinear (opposite)
  int orthogonal_pairs = 0;      ///< ... and orthogonal
  core::Connectivity group = core::Connectivity::kOneOrNone;  ///< Table 4, from the ports
  std::vector<std::size_t> crop;                              ///< scan point indices, ascending
};

/// Algorithm 2, lines 18-28: candidates at the pipes' intersections and at free extremities,
/// each cropped from `points[remaining]` (the scan without planes) without the pipes' inliers
/// and without the points nearer another candidate.
std::vector<ObjectCandidate> segmentObjects(const Points& points,
                                            const std::vector<std::size_t>& remaining,
                                            const std::vector<Pipe>& pipes,
                                            const SegmentationConfig& config = {});

}  // namespace pipescan::recognition
