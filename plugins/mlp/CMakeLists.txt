if(TARGET il_nn)
  il_add_plugin(mlp SOURCES mlp.cpp LIBRARIES il_nn)
endif()
