if(TARGET il_imitation)
  il_add_plugin(shift SOURCES shift.cpp LIBRARIES il::imitation)
endif()
