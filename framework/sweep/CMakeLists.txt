# il_sweep: hyperparameter sweeps (`runner sweep`): the spec grammar and expansion, the manifest,
# trial processes, the local and Slurm launchers and the sweep report. Linked by the runner (and
# the sweep tests) and exported as il::sweep for programs that drive sweeps: il_sdk, which every plugin links, holds no fork/exec, flock or Slurm code,
# and the headers live here, not among the plugin-facing ones in framework/sdk/include/il.
# The sweep report (src/report.cpp) draws its figures with il_report's gnuplot driver.
add_library(il_sweep SHARED
  src/spec.cpp src/manifest.cpp src/prepare.cpp src/trial.cpp src/launcher.cpp src/local_launcher.cpp
  src/slurm_launcher.cpp src/report.cpp)
add_library(il::sweep ALIAS il_sweep)
set_target_properties(il_sweep PROPERTIES OUTPUT_NAME il_sweep EXPORT_NAME sweep VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib INSTALL_RPATH "$ORIGIN")
target_include_directories(il_sweep PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/../host/src ${CMAKE_CURRENT_SOURCE_DIR}/../sdk/src)  # provenance.h, sysinfo.h
target_link_libraries(il_sweep PUBLIC il_host PRIVATE il_report yaml-cpp il::warnings)
install(TARGETS il_sweep EXPORT ILFrameworkTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/il/sweep DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il)
