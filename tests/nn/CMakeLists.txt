# One executable for everything torch: each torch-linked binary costs ~0.8 s to start.
if(TARGET il_nn)
  add_executable(nn_tests test_nn.cpp)
  target_link_libraries(nn_tests PRIVATE il_nn GTest::gtest_main)
  target_compile_options(nn_tests PRIVATE ${IL_WARNINGS})
  add_dependencies(nn_tests runner point_mass evaluator mlp_actor_critic cnn cnn_actor_critic ppo)
  target_compile_definitions(nn_tests PRIVATE IL_TEST_PLUGIN_DIR="${IL_PLUGIN_BUILD_DIR}" IL_TEST_RUNNER="$<TARGET_FILE:runner>")
  gtest_discover_tests(nn_tests DISCOVERY_TIMEOUT 60)
endif()
