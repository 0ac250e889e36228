# The libraries' one-way dependencies, read from their sources:
# - recognition runs on real scans, so nothing under recognition/ includes or names sim;
# - the closed-loop experiment sits above both, so neither sim nor recognition uses experiment.
function(check_not_used folder pattern what)
  file(GLOB_RECURSE files ${SOURCE_DIR}/${folder}/*)
  foreach(f IN LISTS files)
    file(STRINGS ${f} lines REGEX "${pattern}")
    if(lines)
      message(FATAL_ERROR "${f} uses ${what}: ${lines}")
    endif()
  endforeach()
  list(LENGTH files n)
  message(STATUS "${n} files under ${folder}/ checked: none uses ${what}")
endfunction()

check_not_used(recognition "pipescan/sim/|pipescan::sim|pipescan_sim" sim)
foreach(library core models sim recognition)
  check_not_used(${library} "pipescan/experiment/|pipescan::experiment|pipescan_experiment" experiment)
endforeach()
# ... and the experiment does use both (else it is not the layer above them).
file(STRINGS ${SOURCE_DIR}/experiment/CMakeLists.txt deps REGEX "pipescan::sim pipescan::recognition")
if(NOT deps)
  message(FATAL_ERROR "experiment/CMakeLists.txt no longer links pipescan::sim and pipescan::recognition")
endif()
