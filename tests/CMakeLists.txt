find_package(GTest REQUIRED)
include(GoogleTest)

# LD_PRELOAD shim of the kill-at-any-instant tests (HardeningTest.cpp).
add_library(pipescan_kill_shim MODULE support/KillAtRename.c)
target_link_libraries(pipescan_kill_shim PRIVATE ${CMAKE_DL_LIBS})

add_executable(pipescan_tests
  cli/CliTest.cpp
  cli/ClosedLoopCommandTest.cpp
  cli/MissionImportTest.cpp
  cli/ClassifierCommandTest.cpp
  cli/HardeningTest.cpp
  cli/RecognizeCommandTest.cpp
  core/AtomicFileTest.cpp
  core/ImageTest.cpp
  core/LabelledCloudTest.cpp
  core/NavigationLogTest.cpp
  core/PoseJsonTest.cpp
  core/ParallelTest.cpp
  core/PeakMemoryTest.cpp
  core/RandomTest.cpp
  core/RpyTest.cpp
  experiment/BenchmarkTest.cpp
  models/BuiltinTest.cpp
  models/ModelFileTest.cpp
  models/PrimitivesTest.cpp
  recognition/ChiSquareTest.cpp
  recognition/CropNetworkTest.cpp
  recognition/EstimationTest.cpp
  recognition/IjcbbTest.cpp
  recognition/ObjectSlamTest.cpp
  recognition/PipesTest.cpp
  recognition/PlanesTest.cpp
  recognition/PoseTest.cpp
  recognition/RecognitionTest.cpp
  recognition/ScanPipelineTest.cpp
  recognition/ScoringTest.cpp
  recognition/SegmentationTest.cpp
  recognition/SerialKdTreeTest.cpp
  recognition/SweepTest.cpp
  recognition/TwinTest.cpp
  recognition/VoxelGridTest.cpp
  sim/MissionTest.cpp
  sim/ScanKernelsBaseline.cpp
  sim/ScanKernelsTest.cpp
  sim/ScannerTest.cpp
  sim/SceneTest.cpp
  sim/SensorEffectsTest.cpp
  sim/WaterEffectsTest.cpp
  TestUtil.cpp)
target_link_libraries(pipescan_tests PRIVATE pipescan::experiment GTest::gtest_main
  assimp::assimp pipescan::sys_pcl_features pipescan::sys_pcl_search pipescan::sys_pcl_kdtree
  pipescan::sys_pcl_common)
# SerialKdTreeTest compares the recognition library's KD-tree with PCL's own.
target_include_directories(pipescan_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(pipescan_tests PRIVATE
  PIPESCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PIPESCAN_EXE="$<TARGET_FILE:pipescan>"
  PIPESCAN_KILL_SHIM="$<TARGET_FILE:pipescan_kill_shim>")
add_dependencies(pipescan_tests pipescan pipescan_kill_shim)
pipescan_target_options(pipescan_tests)
gtest_discover_tests(pipescan_tests DISCOVERY_TIMEOUT 60)

# Every option of every subcommand given hostile values (empty, nan, inf, -1, 1e300, a name too
# long for a file, a folder, /dev/null): refused in one line naming it, or accepted.
add_test(NAME CLI.EveryOptionRefusesOrAcceptsHostileValues
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/option_values.py
    $<TARGET_FILE:pipescan> ${PROJECT_SOURCE_DIR})
set_tests_properties(CLI.EveryOptionRefusesOrAcceptsHostileValues PROPERTIES TIMEOUT 900)

# Architecture: recognition never uses sim (it runs on real scans); neither uses experiment.
add_test(NAME Architecture.OneWayDependencies
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/Architecture.cmake)

# Every document a file names is in the repository, and nothing points at a tracker or at
# notes a clone does not have (tests/docs/check_docs.py); the checker first on planted problems.
add_test(NAME Docs.CheckerFindsPlantedProblems
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py --self-test)
add_test(NAME Docs.EveryCitedDocumentIsInTheRepository
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py ${PROJECT_SOURCE_DIR})

# The golden closed loop: a small improved-set-up run whose metrics.json equals the committed
# bytes (the same figures on any x86-64 machine), its end-to-end counts recounted apart.
add_test(NAME Golden.ClosedLoopMetricsAreTheCommittedBytes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/run_golden.sh $<TARGET_FILE:pipescan>)
set_tests_properties(Golden.ClosedLoopMetricsAreTheCommittedBytes PROPERTIES TIMEOUT 600
  COST 5000)

# The benchmark on a small run (2 structures, 10 scans), its resumption, its refusals and a
# failed cell (tests/benchmark/run_small.sh).
add_test(NAME Benchmark.SmallRunResumesRefusesAndReportsFailures
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/run_small.sh $<TARGET_FILE:pipescan>)
# The two longest tests start first (COST), beside the many short ones.
set_tests_properties(Benchmark.SmallRunResumesRefusesAndReportsFailures PROPERTIES TIMEOUT 900
  COST 10000)

# Installs into a temporary prefix and builds a consumer project that links pipescan::sim.
add_test(NAME Install.ConsumerFindsPackage
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/InstallConsumer.cmake)
set_tests_properties(Install.ConsumerFindsPackage PROPERTIES TIMEOUT 600)

# The Python module against the command (pytest, Debian's python3-pytest); not under the
# sanitizers, whose runtime a Python interpreter does not load.
if(NOT PIPESCAN_SANITIZE)
  add_test(NAME Python.Pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tools/python/tests)
  set_tests_properties(Python.Pytest PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PIPESCAN_EXE=$<TARGET_FILE:pipescan>")
  # The learned classifier's dataset and a quick training (learning/, python3-torch).
  add_test(NAME Learning.QuickTraining
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/learning/tests)
  set_tests_properties(Learning.QuickTraining PROPERTIES TIMEOUT 900
    ENVIRONMENT "PIPESCAN_EXE=$<TARGET_FILE:pipescan>")
endif()
