# il_imitation: the imitation-learning code shared by the bc, dagger and shift plugins and by
# out-of-tree imitation plugins (il::imitation, header il/imitation.h). A framework library rather
# than part of a plugin, so no plugin links another. Its header includes torch (through il::nn).
add_library(il_imitation SHARED src/imitation.cpp)
add_library(il::imitation ALIAS il_imitation)
set_target_properties(il_imitation PROPERTIES OUTPUT_NAME il_imitation EXPORT_NAME imitation
  VERSION ${PROJECT_VERSION} SOVERSION 0 LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
  INSTALL_RPATH "$ORIGIN")
target_include_directories(il_imitation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(il_imitation PUBLIC il_sdk il_nn)
target_link_libraries(il_imitation PRIVATE il::warnings)

# Exported with il::nn (the torch export set): found only where Torch is.
install(TARGETS il_imitation EXPORT ILFrameworkNNTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/il/imitation.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il)
