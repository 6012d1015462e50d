# Report generation on the committed fixture runs (fixtures/run_a, run_b; made by make_fixtures.py).
if(TARGET il_report)
  add_executable(report_tests test_report.cpp)
  target_link_libraries(report_tests PRIVATE il_report il_core il_test_support GTest::gtest_main)
  target_link_libraries(report_tests PRIVATE il::warnings)
  add_dependencies(report_tests runner report point_mass reach_controller cem linear evaluator)
  target_compile_definitions(report_tests PRIVATE
    IL_REPORT_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  gtest_discover_tests(report_tests DISCOVERY_TIMEOUT 30)
endif()
