# recognition runs on real scans: it never links the simulator (tests/Architecture.cmake).
pipescan_add_library(recognition
  SOURCES
    src/ChiSquare.cpp
  PUBLIC_DEPS pipescan::core Eigen3::Eigen)
