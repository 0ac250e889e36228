configure_file(src/Version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/Version.cpp @ONLY)
pipescan_add_library(core
  SOURCES
    src/AtomicFile.cpp
    src/Chart.cpp
    src/Connectivity.cpp
    src/Error.cpp
    src/Image.cpp
    src/JsonFile.cpp
    src/LabelledCloud.cpp
    src/NavigationLog.cpp
    src/Labels.cpp
    src/Parallel.cpp
    src/PeakMemory.cpp
    src/OutputFolder.cpp
    src/Paths.cpp
    src/PoseJson.cpp
    src/Rpy.cpp
    src/ScanSidecar.cpp
    src/Progress.cpp
    src/Random.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/Version.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb pipescan::sys_stb pipescan::sys_pcl_io pipescan::sys_pcl_common)
target_include_directories(pipescan_core SYSTEM PRIVATE ${STB_INCLUDE_DIR})
set_source_files_properties(src/Paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "PIPESCAN_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}\";PIPESCAN_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/pipescan\"")
target_include_directories(pipescan_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# Random.cpp's normals are vectorised clones (VectorClones.hpp): without contraction of
# a * b + c into a fused multiply-add, every clone gives the same bits.
set_source_files_properties(src/Random.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math;-ffp-contract=off")
