cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's VTK config needs the MPI C target (docs/building.md).
project(pipescan VERSION 0.1.0 DESCRIPTION "Synthetic underwater laser scans of pipe structures" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PIPESCAN_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(PIPESCAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PIPESCAN_BUILD_BENCH "Build the benchmarks" ON)
option(PIPESCAN_FUZZ "Build the fuzz targets with libFuzzer (clang; the fuzz preset)" OFF)
set(PIPESCAN_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

# The libraries are static, and also linked into libpipescan-commands.so (tools/): PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(PipescanTarget)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(embree 3 REQUIRED)
# The object SLAM's pose graph (recognition/src/slam).
find_package(Ceres 2.1 REQUIRED)
# PyTorch 1.13 from Debian (libtorch-dev): the learned crop classifier's inference.
find_package(Torch 1.13 REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io features filters search kdtree sample_consensus segmentation)
# The Python module is built for Debian's python3 (its numpy, pytest and rosbag), not for
# another python3 earlier on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)
# core reads and writes PCD/PLY through PCL's io library; linking PCL by file keeps its CMake
# config (VTK, MPI) out of what consumers of pipescan must find.
include(cmake/PipescanSystemLibraries.cmake)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(recognition)
add_subdirectory(experiment)
add_subdirectory(ros)
add_subdirectory(tools)
add_subdirectory(tools/python)

if(PIPESCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PIPESCAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

include(PipescanInstall)
