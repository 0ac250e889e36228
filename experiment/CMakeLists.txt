# The closed-loop experiment above both libraries: it simulates with sim and recognises with
# recognition; neither of them uses it (tests/Architecture.cmake).
pipescan_add_library(experiment
  SOURCES
    src/Calibration.cpp
    src/ClosedLoop.cpp
    src/ClosedLoopExperiment.cpp
    src/ClosedLoopFigures.cpp
    src/ClosedLoopReport.cpp
    src/ClosedLoopUnscored.cpp
    src/CommandClassifier.cpp
    src/dataset/CropDataset.cpp
    src/dataset/DataCard.cpp
    src/dataset/DatasetConditions.cpp
    src/ScanInputs.cpp
    src/SweepMerge.cpp
    src/SweepReport.cpp
    src/TrueStructure.cpp
    src/benchmark/BenchmarkReport.cpp
    src/benchmark/BenchmarkRun.cpp
    src/benchmark/BenchmarkSplit.cpp
  PUBLIC_DEPS pipescan::sim pipescan::recognition pipescan::core Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
