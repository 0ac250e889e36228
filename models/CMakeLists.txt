pipescan_add_library(models
  SOURCES
    src/Builtin.cpp
    src/Catalog.cpp
    src/Gltf.cpp
    src/Mesh.cpp
    src/ModelFile.cpp
    src/Primitives.cpp
  PUBLIC_DEPS pipescan::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS assimp::assimp TinyGLTF::TinyGLTF yaml-cpp)
