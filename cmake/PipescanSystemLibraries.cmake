# System libraries pipescan links by file rather than through their CMake configs (PCL's pulls
# VTK and MPI, which no consumer of pipescan should need). Each becomes an imported target
# pipescan::sys_<name>: the installed package names the target and finds the library again on
# the consumer's machine, instead of recording this machine's absolute paths. Included by the
# build and by the installed pipescanConfig.cmake alike.
foreach(_pipescan_lib pcl_common pcl_io pcl_features pcl_filters pcl_search pcl_kdtree
        pcl_sample_consensus pcl_segmentation lz4 stb)
  if(NOT TARGET pipescan::sys_${_pipescan_lib})
    find_library(PIPESCAN_SYS_${_pipescan_lib} ${_pipescan_lib} REQUIRED)
    add_library(pipescan::sys_${_pipescan_lib} UNKNOWN IMPORTED)
    set_target_properties(pipescan::sys_${_pipescan_lib} PROPERTIES
      IMPORTED_LOCATION "${PIPESCAN_SYS_${_pipescan_lib}}")
  endif()
endforeach()
