# il_sdk: everything a plugin may include and link (il/*.h here): the plugin ABI, params and
# schemas, spaces, env, policy, algorithm and stage context, the plugin factory interface, metrics,
# rollouts, datasets, checkpoints. No torch, no plugin loading, no spec parsing: those are the
# host's (framework/host), which plugins never see. il_add_plugin links il::sdk.
add_library(il_sdk SHARED
  src/error.cpp src/files.cpp src/spaces.cpp src/observation.cpp src/params.cpp src/component_yaml.cpp src/env.cpp
  src/stage.cpp src/guarded_actions.cpp src/metrics.cpp src/log_sinks.cpp src/sysinfo.cpp src/progress.cpp
  src/stats.cpp src/threadpool.cpp src/checkpoint.cpp src/rollout.cpp src/vec_env.cpp src/isolate.cpp
  src/dataset.cpp src/dataset_guard.cpp src/dataset_writer.cpp src/dataset_reader.cpp src/dataset_export.cpp
  src/hdf5_util.cpp src/minari_spaces.cpp)
add_library(il::sdk ALIAS il_sdk)
set_target_properties(il_sdk PROPERTIES OUTPUT_NAME il_sdk EXPORT_NAME sdk VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(il_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# nlohmann_json is part of the public API (stage summaries); spdlog is used by plugins for logging.
target_link_libraries(il_sdk PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog
  PRIVATE yaml-cpp hdf5::hdf5 ZLIB::ZLIB pthread il::warnings)
target_compile_features(il_sdk PUBLIC cxx_std_20)
# OpenMP (GCC's libgomp, the runtime Debian's libtorch uses): rollouts step their env copies on the
# calling thread's OpenMP team (rollout.cpp says why). Without it they use an il::ThreadPool.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(il_sdk PRIVATE OpenMP::OpenMP_CXX)
endif()
install(TARGETS il_sdk EXPORT ILFrameworkTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/il DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
