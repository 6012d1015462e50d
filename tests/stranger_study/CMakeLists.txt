# The stranger's study (project/, built against the installed framework) as a ctest. It runs the
# framework's bc and mlp, so it needs the torch plugins; ~40 s on the shared 2-core machine.
if(TARGET il_nn)
  add_test(NAME stranger_study
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work -P ${CMAKE_CURRENT_SOURCE_DIR}/stranger_study.cmake)
  set_tests_properties(stranger_study PROPERTIES TIMEOUT 600)
endif()
