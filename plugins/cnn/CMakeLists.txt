if(TARGET il_nn)
  il_add_plugin(cnn SOURCES cnn.cpp LIBRARIES il_nn)
endif()
