#pragma once

#include <cstddef>
#include <vector>

#include "pipescan/recognition/database/ViewDatabase.hpp"

namespace pipescan::recognition {

struct ClassifyConfig {
  int k = 1;  ///< nearest views that vote; 1: the nearest view decides (the paper's rule)
};

struct ClassScore {
  int class_id = 0;
  double distance = 0.0;  ///< chi-square distance of the class's nearest view
  int votes = 0;          ///< among the k nearest views
};

struct Classification {
  int class_id = 0;                 ///< the recognised class
  double distance = 0.0;            ///< to the nearest view
  std::size_t view = 0;             ///< index of the nearest view in the database
  std::vector<ClassScore> ranking;  ///< every class, best first
  bool from_view = true;  ///< false: a CropClassifier's answer, no database view behind it
};

/// Matches a view's descriptors against every database view many-to-many with the chi-square
/// distance (§2.5): the nearest view decides, or with k > 1 the k nearest vote (ties go to
/// the class with the nearer view).
Classification classify(const Descriptors& query, const ViewDatabase& db, DescriptorType type,
                        const ClassifyConfig& config = {});

}  // namespace pipescan::recognition
