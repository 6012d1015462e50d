# One torch test executable for the imitation plugins (each torch binary costs ~0.8 s to start).
if(TARGET il_imitation)
  # LD_PRELOAD fault injection for the kill/resume tests: SIGKILL at the N-th rename or write.
  add_library(il_kill_shim MODULE kill_shim.c)
  target_link_libraries(il_kill_shim PRIVATE ${CMAKE_DL_LIBS})
  add_executable(imitation_tests test_imitation.cpp test_determinism.cpp test_kill_resume.cpp)
  target_compile_definitions(imitation_tests PRIVATE IL_TEST_KILL_SHIM="$<TARGET_FILE:il_kill_shim>")
  target_link_libraries(imitation_tests PRIVATE il_imitation il_test_support GTest::gtest_main)
  target_link_libraries(imitation_tests PRIVATE il::warnings)
  add_dependencies(imitation_tests runner point_mass reach_controller car_racing car_racing_pilot collect evaluator
                   cnn mlp bc dagger shift ppo mlp_actor_critic cem linear il_kill_shim)
  gtest_discover_tests(imitation_tests TEST_FILTER "-*MiniStudy*:KillResume.*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  # Each kill/resume test runs its study 10-30 times (111 s for point_mass on the loaded 2-core machine).
  gtest_discover_tests(imitation_tests TEST_FILTER "KillResume.*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  # The end-to-end mini study (configs/dagger_mini.yaml) takes 174 s on the shared 2-core
  # machine under load (> 90 s), so it is labelled `long`: ctest -L long runs it.
  gtest_discover_tests(imitation_tests TEST_FILTER "*MiniStudy*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS long)
endif()
