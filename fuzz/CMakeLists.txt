# Fuzz targets of the parsers (FuzzTarget.hpp says what each must hold to). With
# PIPESCAN_FUZZ=ON (the `fuzz` preset: clang, libFuzzer, ASan + UBSan) each is a libFuzzer
# binary that scripts/fuzz.sh runs; otherwise each is linked with FuzzReplay.cpp and ctest
# replays its corpus (fuzz/corpus/<target>: seeds from the repository and every regression).
set(_pipescan_fuzz_targets scene profile trajectory pcd mesh database observations
    observation_model metrics scan_pipeline)
set(_deps_scene pipescan::sim)
set(_deps_profile pipescan::sim)
set(_deps_trajectory pipescan::sim)
set(_deps_pcd pipescan::core)
set(_deps_mesh pipescan::models)
set(_deps_database pipescan::recognition)
set(_deps_observations pipescan::experiment)
set(_deps_observation_model pipescan::recognition)
set(_deps_metrics pipescan::experiment)
set(_deps_scan_pipeline pipescan::recognition)
foreach(t IN LISTS _pipescan_fuzz_targets)
  # scan_pipeline -> FuzzScanPipeline.cpp
  set(src Fuzz)
  string(REPLACE "_" ";" words ${t})
  foreach(w IN LISTS words)
    string(SUBSTRING ${w} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${w} 1 -1 rest)
    string(APPEND src ${first}${rest})
  endforeach()
  string(APPEND src .cpp)
  if(PIPESCAN_FUZZ)
    add_executable(fuzz_${t} ${src})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} ${src} FuzzReplay.cpp)
    if(PIPESCAN_BUILD_TESTS)
      add_test(NAME Fuzz.Corpus_${t}
        COMMAND fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
      set_tests_properties(Fuzz.Corpus_${t} PROPERTIES
        ENVIRONMENT "PIPESCAN_DATA_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 120)
    endif()
  endif()
  target_link_libraries(fuzz_${t} PRIVATE ${_deps_${t}})
  pipescan_target_options(fuzz_${t})
endforeach()
