# Warning and sanitizer settings shared by every pipescan target, applied per target
# (never globally) so that consumers of the installed package inherit none of them.
function(pipescan_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${PIPESCAN_WERROR}>:-Werror>)
  # sqrt and friends inline as single instructions when they need not set errno (nothing here
  # reads it); the results are the same bits.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  # The libraries are static: no call is interposed, so calls within a unit may inline (with
  # -fPIC alone the compiler may not inline an exported function into its neighbours).
  target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  if(PIPESCAN_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${PIPESCAN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    # Under AddressSanitizer Eigen switches to its own aligned allocator, while the system's
    # PCL (not sanitized) uses malloc: PointClouds allocated on one side and freed on the other
    # then mismatch. glibc's malloc (and ASan's) is 16-byte aligned, so keep Eigen on malloc.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
    # Public: whoever links a sanitized static library needs the sanitizer runtime too.
    target_link_options(${target} PUBLIC -fsanitize=${PIPESCAN_SANITIZE})
  endif()
endfunction()

# A library of the project: sources in <dir>/src, public headers in <dir>/include,
# exported as pipescan::<name> in the export set pipescan_<name>.
function(pipescan_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(pipescan_${name} STATIC ${ARG_SOURCES})
  add_library(pipescan::${name} ALIAS pipescan_${name})
  set_target_properties(pipescan_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(pipescan_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(pipescan_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  pipescan_target_options(pipescan_${name})
  install(TARGETS pipescan_${name} EXPORT pipescan_${name}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT pipescan_${name} NAMESPACE pipescan:: FILE pipescan_${name}Targets.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pipescan)
endfunction()
