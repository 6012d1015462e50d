# car_racing_pilot: the control law drives full laps on the bare simulation, and the plugin acts on
# a batch exactly like the shared control law.
if(TARGET car_racing_sim AND TARGET car_racing_pilot)
  add_executable(car_racing_pilot_tests test_pilot.cpp)
  target_include_directories(car_racing_pilot_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/car_racing_pilot)
  target_link_libraries(car_racing_pilot_tests PRIVATE car_racing_sim il_host il_test_support GTest::gtest_main)
  target_link_libraries(car_racing_pilot_tests PRIVATE il::warnings)
  add_dependencies(car_racing_pilot_tests car_racing_pilot)
  gtest_discover_tests(car_racing_pilot_tests DISCOVERY_TIMEOUT 60)
endif()
