# Scripted privileged controller for car_racing (pure pursuit + curvature speed profile).
# The control law lives in pilot.h, shared by the plugin and the tuning/evaluation tool.
il_add_plugin(car_racing_pilot SOURCES car_racing_pilot.cpp)
target_include_directories(car_racing_pilot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Tuning / evaluation tool on the bare simulation (no framework): car_racing_pilot_eval.
if(TARGET car_racing_sim)
  add_executable(car_racing_pilot_eval tune_pilot.cpp)
  target_include_directories(car_racing_pilot_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(car_racing_pilot_eval PRIVATE car_racing_sim)
  target_link_libraries(car_racing_pilot_eval PRIVATE il::warnings)
endif()
