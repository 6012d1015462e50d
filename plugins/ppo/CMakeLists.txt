if(TARGET il_nn)
  il_add_plugin(ppo SOURCES ppo.cpp LIBRARIES il_nn)
  # Prints PPO timesteps/s (pixel and state configurations) and BC-network training samples/s.
  add_executable(ppo_bench ppo_bench.cpp)
  set_target_properties(ppo_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(ppo_bench PRIVATE il_nn il_host)
  target_link_libraries(ppo_bench PRIVATE il::warnings)
endif()
