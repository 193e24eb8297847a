# A C++ program linking the core library. Outside this tree, after `cmake --install`, use
#   find_package(spinflight REQUIRED)  and  target_link_libraries(app PRIVATE spinflight::core)
add_executable(landing_point landing_point.cpp)
target_link_libraries(landing_point PRIVATE spinflight::core)
if(SPINFLIGHT_BUILD_TESTS)
  add_test(NAME example.landing_point COMMAND landing_point)
  # The installed package works for a project outside this tree (find_package(spinflight)).
  add_test(NAME example.find_package
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package "-DPREFIX_PATH=${CMAKE_PREFIX_PATH}"
            -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_find_package.cmake)
endif()
