# Renderer core: pygame-exact rasterisers, scene drawing, smoothscale (spec §8).
file(GLOB CAR_RACING_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(CAR_RACING_RENDER_SOURCES)
  add_library(car_racing_render STATIC ${CAR_RACING_RENDER_SOURCES})
  target_include_directories(car_racing_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(car_racing_render PRIVATE ${IL_WARNINGS})
endif()
