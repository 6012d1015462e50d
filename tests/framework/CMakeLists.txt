# Framework tests: specs, validation errors, overrides, plugin loading, env action checks, metrics,
# atomic files, runs, stats, the thread pool, the vector env, datasets.
# Broken plugins for the loader tests are built into their own folder, outside the search path.
set(BAD_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
foreach(bad bad_abi no_entry wrong_name)
  add_library(${bad} MODULE bad_plugins/${bad}.cpp)
  set_target_properties(${bad} PROPERTIES PREFIX "lib" OUTPUT_NAME "il_${bad}" LIBRARY_OUTPUT_DIRECTORY ${BAD_PLUGIN_DIR})
  target_link_libraries(${bad} PRIVATE il::sdk)
endforeach()

# Plugins that set the traps a plugin author can fall into (test_spec_check.cpp), in their own
# folder (not installed, not listed by the build's runner).
set(TRAP_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/trap_plugins)
add_library(trap_env MODULE trap_plugins/trap_env.cpp)
set_target_properties(trap_env PROPERTIES PREFIX "lib" OUTPUT_NAME "il_trap_env" LIBRARY_OUTPUT_DIRECTORY ${TRAP_PLUGIN_DIR}
  CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(trap_env PRIVATE IL_PLUGIN_NAME="trap_env")
target_link_libraries(trap_env PRIVATE il::sdk il::warnings)

add_executable(framework_tests test_hostile.cpp test_hostile_files.cpp test_spec.cpp test_spec_include.cpp test_registry.cpp test_env.cpp test_metrics.cpp test_files.cpp test_run.cpp
               test_stats.cpp test_threadpool.cpp test_vec_env.cpp test_dataset.cpp test_dataset_guard.cpp test_log_sinks.cpp test_spec_check.cpp)
target_sources(framework_tests PRIVATE test_dataset_minari.cpp)
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(framework_tests PRIVATE il_host il_test_support hdf5::hdf5 GTest::gtest_main)
target_link_libraries(framework_tests PRIVATE il::warnings)
add_dependencies(framework_tests runner bad_abi no_entry wrong_name point_mass reach_controller linear cem evaluator trap_env collect)
target_compile_definitions(framework_tests PRIVATE IL_TEST_BAD_PLUGIN_DIR="${BAD_PLUGIN_DIR}"
  IL_TEST_TRAP_PLUGIN_DIR="${TRAP_PLUGIN_DIR}")
# The log sinks' encoders, SHA-256 (il_sdk) and run.json (il_host) are internals, tested directly.
target_include_directories(framework_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/sdk/src ${PROJECT_SOURCE_DIR}/framework/host/src)
gtest_discover_tests(framework_tests DISCOVERY_TIMEOUT 60)

# Out-of-tree plugin: install the framework into a temporary prefix, build the example plugin
# against it with find_package(ILFramework), and load it with the installed runner.
add_test(NAME out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree "-DEXPECT_TORCH_PLUGINS=$<IF:$<TARGET_EXISTS:il_nn>,ppo;mlp;cnn;bc;dagger,>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree.cmake)
set_tests_properties(out_of_tree_plugin PROPERTIES TIMEOUT 300)

# The build refuses a plugin-facing header change that ships under the old ABI version.
add_test(NAME AbiCheck.HeaderChangeWithoutANewAbiVersionFailsTheConfigure
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/abi_check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/abi_check.cmake)

# The SDK includes nothing above it; plugins include and link no host library.
add_test(NAME Layers.PluginsAndTheSdkUseOnlyTheirLayers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layers_check.cmake)
