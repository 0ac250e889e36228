include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/pipescanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pipescanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pipescan)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pipescanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pipescanConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pipescanConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/PipescanSystemLibraries.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pipescan)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/models
  FILES_MATCHING PATTERN "*.glb" PATTERN "catalog.json" PATTERN "src" EXCLUDE PATTERN "include" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/scenes
  FILES_MATCHING PATTERN "*.yaml")
# The shipped scanner profiles (--profile paper-scanner|realistic), at the source tree's path.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/sim/profiles/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/sim/profiles FILES_MATCHING PATTERN "*.yaml")
# The frozen benchmark (splits, tracks, structures, missions, waters) and the workflow that
# runs it, at the source tree's paths (the split files name ../scenes and ../sim/profiles).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/benchmark/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/benchmark
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/workflow/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/workflow
  FILES_MATCHING PATTERN "*.smk" PATTERN "Snakefile" PATTERN "*.yaml")
# The learned crop classifier's shipped weights and the script that trains them.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/learning/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pipescan/learning
  FILES_MATCHING PATTERN "*.pt" PATTERN "*.json" PATTERN "*.py" PATTERN "tests" EXCLUDE)
