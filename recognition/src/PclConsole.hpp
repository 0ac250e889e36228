#pragma once

#include <pcl/console/print.h>

namespace pipescan::recognition {

/// PCL prints warnings and errors for ordinary cases (a view with no smooth region, a RANSAC
/// sample of two identical points); pipescan reports what matters itself. Process-wide, once.
inline void quietPcl() {
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
}

}  // namespace pipescan::recognition
