configure_file(src/Version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/Version.cpp @ONLY)
pipescan_add_library(core
  SOURCES
    src/AtomicFile.cpp
    src/Error.cpp
    src/Image.cpp
    src/Parallel.cpp
    src/Progress.cpp
    src/Random.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/Version.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb ${STB_LIBRARY})
target_include_directories(pipescan_core SYSTEM PRIVATE ${STB_INCLUDE_DIR})
