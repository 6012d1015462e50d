# The framework in layers: il_sdk (what plugins include and link; no torch), il_host (registry, spec,
# runs), il_sweep (the runner's sweeps), il_nn / il_imitation (torch), il_report, and the runner.
# Plugins link il::sdk (and nn / imitation / report), never the host or another plugin.
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # the datasets' chunks (sdk), PNG frames of `runner trace`

include(cmake/ILAbiCheck.cmake)
il_check_abi(${CMAKE_CURRENT_SOURCE_DIR}/sdk/include/il ${CMAKE_CURRENT_SOURCE_DIR}/abi.lock
             ${CMAKE_CURRENT_SOURCE_DIR}/report/include/il/report)

# il::warnings: the project's one warning set, linked by every in-tree target and, through the
# exported package, by out-of-tree plugins (il_add_plugin). Presets add -Werror (ci).
# -Wno-restrict: GCC 12 false positive inside libstdc++ string concatenation (GCC PR 105329).
add_library(il_warnings INTERFACE)
add_library(il::warnings ALIAS il_warnings)
set_target_properties(il_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(il_warnings INTERFACE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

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
add_subdirectory(sdk)   # il_sdk: what plugins include and link
add_subdirectory(host)  # il_host: registry, spec, runs (uses IL_GIT_COMMIT)
add_subdirectory(sweep)  # il_sweep, linked by the runner only

add_executable(runner runner/main.cpp runner/blas_kernels.cpp runner/commands.cpp runner/cmd_run.cpp runner/cmd_plugins.cpp
  runner/cmd_evaluate.cpp runner/cmd_trace.cpp runner/trace_schedule.cpp runner/cmd_bench.cpp runner/cmd_sweep.cpp
  runner/cmd_export.cpp)
set_target_properties(runner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(runner PRIVATE il_host il_sweep CLI11::CLI11 ZLIB::ZLIB)
target_link_libraries(runner PRIVATE il::warnings)

include(cmake/ILPlugin.cmake)

# --- install + CMake package (find_package(ILFramework)) ---
include(CMakePackageConfigHelpers)
install(TARGETS il_warnings EXPORT ILFrameworkTargets)
install(TARGETS runner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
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
