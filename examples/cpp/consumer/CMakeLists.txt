# A project outside the spinflight tree that uses the installed library:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH="<spinflight prefix>;<Eigen prefix>"
cmake_minimum_required(VERSION 3.18)
project(spinflight_consumer CXX)
find_package(spinflight REQUIRED)
add_executable(landing_point ../landing_point.cpp)
target_link_libraries(landing_point PRIVATE spinflight::core)
