if(TARGET il_nn)
  il_add_plugin(cnn_actor_critic SOURCES cnn_actor_critic.cpp LIBRARIES il_nn)
endif()
