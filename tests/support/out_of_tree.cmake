# Shared by the ctest scripts that build against an installed framework (the out-of-tree plugins,
# the plugin template, the stranger's study): a fresh WORK_DIR with the install PREFIX inside it,
# and run(COMMAND...), which fails the test with the command's output unless it exits 0 and leaves
# its standard output in OUT.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(PREFIX ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(OUT "${out}" PARENT_SCOPE)
endfunction()
