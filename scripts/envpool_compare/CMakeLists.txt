# EnvPool's C++ CarRacing, built from a checkout of EnvPool, timed the way `runner bench car_racing`
# times ours (README.md here). Not part of the project's build: configure it on its own,
#   cmake -S scripts/envpool_compare -B /tmp/envpool_bench -DENVPOOL_SRC=/path/to/envpool
cmake_minimum_required(VERSION 3.16)
project(envpool_compare CXX)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(ENVPOOL_SRC "" CACHE PATH "an EnvPool checkout whose envpool/box2d uses Box2D 2.4 (<box2d/box2d.h>)")
set(src "${ENVPOOL_SRC}/envpool/box2d")
if(NOT EXISTS "${src}/car_racing_env.cc")
  message(FATAL_ERROR "ENVPOOL_SRC=${ENVPOOL_SRC}: expected an EnvPool checkout with envpool/box2d/car_racing_env.cc")
endif()
file(READ "${src}/car_racing_env.h" header)
if(NOT header MATCHES "<box2d/box2d.h>")
  message(FATAL_ERROR "${src}/car_racing_env.h does not include <box2d/box2d.h>: this EnvPool uses Box2D 2.3; "
                      "check out a commit before it moved to pybox2d (e.g. fd58f83c, April 2026)")
endif()
find_package(box2d REQUIRED)
find_package(OpenCV REQUIRED core imgproc)

# EnvPool renders the frame inside every step. For the state-only figure the copy built here renders
# only when envpool_render is set; nothing else in EnvPool's sources is changed.
set(gen "${CMAKE_BINARY_DIR}/src")
set(box "${gen}/envpool/box2d")  # the sources include each other as envpool/box2d/...
file(MAKE_DIRECTORY "${box}")
foreach(f car_racing_env.h car_dynamics.cc car_dynamics.h utils.cc utils.h)
  configure_file("${src}/${f}" "${box}/${f}" COPYONLY)
endforeach()
file(READ "${src}/car_racing_env.cc" env_cc)
string(REPLACE "  Render();\n}\n\nvoid CarRacingBox2dEnv::CreateImageArray()"
               "  if (envpool_render) Render();\n}\n\nvoid CarRacingBox2dEnv::CreateImageArray()" patched "${env_cc}")
if(patched STREQUAL env_cc)
  message(FATAL_ERROR "${src}/car_racing_env.cc: StepBox2d does not end with Render() as expected; update the patch here")
endif()
file(WRITE "${box}/car_racing_env.cc" "extern bool envpool_render;\n${patched}")

add_executable(envpool_car_racing_bench bench.cpp "${box}/car_racing_env.cc" "${box}/car_dynamics.cc" "${box}/utils.cc")
target_include_directories(envpool_car_racing_bench PRIVATE "${gen}" "${box}" "${CMAKE_SOURCE_DIR}/stub" ${OpenCV_INCLUDE_DIRS})
target_link_libraries(envpool_car_racing_bench PRIVATE box2d::box2d ${OpenCV_LIBS})
