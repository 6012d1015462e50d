cmake_minimum_required(VERSION 3.25)
project(il VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

# The imitation-learning framework: the `runner`, the plugin ABI and the plugins.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# CarRacing is bit-exact with Python only without FMA contraction / fast-math (spec, top).
add_compile_options(-ffp-contract=off)
# -Wno-restrict: GCC 12 false positive inside libstdc++ string concatenation (GCC PR 105329).
set(IL_WARNINGS -Wall -Wextra -Wno-restrict)

include(GNUInstallDirs)
# Every built plugin lands in one folder so the runner finds it by name without installing.
set(IL_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/plugins)
set(IL_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/il/plugins)

option(IL_BUILD_TESTS "Build the tests" ON)
option(IL_WITH_TORCH "Build the libtorch parts (nn library and neural plugins)" ON)

if(IL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(tools)
if(IL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
