pipescan_add_library(sim
  SOURCES
    src/Embree.cpp
    src/Mission.cpp
    src/MissionFile.cpp
    src/MissionPictures.cpp
    src/Navigation.cpp
    src/ObjectViews.cpp
    src/RandomScene.cpp
    src/RayScene.cpp
    src/Render.cpp
    src/SceneCheck.cpp
    src/SceneExport.cpp
    src/SceneFile.cpp
    src/SceneMeshes.cpp
    src/SceneTruth.cpp
    src/Refraction.cpp
    src/ScanBenchmark.cpp
    src/ScanKernels.cpp
    src/ScanOutput.cpp
    src/Scanner.cpp
    src/ScannerModel.cpp
    src/ScannerProfile.cpp
    src/Trajectory.cpp
  PUBLIC_DEPS pipescan::core pipescan::models Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS embree TBB::tbb yaml-cpp)
# The kernels' loops compute both sides of a choice and then pick one, and store every lane
# whether it changed or not (that is how they vectorise); the first two flags let the compiler
# do so and change no value. The third keeps a * b + c two roundings in every clone (the
# AVX-512 one could fuse them): the same bits on every processor.
set_source_files_properties(src/ScanKernels.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-trapping-math;-fallow-store-data-races;-ffp-contract=off")
