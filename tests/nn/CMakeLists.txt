# One executable for everything torch: each torch-linked binary costs ~0.8 s to start.
if(TARGET il_nn)
  add_executable(nn_tests test_nn.cpp test_bit_exact_kernels.cpp)
  target_link_libraries(nn_tests PRIVATE il_nn il_test_support GTest::gtest_main)
  target_link_libraries(nn_tests PRIVATE il::warnings)
  add_dependencies(nn_tests runner point_mass evaluator mlp mlp_actor_critic cnn cnn_actor_critic ppo)
    gtest_discover_tests(nn_tests DISCOVERY_TIMEOUT 60)
endif()
