if(TARGET il_nn)
  il_add_plugin(shift SOURCES shift.cpp LIBRARIES il_imitation)
endif()
