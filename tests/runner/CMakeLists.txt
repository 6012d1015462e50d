# The runner's command line: the command table, the shared --plugin-path, `runner bench --actions`.
add_executable(runner_tests test_runner_cli.cpp)
target_link_libraries(runner_tests PRIVATE il_host il_test_support GTest::gtest_main)
target_link_libraries(runner_tests PRIVATE il::warnings)
add_dependencies(runner_tests runner point_mass cem evaluator)
gtest_discover_tests(runner_tests DISCOVERY_TIMEOUT 60)
