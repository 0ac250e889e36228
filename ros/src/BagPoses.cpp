// Poses from a bag through tf2's buffer: the same interpolation and chaining a ROS node doing
// lookupTransform at the cloud's stamp would get.
#include "BagPoses.hpp"

#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>

#include "pipescan/core/Error.hpp"

namespace pipescan::ros {

namespace {

Eigen::Isometry3d isometry(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  T.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

geometry_msgs::TransformStamped fromOdometry(const nav_msgs::Odometry& m) {
  geometry_msgs::TransformStamped t;
  t.header = m.header;
  t.child_frame_id = m.child_frame_id;
  t.transform.translation.x = m.pose.pose.position.x;
  t.transform.translation.y = m.pose.pose.position.y;
  t.transform.translation.z = m.pose.pose.position.z;
  t.transform.rotation = m.pose.pose.orientation;
  return t;
}

}  // namespace

BagPoses::BagPoses(const rosbag::Bag& bag, const std::string& bag_name,
                   const PoseSourceChoice& choice)
    : bag_name_(bag_name), odometry_topic_(choice.odometry_topic), world_(choice.world_frame) {
  rosbag::View all(bag);
  // tf2 forgets samples older than its cache time: the whole bag is kept.
  const double span = std::max(1.0, (all.getEndTime() - all.getBeginTime()).toSec() + 10.0);
  buffer_ = std::make_unique<tf2::BufferCore>(::ros::Duration(span));
  if (!odometry_topic_.empty()) {
    rosbag::View odometry(bag, rosbag::TopicQuery(odometry_topic_));
    for (const rosbag::MessageInstance& m : odometry) {
      const auto msg = m.instantiate<nav_msgs::Odometry>();
      if (!msg) continue;
      if (msg->header.frame_id.empty() || msg->child_frame_id.empty())
        throw core::InputError(
            core::str("odometry on ", odometry_topic_, " at stamp ", msg->header.stamp.toSec(),
                      " names no frame (header.frame_id and child_frame_id "
                      "are both needed)"),
            bag_name_);
      odometry_parent_ = msg->header.frame_id, odometry_child_ = msg->child_frame_id;
      addTransform(fromOdometry(*msg), false);
    }
    if (odometry_child_.empty())
      throw core::InputError(core::str("no odometry message on ", odometry_topic_), bag_name_);
  }
  rosbag::View tf(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  for (const rosbag::MessageInstance& m : tf) {
    const auto msg = m.instantiate<tf2_msgs::TFMessage>();
    if (!msg) continue;
    for (const auto& t : msg->transforms)
      // The odometry is the body's pose: a tf of the same frame (often the truth, or the
      // odometry republished) would give it a second parent.
      if (odometry_child_.empty() || t.child_frame_id != odometry_child_)
        addTransform(t, m.getTopic() == "/tf_static");
  }
}

void BagPoses::addTransform(const geometry_msgs::TransformStamped& t, bool is_static) {
  const auto [it, inserted] = parent_.emplace(t.child_frame_id, t.header.frame_id);
  if (!inserted && it->second != t.header.frame_id)
    throw core::InputError(core::str("tf gives frame '", t.child_frame_id, "' two parents ('",
                                     it->second, "' and '", t.header.frame_id, "')"),
                           bag_name_);
  if (!is_static) {
    dynamic_children_.insert(t.child_frame_id);
    stamps_[t.child_frame_id].push_back(t.header.stamp);
  }
  // tf2 refuses (and reports on its console) a transform with NaN or without frames.
  if (!buffer_->setTransform(t, "bag", is_static))
    throw core::InputError(
        core::str("a transform '", t.header.frame_id, "' -> '", t.child_frame_id, "' at stamp ",
                  t.header.stamp.toSec(), " is not valid (an empty frame or a NaN)"),
        bag_name_);
}

void BagPoses::resolveFrames(const std::string& scanner) {
  std::vector<std::string> chain = {scanner};  // scanner, its parent, ..., the root
  while (parent_.count(chain.back()) && chain.size() <= parent_.size())
    chain.push_back(parent_.at(chain.back()));
  if (!odometry_child_.empty()) {
    world_ = odometry_parent_, body_ = odometry_child_;
  } else {
    if (chain.size() == 1) {
      std::string frames;
      for (const auto& [child, parent] : parent_) frames += " " + child;
      throw core::InputError(
          core::str("the clouds' frame '", scanner, "' is in no tf transform (frames in the bag:",
                    frames.empty() ? " none" : frames, ")"),
          bag_name_);
    }
    if (world_.empty()) world_ = chain.back();
    body_ = scanner;
    for (const std::string& f : chain) {
      if (f == world_) break;
      if (dynamic_children_.count(f)) {
        body_ = f;
        break;
      }
    }
  }
}

Eigen::Isometry3d BagPoses::lookup(const std::string& target, const std::string& source,
                                   const ::ros::Time& stamp) const {
  try {
    return isometry(buffer_->lookupTransform(target, source, stamp).transform);
  } catch (const tf2::TransformException& e) {
    throw core::InputError(
        core::str("no pose of '", source, "' in '", target, "' at stamp ", stamp.sec, ".",
                  std::to_string(stamp.nsec + 1000000000).substr(1), ": ", e.what()),
        bag_name_);
  }
}

std::vector<::ros::Time> BagPoses::bodyStamps() const {
  std::vector<::ros::Time> out;
  std::string f = body_;
  // At most one step per frame: a cycle in the tree (tf2 refuses its lookups) ends here too.
  for (std::size_t steps = 0; steps <= parent_.size() && f != world_ && parent_.count(f);
       ++steps, f = parent_.at(f)) {
    const auto it = stamps_.find(f);
    if (it != stamps_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string BagPoses::describe() const {
  if (!odometry_child_.empty())
    return core::str("odometry ", odometry_topic_, " (", world_, " -> ", body_, ")");
  return core::str("tf ", world_, " -> ", body_);
}

}  // namespace pipescan::ros
