# Installs the framework, builds plugins/point_mass out of tree as `point_mass_oot`, runs it.
include(${CMAKE_CURRENT_LIST_DIR}/../support/out_of_tree.cmake)  # WORK_DIR, PREFIX, run()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} --component Unspecified)
# The installed runner loads every installed plugin (torch plugins need the installed il_nn):
# `runner plugins` exits non-zero with a warning for any library that does not load.
run(${PREFIX}/bin/runner plugins)
foreach(p point_mass car_racing evaluator ${EXPECT_TORCH_PLUGINS})
  if(NOT OUT MATCHES "${p}")
    message(FATAL_ERROR "installed runner does not list plugin ${p}:\n${OUT}")
  endif()
endforeach()
file(MAKE_DIRECTORY ${WORK_DIR}/src)
file(WRITE ${WORK_DIR}/src/CMakeLists.txt
"cmake_minimum_required(VERSION 3.25)
project(my_plugin CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ILFramework REQUIRED)
il_add_plugin(point_mass_oot SOURCES ${SOURCE_DIR}/plugins/point_mass/point_mass.cpp)
")
run(${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${PREFIX}/bin/runner plugins point_mass_oot --plugin-path ${WORK_DIR}/build)
if(NOT OUT MATCHES "max_steps")
  message(FATAL_ERROR "installed runner did not describe the out-of-tree plugin:\n${OUT}")
endif()
file(WRITE ${WORK_DIR}/spec.yaml
"experiment: oot
env: {plugin: point_mass_oot}
stages: [evaluate]
evaluate: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: \"0:5\"}
")
run(${PREFIX}/bin/runner ${WORK_DIR}/spec.yaml --plugin-path ${WORK_DIR}/build --run-dir ${WORK_DIR}/run)
if(NOT EXISTS ${WORK_DIR}/run/summary.json)
  message(FATAL_ERROR "the run wrote no summary.json")
endif()
message(STATUS "out-of-tree plugin built and run: ${OUT}")
