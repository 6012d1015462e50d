# il_add_plugin(NAME SOURCES src... [LIBRARIES lib...])
# Builds plugin NAME as libil_NAME.so. The plugin's name in specs is NAME: the macro passes it as
# IL_PLUGIN_NAME, so the file name and the descriptor always agree.
function(il_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES PREFIX "lib" OUTPUT_NAME "il_${name}" CXX_VISIBILITY_PRESET hidden)
  target_compile_definitions(${name} PRIVATE IL_PLUGIN_NAME="${name}")
  # il::warnings: the one warning set, for in-tree and out-of-tree plugins alike.
  target_link_libraries(${name} PRIVATE il::sdk il::warnings ${ARG_LIBRARIES})
  if(DEFINED IL_PLUGIN_BUILD_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IL_PLUGIN_BUILD_DIR})
  endif()
  if(DEFINED IL_PLUGIN_INSTALL_DIR)
    # <libdir>/il/plugins -> <libdir>: the framework's libraries (il_nn, il_imitation, il_report).
    set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${name} LIBRARY DESTINATION ${IL_PLUGIN_INSTALL_DIR})
  endif()
endfunction()
