# One executable per test file; each is a ctest test.
set(_tests test_aerodynamics test_dynamics test_events test_batch test_parameters test_fast_pow test_court
  test_bounce test_cancel test_lanes)
foreach(_t IN LISTS _tests)
  add_executable(${_t} ${_t}.cpp)
  target_link_libraries(${_t} PRIVATE spinflight::core)
  target_compile_options(${_t} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>
    $<$<AND:$<BOOL:${SPINFLIGHT_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang>>:-Werror>)
  add_test(NAME cpp.${_t} COMMAND ${_t})
endforeach()
