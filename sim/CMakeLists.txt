pipescan_add_library(sim
  SOURCES
    src/Embree.cpp
    src/Render.cpp
  PUBLIC_DEPS pipescan::core pipescan::models Eigen3::Eigen
  PRIVATE_DEPS embree TBB::tbb)
