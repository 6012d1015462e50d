# Sweep tests: trial expansion, manifest and resume, failure isolation, the Slurm script, real local
# sweeps of the example experiment and (when Slurm can be started on localhost) a real Slurm sweep.
add_executable(sweep_tests test_sweep.cpp)
target_link_libraries(sweep_tests PRIVATE il_sweep il_test_support GTest::gtest_main)
target_link_libraries(sweep_tests PRIVATE il::warnings)
add_dependencies(sweep_tests runner point_mass reach_controller linear cem evaluator)
target_compile_definitions(sweep_tests PRIVATE IL_TEST_SLURM_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/slurm_localhost.sh")
gtest_discover_tests(sweep_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
