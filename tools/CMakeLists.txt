add_executable(pipescan main.cpp Cli.cpp BenchCommand.cpp ConfusionCommand.cpp MissionCommand.cpp RecognizeCommand.cpp ClosedLoopCommand.cpp ViewsCommand.cpp ModelsCommand.cpp ScanCommand.cpp SceneCommand.cpp)
target_link_libraries(pipescan PRIVATE pipescan::sim pipescan::recognition CLI11::CLI11)
pipescan_target_options(pipescan)
install(TARGETS pipescan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
