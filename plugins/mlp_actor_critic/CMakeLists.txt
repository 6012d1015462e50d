if(TARGET il_nn)
  il_add_plugin(mlp_actor_critic SOURCES mlp_actor_critic.cpp LIBRARIES il_nn)
endif()
