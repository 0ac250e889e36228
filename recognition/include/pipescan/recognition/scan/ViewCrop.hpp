#pragma once

#include <Eigen/Core>

#include "pipescan/recognition/database/Preprocess.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"
#include "pipescan/recognition/scan/Segmentation.hpp"

namespace pipescan::recognition {

/// A database view cut the way a mission's crops are (the database "as the crops see it"): the
/// view of an object with pipe stubs at its ports goes through pipe detection and semantic
/// segmentation, and the candidate nearest the object's origin gives the crop. Empty when no
/// candidate lies within `max_distance_m` of the origin (its pipes hidden behind it, say):
/// such a view would not be cropped in a mission either.
Points cropLikeScan(const Points& view, const Eigen::Vector3f& object_origin,
                    const PipeConfig& pipes = {}, const SegmentationConfig& segmentation = {},
                    double max_distance_m = 0.15);

}  // namespace pipescan::recognition
