# A project outside pipescan that uses the installed package, as a lab's own tool would.
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)
find_package(pipescan 0.1 REQUIRED COMPONENTS sim recognition)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pipescan::sim pipescan::recognition)
