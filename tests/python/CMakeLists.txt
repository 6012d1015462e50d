# The pytest suite of the Python package (python/), run by ctest against the build tree's package.
# Registered only when the package is built (python/ is configured before tests/) and pytest exists.
if(NOT TARGET il_python)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE _il_no_pytest OUTPUT_QUIET ERROR_QUIET)
if(_il_no_pytest)
  message(STATUS "il Python tests: not registered (pytest missing for ${Python3_EXECUTABLE}: apt-get install python3-pytest)")
  return()
endif()
add_test(NAME python.pytest
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300 LABELS python)
