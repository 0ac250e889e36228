#pragma once

// A view database of six classes with one view each, every histogram flat: classification
// always has an answer, so every stage after the descriptors runs too. For tests and fuzz
// targets that exercise the scan pipeline on clouds no real database was made for.

#include <string>

#include "pipescan/recognition/database/ViewDatabase.hpp"

namespace pipescan::test {

inline recognition::ViewDatabase flatDatabase() {
  recognition::ViewDatabase db;
  for (int id = 1; id <= 6; ++id) {
    db.config.classes.push_back({id, "C" + std::to_string(id), "c" + std::to_string(id), {}});
    recognition::DatabaseView v;
    v.class_id = id;
    for (const auto type : recognition::kAllDescriptors)
      v.descriptors[static_cast<std::size_t>(type)] = {
          recognition::Histogram(recognition::descriptorBins(type), 1.0f + 0.1f * id)};
    db.views.push_back(v);
  }
  return db;
}

}  // namespace pipescan::test
