# A program outside the project that links the installed library: the test of
# the CMake package (tests/CMakeLists.txt builds it against a temporary prefix).
cmake_minimum_required(VERSION 3.22)
project(cgdem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(cgdem REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE cgdem::cgdem)
