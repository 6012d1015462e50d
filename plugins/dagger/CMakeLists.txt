if(TARGET il_imitation)
  il_add_plugin(dagger SOURCES dagger.cpp LIBRARIES il::imitation)
endif()
