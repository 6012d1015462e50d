if(TARGET il_imitation)
  il_add_plugin(bc SOURCES bc.cpp LIBRARIES il::imitation)
endif()
