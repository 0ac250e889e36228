pipescan_add_library(sim
  SOURCES
    src/Embree.cpp
    src/RandomScene.cpp
    src/RayScene.cpp
    src/Render.cpp
    src/SceneCheck.cpp
    src/SceneExport.cpp
    src/SceneFile.cpp
    src/SceneMeshes.cpp
    src/SceneTruth.cpp
  PUBLIC_DEPS pipescan::core pipescan::models Eigen3::Eigen
  PRIVATE_DEPS embree TBB::tbb yaml-cpp)
