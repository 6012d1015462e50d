# CarRacing tests read the Gymnasium recordings in ../shared/reference/car_racing_v3.
get_filename_component(IL_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
set(IL_SHARED_DIR ${IL_SHARED_DIR} CACHE PATH "The read-only shared/ folder (spec and reference data)")

file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_*.cpp)
if(_sim_tests AND TARGET car_racing_sim)
  add_executable(car_racing_sim_tests ${_sim_tests})
  target_link_libraries(car_racing_sim_tests PRIVATE car_racing_sim GTest::gtest_main)
  target_compile_definitions(car_racing_sim_tests PRIVATE IL_SHARED_DIR="${IL_SHARED_DIR}")
  gtest_discover_tests(car_racing_sim_tests DISCOVERY_TIMEOUT 60)
endif()

file(GLOB _render_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_render_*.cpp)
if(_render_tests AND TARGET car_racing_render)
  add_executable(car_racing_render_tests ${_render_tests})
  target_link_libraries(car_racing_render_tests PRIVATE car_racing_render GTest::gtest_main)
  target_compile_definitions(car_racing_render_tests PRIVATE IL_SHARED_DIR="${IL_SHARED_DIR}")
  gtest_discover_tests(car_racing_render_tests DISCOVERY_TIMEOUT 60)
endif()
