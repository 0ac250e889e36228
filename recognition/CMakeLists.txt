# recognition runs on real scans: it never links the simulator (tests/Architecture.cmake).
# PCL's libraries are linked by file (cmake/PipescanSystemLibraries.cmake), as core does;
# EsfDescriptor.cpp compiles PCL templates itself, and their FLANN search tree needs lz4.
pipescan_add_library(recognition
  SOURCES
    src/database/EsfDescriptor.cpp  # first: the longest to compile (PCL templates built here)
    src/database/ChiSquare.cpp
    src/database/Classifier.cpp
    src/confusion/Confusion.cpp
    src/confusion/ConfusionOutput.cpp
    src/database/Descriptors.cpp
    src/database/Preprocess.cpp
    src/database/ViewDatabase.cpp
    src/estimation/ClassEstimation.cpp
    src/estimation/ObjectEstimation.cpp
    src/estimation/ObservationModel.cpp
    src/network/CropNetwork.cpp
    src/network/CropNetworkInput.cpp
    src/pose/ModelCloud.cpp
    src/pose/ObjectPose.cpp
    src/pose/TrackPose.cpp
    src/scan/CropClassifier.cpp
    src/scan/PipeEnds.cpp
    src/scan/PipeFittingCuts.cpp
    src/scan/PipeGaps.cpp
    src/scan/PipeGeometry.cpp
    src/scan/Pipes.cpp
    src/scan/Planes.cpp
    src/scan/RecognizeJob.cpp
    src/scan/ScanPipeline.cpp
    src/scan/Segmentation.cpp
    src/scan/ViewCrop.cpp
    src/SerialKdTree.cpp
    src/VoxelGrid.cpp
    src/scoring/ClosedLoopScore.cpp
    src/scoring/ScanEvaluation.cpp
    src/scoring/TrajectoryScore.cpp
    src/scoring/TwinScore.cpp
    src/slam/OdometryNoise.cpp
    src/slam/PoseGraph.cpp
    src/slam/ObjectSlam.cpp
    src/tracking/Ijcbb.cpp
    src/tracking/ObjectTracking.cpp
    src/twin/StructureTwin.cpp
  PUBLIC_DEPS pipescan::core Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json pipescan::sys_pcl_features
    pipescan::sys_pcl_filters pipescan::sys_pcl_search pipescan::sys_pcl_kdtree
    pipescan::sys_pcl_sample_consensus pipescan::sys_pcl_segmentation pipescan::sys_pcl_common
    pipescan::sys_lz4 Ceres::ceres ${CMAKE_DL_LIBS})
target_include_directories(pipescan_recognition SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# libpipescan-network.so: the one piece that links PyTorch, loaded by CropNetwork the first
# time a network is asked for (src/network/TorchModule.hpp says why).
add_library(pipescan_network MODULE src/network/TorchModule.cpp)
target_link_libraries(pipescan_network PRIVATE torch)
set_target_properties(pipescan_network PROPERTIES OUTPUT_NAME pipescan-network
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Every symbol resolved at link time, except under the sanitizers, whose runtime the
# executable that loads the module carries.
if(NOT PIPESCAN_SANITIZE AND NOT PIPESCAN_FUZZ)
  target_link_options(pipescan_network PRIVATE -Wl,-z,defs)
endif()
pipescan_target_options(pipescan_network)
install(TARGETS pipescan_network LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/pipescan)
target_compile_definitions(pipescan_recognition PRIVATE
  PIPESCAN_NETWORK_MODULE_BUILD="$<TARGET_FILE:pipescan_network>"
  PIPESCAN_NETWORK_MODULE_INSTALL="${CMAKE_INSTALL_FULL_LIBDIR}/pipescan/libpipescan-network.so")
add_dependencies(pipescan_recognition pipescan_network)
