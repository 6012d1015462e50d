# The framework: il_core (no torch), il_sweep (the runner's sweeps) and the runner. Plugins link il::core only.
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

include(cmake/ILAbiCheck.cmake)
il_check_abi(${CMAKE_CURRENT_SOURCE_DIR}/include/il ${CMAKE_CURRENT_SOURCE_DIR}/abi.lock
             ${CMAKE_CURRENT_SOURCE_DIR}/report/include/il/report)

# il::warnings: the project's one warning set, linked by every in-tree target and, through the
# exported package, by out-of-tree plugins (il_add_plugin). Presets add -Werror (ci).
# -Wno-restrict: GCC 12 false positive inside libstdc++ string concatenation (GCC PR 105329).
add_library(il_warnings INTERFACE)
add_library(il::warnings ALIAS il_warnings)
set_target_properties(il_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(il_warnings INTERFACE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

add_library(il_core SHARED
  src/error.cpp src/files.cpp src/spaces.cpp src/observation.cpp src/params.cpp src/env.cpp
  src/registry.cpp src/spec.cpp src/spec_compose.cpp src/spec_check.cpp src/guarded_actions.cpp src/metrics.cpp src/progress.cpp src/stats.cpp src/threadpool.cpp
  src/checkpoint.cpp src/run.cpp src/rollout.cpp src/vec_env.cpp src/dataset.cpp src/dataset_guard.cpp src/isolate.cpp src/run_state.cpp
  src/dataset_writer.cpp src/dataset_reader.cpp src/dataset_export.cpp src/hdf5_util.cpp src/minari_spaces.cpp
  src/log_sinks.cpp src/provenance.cpp)
add_library(il::core ALIAS il_core)
set_target_properties(il_core PROPERTIES OUTPUT_NAME il_core EXPORT_NAME core VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(il_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# nlohmann_json is part of the public API (stage summaries); spdlog is used by plugins for logging.
target_link_libraries(il_core PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog PRIVATE yaml-cpp hdf5::hdf5 ${CMAKE_DL_LIBS} pthread)
target_link_libraries(il_core PRIVATE il::warnings)
target_compile_features(il_core PUBLIC cxx_std_20)

# The commit for run.json, read when configuring ("unknown" without git or outside a checkout);
# configure re-runs when HEAD moves, so a rebuild after a commit or checkout records the new one.
set(IL_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    RESULT_VARIABLE _il_git_rc OUTPUT_VARIABLE _il_git_commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_il_git_rc EQUAL 0 AND _il_git_commit)
    set(IL_GIT_COMMIT ${_il_git_commit})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --git-path logs/HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      OUTPUT_VARIABLE _il_git_log OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    get_filename_component(_il_git_log "${_il_git_log}" ABSOLUTE BASE_DIR ${PROJECT_SOURCE_DIR})
    if(EXISTS "${_il_git_log}")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_il_git_log}")
    endif()
  endif()
endif()
set_source_files_properties(src/provenance.cpp PROPERTIES
  COMPILE_DEFINITIONS "IL_VERSION=\"${PROJECT_VERSION}\";IL_GIT_COMMIT=\"${IL_GIT_COMMIT}\"")

# The installed runner finds its plugins relative to its own folder (bin/../<libdir>/il/plugins), so
# a prefix can be moved and a `dpkg -x` root works; the relative path is fixed here, at configure time.
file(RELATIVE_PATH IL_PLUGIN_DIR_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${IL_PLUGIN_INSTALL_DIR})
set_source_files_properties(src/registry.cpp PROPERTIES COMPILE_DEFINITIONS "IL_PLUGIN_DIR_FROM_BIN=\"${IL_PLUGIN_DIR_FROM_BIN}\"")

add_subdirectory(sweep)  # il_sweep, linked by the runner only

add_executable(runner runner/main.cpp runner/commands.cpp runner/cmd_run.cpp runner/cmd_plugins.cpp
  runner/cmd_evaluate.cpp runner/cmd_trace.cpp runner/trace_schedule.cpp runner/cmd_bench.cpp runner/cmd_sweep.cpp
  runner/cmd_export.cpp)
set_target_properties(runner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
find_package(ZLIB REQUIRED)  # PNG frames of `runner trace`
target_link_libraries(runner PRIVATE il_core il_sweep CLI11::CLI11 ZLIB::ZLIB)
target_link_libraries(runner PRIVATE il::warnings)

include(cmake/ILPlugin.cmake)

# --- install + CMake package (find_package(ILFramework)) ---
include(CMakePackageConfigHelpers)
install(TARGETS il_core il_warnings EXPORT ILFrameworkTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS runner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/il DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ILFrameworkTargets NAMESPACE il:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ILFramework)
configure_package_config_file(cmake/ILFrameworkConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ILFrameworkConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ILFramework)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ILFrameworkConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ILFrameworkConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ILFrameworkConfigVersion.cmake
  cmake/ILPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ILFramework)
if(IL_WITH_TORCH)
  add_subdirectory(nn)
  add_subdirectory(imitation)  # il_imitation (needs il_nn)
endif()
add_subdirectory(report)  # il_report and `runner report`
