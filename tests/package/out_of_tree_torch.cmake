# A torch plugin built out of tree against an installed framework: install BUILD_DIR into a
# prefix, build plugins/bc's source as `bc_oot` with find_package(ILFramework) linking
# il::imitation (il/imitation.h, il::nn and torch come with it), then run behaviour cloning with it
# on point_mass from the installed runner.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../support/out_of_tree.cmake)  # WORK_DIR, PREFIX, run()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
file(WRITE ${WORK_DIR}/src/CMakeLists.txt
"cmake_minimum_required(VERSION 3.25)
project(my_torch_plugin CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ILFramework REQUIRED COMPONENTS nn imitation)
il_add_plugin(bc_oot SOURCES ${SOURCE_DIR}/plugins/bc/bc.cpp LIBRARIES il::imitation)
")
run(${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
# Compiled against the installed headers only: the source tree's include folders are not used.
file(GLOB_RECURSE flags ${WORK_DIR}/build/CMakeFiles/bc_oot.dir/flags.make)
if(flags)
  file(READ ${flags} f)
  if(f MATCHES "${SOURCE_DIR}/framework")
    message(FATAL_ERROR "the out-of-tree plugin was compiled with the source tree's headers:\n${f}")
  endif()
endif()
file(WRITE ${WORK_DIR}/spec.yaml
"experiment: oot_torch
env: {plugin: point_mass, max_steps: 60}
stages: [demos, bc, eval_bc]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: \"0:6\"}
bc: {plugin: bc_oot, dataset: \"@demos/dataset\", policy: {plugin: mlp, layers: [16]}, epochs: 3}
eval_bc: {plugin: evaluator, checkpoint: \"@bc/policy\", seeds: \"100:103\"}
")
run(${PREFIX}/bin/runner ${WORK_DIR}/spec.yaml --plugin-path ${WORK_DIR}/build --run-dir ${WORK_DIR}/run)
foreach(f bc/policy eval_bc/eval.json summary.json)
  if(NOT EXISTS ${WORK_DIR}/run/${f})
    message(FATAL_ERROR "the run with the out-of-tree torch plugin wrote no ${f}")
  endif()
endforeach()
file(READ ${WORK_DIR}/run/summary.json s)
string(JSON status GET "${s}" stages bc status)
if(NOT status STREQUAL "done")
  message(FATAL_ERROR "stage bc (bc_oot) ended '${status}'")
endif()
message(STATUS "out-of-tree torch plugin built against il::imitation and run")
