# The Python package `il` (docs/python.md): the pybind11 extension il._il plus the pure-Python
# modules in il/, assembled in ${CMAKE_BINARY_DIR}/python/il so that PYTHONPATH=build/python works,
# and installed into Debian's dist-packages layout. Without Python 3.11 (Debian's interpreter, its
# development headers and numpy) or pybind11 the package is skipped with a message.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the il package is built for")
endif()
find_package(Python3 3.11 EXACT COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND)
  message(STATUS "il Python package: skipped (needs Python 3.11 with development headers and numpy: "
                 "apt-get install python3-dev python3-numpy)")
  return()
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "il Python package: skipped (pybind11 not found: apt-get install pybind11-dev)")
  return()
endif()
message(STATUS "il Python package: building for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

# Debian's layout: /usr/lib/python3/dist-packages (always lib/, not the multiarch libdir).
set(IL_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the package il (relative to the prefix)")
set(IL_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)

# Paths the module looks in, relative to its own folder once installed.
set(_mod_dir ${CMAKE_INSTALL_PREFIX}/${IL_PYTHON_INSTALL_DIR}/il)
file(RELATIVE_PATH _rel_plugins ${_mod_dir} ${CMAKE_INSTALL_PREFIX}/${IL_PLUGIN_INSTALL_DIR})
file(RELATIVE_PATH _rel_runner ${_mod_dir} ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/runner)
file(RELATIVE_PATH _rel_libdir ${_mod_dir} ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})

# NO_EXTRAS: no LTO (slow on 2 cores and warns at link time under -Werror presets).
pybind11_add_module(il_python MODULE NO_EXTRAS src/module.cpp src/env_binding.cpp src/policy_binding.cpp)
set_target_properties(il_python PROPERTIES
  OUTPUT_NAME _il
  LIBRARY_OUTPUT_DIRECTORY ${IL_PYTHON_BUILD_DIR}/il
  INSTALL_RPATH "$ORIGIN/${_rel_libdir}"
  CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(il_python PRIVATE
  IL_PY_BUILD_PLUGIN_DIR="${IL_PLUGIN_BUILD_DIR}"
  IL_PY_BUILD_RUNNER="$<TARGET_FILE:runner>"
  IL_PY_INSTALL_PLUGIN_DIR="${_rel_plugins}"
  IL_PY_INSTALL_RUNNER="${_rel_runner}"
  IL_PY_VERSION="${PROJECT_VERSION}")
target_link_libraries(il_python PRIVATE il::host il::warnings)
# The runner is what il.run() starts; build it with the module.
add_dependencies(il_python runner)

# The pure-Python part, copied next to the extension on every build.
file(GLOB _il_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/il/*.py)
set(_il_py_out)
foreach(_f IN LISTS _il_py)
  get_filename_component(_n ${_f} NAME)
  add_custom_command(OUTPUT ${IL_PYTHON_BUILD_DIR}/il/${_n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${IL_PYTHON_BUILD_DIR}/il/${_n}
    DEPENDS ${_f} COMMENT "il Python package: ${_n}" VERBATIM)
  list(APPEND _il_py_out ${IL_PYTHON_BUILD_DIR}/il/${_n})
endforeach()
add_custom_target(il_python_files ALL DEPENDS ${_il_py_out})
add_dependencies(il_python il_python_files)

install(TARGETS il_python LIBRARY DESTINATION ${IL_PYTHON_INSTALL_DIR}/il)
install(FILES ${_il_py} DESTINATION ${IL_PYTHON_INSTALL_DIR}/il)
