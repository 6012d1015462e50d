# CarRacing tests compare with the Gymnasium recordings in tests/data/car_racing_v3 (its README),
# found through il_test_support's data_dir().

file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_*.cpp)
if(_sim_tests AND TARGET car_racing_sim)
  add_executable(car_racing_sim_tests ${_sim_tests})
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(car_racing_sim_tests PRIVATE car_racing_sim il_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
  target_link_libraries(car_racing_sim_tests PRIVATE il::warnings)
  gtest_discover_tests(car_racing_sim_tests DISCOVERY_TIMEOUT 60)
endif()

file(GLOB _render_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_render_*.cpp)
if(_render_tests AND TARGET car_racing_render)
  add_executable(car_racing_render_tests ${_render_tests})
  find_package(box2d REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  find_package(nlohmann_json REQUIRED)
  # ref_scene.h (shared with the render benchmark) finds the recordings through IL_TEST_DATA_DIR.
  target_compile_definitions(car_racing_render_tests PRIVATE IL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  target_link_libraries(car_racing_render_tests PRIVATE car_racing_render il_test_support GTest::gtest_main
                        box2d::box2d opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
  target_include_directories(car_racing_render_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(car_racing_render_tests PRIVATE il::warnings)
  gtest_discover_tests(car_racing_render_tests DISCOVERY_TIMEOUT 60)
endif()

# The env plugin through the framework (loaded from the build's plugin folder), VecEnv, runner trace.
file(GLOB _env_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_env_*.cpp)
if(_env_tests AND TARGET car_racing)
  add_executable(car_racing_env_tests ${_env_tests})
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  target_link_libraries(car_racing_env_tests PRIVATE il_host il_test_support car_racing_sim car_racing_render GTest::gtest_main
                        opencv_core opencv_imgcodecs)
  target_include_directories(car_racing_env_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(car_racing_env_tests PRIVATE il::warnings)
  add_dependencies(car_racing_env_tests car_racing point_mass runner)
  gtest_discover_tests(car_racing_env_tests DISCOVERY_TIMEOUT 60)
endif()
