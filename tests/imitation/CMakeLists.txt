# One torch test executable for the imitation plugins (each torch binary costs ~0.8 s to start).
if(TARGET il_imitation)
  add_executable(imitation_tests test_imitation.cpp test_determinism.cpp)
  target_link_libraries(imitation_tests PRIVATE il_imitation il_test_support GTest::gtest_main)
  target_link_libraries(imitation_tests PRIVATE il::warnings)
  add_dependencies(imitation_tests runner point_mass reach_controller car_racing car_racing_pilot collect evaluator
                   cnn mlp bc dagger shift)
  gtest_discover_tests(imitation_tests TEST_FILTER "-*MiniStudy*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  # The end-to-end mini study (configs/dagger_mini.yaml) takes 174 s on the shared 2-core
  # machine under load (> 90 s), so it is labelled `long`: ctest -L long runs it.
  gtest_discover_tests(imitation_tests TEST_FILTER "*MiniStudy*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS long)
endif()
