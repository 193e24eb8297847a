# A C++ program linking the core library. Outside this tree, after `cmake --install`, use
#   find_package(spinflight REQUIRED)  and  target_link_libraries(app PRIVATE spinflight::core)
add_executable(landing_point landing_point.cpp)
target_link_libraries(landing_point PRIVATE spinflight::core)
if(SPINFLIGHT_BUILD_TESTS)
  add_test(NAME example.landing_point COMMAND landing_point)
endif()
