# Report generation on the committed fixture runs (fixtures/run_a, run_b; made by make_fixtures.py).
if(TARGET il_report)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)  # to decode the report's video
  add_executable(report_tests test_report.cpp test_video.cpp)
  target_link_libraries(report_tests PRIVATE il_report il_host il_test_support GTest::gtest_main)
  target_include_directories(report_tests PRIVATE ${OpenCV_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/framework/report)
  target_link_libraries(report_tests PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
  target_link_libraries(report_tests PRIVATE il::warnings)
  add_dependencies(report_tests runner report imitation_report point_mass reach_controller cem linear evaluator)
  # A report plugin for the contribution-interface tests, in its own folder (not installed, not
  # listed by the build's runner).
  set(SECTION_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/section_plugins)
  add_library(test_section MODULE section_plugins/test_section.cpp)
  set_target_properties(test_section PROPERTIES PREFIX "lib" OUTPUT_NAME "il_test_section"
    LIBRARY_OUTPUT_DIRECTORY ${SECTION_PLUGIN_DIR} CXX_VISIBILITY_PRESET hidden)
  target_compile_definitions(test_section PRIVATE IL_PLUGIN_NAME="test_section")
  target_link_libraries(test_section PRIVATE il_report il::warnings)
  add_dependencies(report_tests test_section)
  # Hides FFmpeg's H.264 encoder from a runner started with LD_PRELOAD (the fallback test).
  add_library(il_test_hide_h264 MODULE hide_h264.cpp)
  target_link_libraries(il_test_hide_h264 PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(report_tests il_test_hide_h264)
  foreach(p car_racing car_racing_pilot)  # the video's env and policy (its tests skip without them)
    if(TARGET ${p})
      add_dependencies(report_tests ${p})
    endif()
  endforeach()
  target_compile_definitions(report_tests PRIVATE
    IL_REPORT_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures" IL_TEST_HIDE_H264="$<TARGET_FILE:il_test_hide_h264>"
    IL_TEST_SECTION_PLUGIN_DIR="${SECTION_PLUGIN_DIR}")
  gtest_discover_tests(report_tests DISCOVERY_TIMEOUT 30)
endif()
