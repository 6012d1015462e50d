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
# CarRacing is bit-exact with Python only without FMA contraction / fast-math (docs/car_racing.md §2).
add_compile_options(-ffp-contract=off)

# Sanitizers for the whole build (the asan preset): IL_SANITIZE=address;undefined.
set(IL_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address;undefined")
# libFuzzer targets (tests/fuzz, docs/reliability.md "Fuzzing", scripts/fuzz.sh): clang only. The
# code under test gets ASan + UBSan and the fuzzer's coverage instrumentation; tests/fuzz links
# each target with -fsanitize=fuzzer. Off: every target is built as <target>_replay instead, a
# plain program that replays the seed corpus under ctest (sanitizer-checked in the asan preset).
option(IL_FUZZ "Build the libFuzzer targets (clang; implies IL_SANITIZE=address;undefined)" OFF)
if(IL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IL_FUZZ=ON needs clang (e.g. CC=clang-14 CXX=clang++-14, as scripts/fuzz.sh does)")
  endif()
  if(NOT IL_SANITIZE)
    set(IL_SANITIZE "address;undefined")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(IL_SANITIZE)
  list(JOIN IL_SANITIZE "," _il_san)
  add_compile_options(-fsanitize=${_il_san} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_il_san})
endif()

# One install layout for every prefix (docs/install.md): on Debian, libraries, plugins and the CMake
# package go to lib/<multiarch> (lib/x86_64-linux-gnu), which GNUInstallDirs chooses for /usr only,
# so `cmake --install --prefix P` and the .deb give the same tree. -DCMAKE_INSTALL_LIBDIR=lib overrides.
if(CMAKE_LIBRARY_ARCHITECTURE AND EXISTS /etc/debian_version AND NOT DEFINED CACHE{CMAKE_INSTALL_LIBDIR})
  set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "Object code libraries (LIBDIR)")
endif()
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
# The Python package `il` (docs/python.md); skipped with a message without pybind11/Python 3.11.
option(IL_WITH_PYTHON "Build the Python package il (pybind11)" ON)
if(IL_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(IL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
include(packaging/ILPackage.cmake)  # install rules for configs/docs, and `--target package` (.deb)
