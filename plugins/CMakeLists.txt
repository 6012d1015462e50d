# One folder per plugin; each builds one shared library into ${IL_PLUGIN_BUILD_DIR}.
# il_add_plugin(NAME SOURCES...) is defined in framework/cmake/ILPlugin.cmake.
file(GLOB _plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d IN LISTS _plugin_dirs)
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()
