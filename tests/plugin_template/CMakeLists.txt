# templates/plugin (the folder a plugin author copies) built against the installed framework and
# its example spec run, so the template cannot rot. ~30 s.
add_test(NAME plugin_template_builds_and_runs
  COMMAND ${CMAKE_COMMAND} -DTEMPLATE_DIR=${PROJECT_SOURCE_DIR}/templates/plugin -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work -P ${CMAKE_CURRENT_SOURCE_DIR}/plugin_template.cmake)
set_tests_properties(plugin_template_builds_and_runs PROPERTIES TIMEOUT 300)
