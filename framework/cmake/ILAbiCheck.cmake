# The plugin ABI version must change whenever the plugin-facing headers do. framework/abi.lock
# lists "VERSION HASH" lines, one per ABI version, oldest first; HASH is the SHA-256 of the
# headers in framework/sdk/include/il (and of the further folders given after the lock file, e.g. the
# report library's il/report, whose Contributor report plugins implement; their headers count as
# "FOLDER/NAME") with comments, the version number itself and runs of blank space removed (so
# comment edits do not count). Configure fails when the headers' hash is not the last line's, or
# when the last line's version is not IL_PLUGIN_ABI_VERSION: an interface change cannot ship under
# an old number.
function(il_check_abi include_dir lock_file)
  set(text "")
  foreach(dir IN ITEMS ${include_dir} ${ARGN})
    set(prefix "")
    if(NOT dir STREQUAL include_dir)
      get_filename_component(prefix ${dir} NAME)
      set(prefix "${prefix}/")
    endif()
    file(GLOB headers ${dir}/*.h)
    list(SORT headers)
    foreach(h IN LISTS headers)
      file(READ ${h} t)
      string(REGEX REPLACE "//[^\n]*" "" t "${t}")
      string(REGEX REPLACE "#define IL_PLUGIN_ABI_VERSION [0-9]+u?" "" t "${t}")  # the number is not the interface
      string(REGEX REPLACE "[ \t\r\n]+" " " t "${t}")
      get_filename_component(n ${h} NAME)
      string(APPEND text "${prefix}${n}:${t}\n")
    endforeach()
  endforeach()
  string(SHA256 hash "${text}")
  file(STRINGS ${include_dir}/plugin.h vline REGEX "^#define IL_PLUGIN_ABI_VERSION ")
  string(REGEX MATCH "[0-9]+" version "${vline}")
  file(STRINGS ${lock_file} lines REGEX "^[0-9]+ [0-9a-f]+$")
  list(GET lines -1 last)
  string(REPLACE " " ";" last "${last}")
  list(GET last 0 lock_version)
  list(GET last 1 lock_hash)
  set(prev 0)
  foreach(l IN LISTS lines)
    string(REGEX MATCH "^[0-9]+" v "${l}")
    if(NOT v GREATER prev)
      message(FATAL_ERROR "${lock_file}: versions must increase line by line (${v} after ${prev})")
    endif()
    set(prev ${v})
  endforeach()
  if(NOT hash STREQUAL lock_hash)
    math(EXPR next "${lock_version} + 1")
    message(FATAL_ERROR "The plugin-facing headers (${include_dir} ${ARGN}) changed since ABI version ${lock_version}. "
      "If the change affects plugins (a virtual function, a struct's layout, a signature), set "
      "IL_PLUGIN_ABI_VERSION to ${next} in plugin.h and append the line\n  ${next} ${hash}\nto ${lock_file}; "
      "an older plugin is then refused by name instead of calling the wrong code.")
  endif()
  if(NOT version STREQUAL lock_version)
    message(FATAL_ERROR "IL_PLUGIN_ABI_VERSION is ${version} in plugin.h but ${lock_file} ends with version "
      "${lock_version}: append \"${version} ${hash}\" to it.")
  endif()
endfunction()
