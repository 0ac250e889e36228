# `import pipescan`: the pybind11 module (_pipescan) and its Python package, laid out in
# build/<preset>/python/pipescan/ so that PYTHONPATH=build/<preset>/python imports it, and
# installed into <prefix>/lib/python3/dist-packages/pipescan (Debian's layout). Built for
# Debian's python3 (the top-level CMakeLists.txt finds it), whose numpy and pytest the project
# installs.
set(PIPESCAN_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/pipescan)
pybind11_add_module(pipescan_python MODULE NO_EXTRAS PipescanModule.cpp)
set_target_properties(pipescan_python PROPERTIES OUTPUT_NAME _pipescan
  LIBRARY_OUTPUT_DIRECTORY ${PIPESCAN_PYTHON_DIR})
target_link_libraries(pipescan_python PRIVATE pipescan::experiment)
target_link_options(pipescan_python PRIVATE -Wl,--exclude-libs,ALL)
pipescan_target_options(pipescan_python)
configure_file(pipescan/__init__.py ${PIPESCAN_PYTHON_DIR}/__init__.py COPYONLY)
set(PIPESCAN_PYTHON_INSTALL_DIR lib/python3/dist-packages/pipescan CACHE STRING
  "Where `cmake --install` puts the Python package, relative to the prefix")
install(TARGETS pipescan_python LIBRARY DESTINATION ${PIPESCAN_PYTHON_INSTALL_DIR})
install(FILES pipescan/__init__.py DESTINATION ${PIPESCAN_PYTHON_INSTALL_DIR})
