# The command is two pieces (Commands.hpp says why): the executable, with the subcommands that
# need no PCL, and libpipescan-commands.so, with those that do, loaded when one of them runs.
# --as-needed keeps the PCL libraries that core and sim name (for their PCD code, which the
# executable never calls) out of the executable's list of libraries to load.
add_library(pipescan_commands MODULE CommandsModule.cpp Cli.cpp BenchCommand.cpp
  ConfusionCommand.cpp MissionCommand.cpp RecognizeCommand.cpp ClosedLoopCommand.cpp
  DatasetCommand.cpp DescriptorOptions.cpp ExportCommand.cpp ImportCommand.cpp MergeCommand.cpp ViewsCommand.cpp ScanCommand.cpp BenchmarkCommand.cpp)
target_link_libraries(pipescan_commands PRIVATE pipescan::experiment pipescan::ros
  CLI11::CLI11)
# Only the entry point is exported; the static libraries' copies inside stay its own.
set_target_properties(pipescan_commands PROPERTIES OUTPUT_NAME pipescan-commands
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(pipescan_commands PRIVATE -Wl,--exclude-libs,ALL -Wl,-z,defs)
pipescan_target_options(pipescan_commands)

add_executable(pipescan main.cpp Cli.cpp CommandsLoader.cpp ModelsCommand.cpp SceneCommand.cpp)
target_link_libraries(pipescan PRIVATE pipescan::sim CLI11::CLI11 ${CMAKE_DL_LIBS})
target_link_options(pipescan PRIVATE -Wl,--as-needed)
target_compile_definitions(pipescan PRIVATE PIPESCAN_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
add_dependencies(pipescan pipescan_commands)
pipescan_target_options(pipescan)
install(TARGETS pipescan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS pipescan_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/pipescan)
