pipescan_add_library(sim
  SOURCES
    src/scene/Embree.cpp
    src/scene/RandomScene.cpp
    src/scene/RayScene.cpp
    src/scene/Render.cpp
    src/scene/SceneCheck.cpp
    src/scene/SceneExport.cpp
    src/scene/SceneFile.cpp
    src/scene/SceneMeshes.cpp
    src/scene/SceneTruth.cpp
    src/scanner/Refraction.cpp
    src/scanner/ScanBenchmark.cpp
    src/scanner/ScanKernels.cpp
    src/scanner/ScanOutput.cpp
    src/scanner/Scanner.cpp
    src/scanner/ScanLineFan.cpp
    src/scanner/ScanLineReturns.cpp
    src/scanner/ScanLineVisibility.cpp
    src/scanner/ScanLinePeaks.cpp
    src/scanner/ScanLineNoise.cpp
    src/scanner/ScanLineReconstruction.cpp
    src/scanner/ScannerModel.cpp
    src/scanner/ScanNames.cpp
    src/scanner/ScannerProfile.cpp
    src/scanner/SecondBounces.cpp
    src/scanner/VisibleSpots.cpp
    src/scanner/WaterReturns.cpp
    src/scanner/WaterScattering.cpp
    src/scanner/SensorEffects.cpp
    src/scanner/SingleScan.cpp
    src/mission/Mission.cpp
    src/mission/MissionFile.cpp
    src/mission/MissionPictures.cpp
    src/mission/Navigation.cpp
    src/mission/ObjectViews.cpp
    src/mission/Trajectory.cpp
  PUBLIC_DEPS pipescan::core pipescan::models Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS embree TBB::tbb yaml-cpp)
# The domains' private headers are included by their folder (scene/SceneMeshes.hpp).
target_include_directories(pipescan_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The kernels' loops compute both sides of a choice and then pick one, and store every lane
# whether it changed or not (that is how they vectorise); the first two flags let the compiler
# do so and change no value. The third keeps a * b + c two roundings in every clone (the
# AVX-512 one could fuse them): the same bits on every processor.
# (-fallow-store-data-races is GCC's; clang, for the fuzz targets, has no such flag.)
set_source_files_properties(src/scanner/ScanKernels.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math;$<$<CXX_COMPILER_ID:GNU>:-fallow-store-data-races>;-ffp-contract=off")
