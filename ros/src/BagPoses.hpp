#pragma once

// The vehicle's poses as a recorded bag holds them: an odometry topic and the tf tree, kept in
// tf2's buffer (interpolated between samples, frames chained, static transforms latched).

#include <rosbag/bag.h>
#include <tf2/buffer_core.h>

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace pipescan::ros {

struct PoseSourceChoice {
  std::string odometry_topic;       ///< non-empty: poses of the body from this topic
  std::string world_frame;          ///< tf mode: the world frame (empty: the tree's root)
  std::vector<std::string> frames;  ///< every frame the bag's tf names, for errors
};

/// Reads the bag's odometry (when chosen) and /tf, /tf_static into one buffer.
class BagPoses {
 public:
  /// `bag_name` names the errors. Throws core::InputError for an odometry message without
  /// frames.
  BagPoses(const rosbag::Bag& bag, const std::string& bag_name, const PoseSourceChoice& choice);

  /// The world and body frames for clouds in `scanner_frame`: odometry's parent and child, or
  /// in tf mode the root of the tree and the child of the dynamic transform nearest the
  /// scanner. Throws core::InputError when the scanner frame is not in the tree.
  void resolveFrames(const std::string& scanner_frame);
  const std::string& worldFrame() const { return world_; }
  const std::string& bodyFrame() const { return body_; }

  /// T_target_source at `stamp`; throws core::InputError quoting tf2 (a gap in the chain, a
  /// stamp outside the samples' span).
  Eigen::Isometry3d lookup(const std::string& target, const std::string& source,
                           const ::ros::Time& stamp) const;
  /// The stamps of the body's own samples (odometry, or the dynamic transforms between world
  /// and body), sorted, each once.
  std::vector<::ros::Time> bodyStamps() const;
  std::string describe() const;  ///< "odometry /nav (odom -> base_link)" or "tf world -> laser"

 private:
  void addTransform(const geometry_msgs::TransformStamped& t, bool is_static);

  std::string bag_name_, odometry_topic_, world_, body_;
  std::unique_ptr<tf2::BufferCore> buffer_;
  std::map<std::string, std::string> parent_;               // child -> parent, as tf names them
  std::set<std::string> dynamic_children_;                  // children of non-static transforms
  std::map<std::string, std::vector<::ros::Time>> stamps_;  // child -> its dynamic stamps
  std::string odometry_parent_, odometry_child_;
};

}  // namespace pipescan::ros
