# il_host: what runs plugins: the registry (finding, loading and checking plugin libraries), the
# experiment spec (parsing, includes, validation), the run directory (stages, resume, the stage
# cache, run.json). Linked by the runner, the sweep library, the Python module and the tools,
# never by a plugin; plugins reach it only through il::PluginFactory (il/factory.h).
add_library(il_host SHARED
  src/registry.cpp src/spec.cpp src/spec_compose.cpp src/spec_check.cpp src/run.cpp src/run_state.cpp
  src/provenance.cpp)
add_library(il::host ALIAS il_host)
set_target_properties(il_host PROPERTIES OUTPUT_NAME il_host EXPORT_NAME host VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib INSTALL_RPATH "$ORIGIN")
target_include_directories(il_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../sdk/src)  # the SDK's internal headers (log sinks, component YAML)
target_link_libraries(il_host PUBLIC il_sdk PRIVATE yaml-cpp ${CMAKE_DL_LIBS} pthread il::warnings)

set_source_files_properties(src/provenance.cpp PROPERTIES
  COMPILE_DEFINITIONS "IL_VERSION=\"${PROJECT_VERSION}\";IL_GIT_COMMIT=\"${IL_GIT_COMMIT}\"")
# The installed runner finds its plugins relative to its own folder (bin/../<libdir>/il/plugins), so
# a prefix can be moved and a `dpkg -x` root works; the relative path is fixed here, at configure time.
file(RELATIVE_PATH IL_PLUGIN_DIR_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${IL_PLUGIN_INSTALL_DIR})
set_source_files_properties(src/registry.cpp PROPERTIES COMPILE_DEFINITIONS "IL_PLUGIN_DIR_FROM_BIN=\"${IL_PLUGIN_DIR_FROM_BIN}\"")

install(TARGETS il_host EXPORT ILFrameworkTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/il DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
