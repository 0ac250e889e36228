#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <string>

#include "pipescan/core/LabelledCloud.hpp"

namespace pipescan::ros {

/// A sensor_msgs/PointCloud2 as the labelled cloud of a real scan (label and instance 0,
/// unknown): x y z from the fields of those names, intensity from `intensity` (or `i`), the
/// laser line from `line` (or `ring`) and the time in the scan from `t` (or `time`) when the
/// cloud has them. Any field order and numeric type, either byte order as the message says,
/// organised or not; points with a NaN or infinite coordinate are dropped (a real scanner's
/// "no return"). Throws core::InputError (reason only; the caller names the bag, topic and
/// stamp) for a cloud without x, y or z, a field outside the point, or data shorter than the
/// header says.
core::LabelledCloud decodeCloud(const sensor_msgs::PointCloud2& msg);

}  // namespace pipescan::ros
