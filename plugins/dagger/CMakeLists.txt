if(TARGET il_nn)
  il_add_plugin(dagger SOURCES dagger.cpp LIBRARIES il_imitation)
endif()
