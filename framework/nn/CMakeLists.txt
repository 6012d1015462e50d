# il_nn: the libtorch layer shared by the neural policy plugins and trainers (PPO, BC, DAgger).
# Its headers include torch; il_sdk's headers never do, so only torch users pay the compile cost.
# GLOBAL: the imported torch targets are linked by plugins and tests in other directories.
find_package(Torch REQUIRED GLOBAL)

add_library(il_nn SHARED src/nn.cpp src/ppo_math.cpp src/export.cpp src/packed_linear.cpp src/fused_adam.cpp)
# Only the std::fma calls fuse (the bits of torch's Adam; fused_adam.h); sqrt vectorises.
set_source_files_properties(src/fused_adam.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off;-fno-math-errno")
add_library(il::nn ALIAS il_nn)
set_target_properties(il_nn PROPERTIES OUTPUT_NAME il_nn VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(il_nn PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(il_nn PUBLIC il_sdk ${TORCH_LIBRARIES})
target_link_libraries(il_nn PRIVATE il::warnings)
# OpenMP (GCC's libgomp, libtorch's runtime): ATen's at::parallel_for is a header template that runs
# serially in a file compiled without it (ATen/ParallelOpenMP.h), and the packed linear layer and
# the fused Adam step split their work with it. Without OpenMP they compute on one thread.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(il_nn PRIVATE OpenMP::OpenMP_CXX)
else()
  message(WARNING "il_nn: no OpenMP; the packed linear layer and the fused Adam step run on one thread")
endif()

# Exports a policy checkpoint to a TorchScript file that Python's torch.jit.load runs.
add_executable(torchscript_export tools/torchscript_export.cpp)
set_target_properties(torchscript_export PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(torchscript_export PRIVATE il_nn il_host)
target_link_libraries(torchscript_export PRIVATE il::warnings)

# The machine's sgemm peak through libtorch and a finished run's training rate and time split
# against it (docs/libtorch.md, "Measuring a run against the peak"). Uses the host's registry to load a run's learners.
add_executable(peak_bench tools/peak_bench.cpp)
set_target_properties(peak_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(peak_bench PRIVATE il_nn il_host)
target_link_libraries(peak_bench PRIVATE il::warnings)

# Installed and exported (il::nn) so the installed torch plugins load and out-of-tree plugins can
# use the nn layer: a separate export set, loaded by ILFrameworkConfig.cmake only when Torch is found.
set_target_properties(il_nn PROPERTIES EXPORT_NAME nn INSTALL_RPATH "$ORIGIN")
install(TARGETS il_nn EXPORT ILFrameworkNNTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/il/nn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il)
install(EXPORT ILFrameworkNNTargets NAMESPACE il:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ILFramework)
install(TARGETS torchscript_export peak_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set_target_properties(torchscript_export peak_bench PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
