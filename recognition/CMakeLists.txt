# recognition runs on real scans: it never links the simulator (tests/Architecture.cmake).
# PCL's libraries are linked by file (as core does) so consumers need not find PCL's config.
foreach(component features filters search kdtree sample_consensus segmentation)
  find_library(PCL_${component}_SO pcl_${component} REQUIRED)
endforeach()
# EsfDescriptor.cpp compiles PCL templates itself; their FLANN search tree needs lz4.
find_library(LZ4_SO lz4 REQUIRED)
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
    src/scan/Pipes.cpp
    src/scan/Planes.cpp
    src/scan/RecognizeJob.cpp
    src/scan/ScanPipeline.cpp
    src/scan/Segmentation.cpp
    src/scan/ViewCrop.cpp
    src/scoring/ScanEvaluation.cpp
  PUBLIC_DEPS pipescan::core Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json ${PCL_features_SO} ${PCL_filters_SO}
    ${PCL_search_SO} ${PCL_kdtree_SO} ${PCL_sample_consensus_SO} ${PCL_segmentation_SO}
    ${PCL_COMMON_SO} ${LZ4_SO})
target_include_directories(pipescan_recognition SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
