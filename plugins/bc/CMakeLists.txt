if(TARGET il_nn)
  # The imitation-learning core shared by bc, dagger, shift and tests/imitation (imitation.h).
  add_library(il_imitation STATIC imitation.cpp)
  target_include_directories(il_imitation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(il_imitation PUBLIC il_core il_nn)
  target_link_libraries(il_imitation PRIVATE il::warnings)
  il_add_plugin(bc SOURCES bc.cpp LIBRARIES il_imitation)
endif()
