# CarRacing-v3. Static cores (simulation, renderer) with no framework dependency, so they can be
# tested alone; the plugin library glues them to the framework's Env interface.
find_package(box2d REQUIRED)

add_subdirectory(render)

# Simulation core: numpy RNG, track generation, Box2D car, contacts, step (docs/car_racing.md §4-§10).
file(GLOB CAR_RACING_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
if(CAR_RACING_SIM_SOURCES)
  add_library(car_racing_sim STATIC ${CAR_RACING_SIM_SOURCES})
  target_include_directories(car_racing_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(car_racing_sim PUBLIC box2d::box2d)
  target_link_libraries(car_racing_sim PRIVATE il::warnings)
  # Micro-benchmarks (Google Benchmark; not tests, so not part of `ctest`).
  find_package(benchmark QUIET)
  if(benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/bench/bench_main.cpp)
    add_executable(car_racing_sim_bench sim/bench/bench_main.cpp)
    target_link_libraries(car_racing_sim_bench PRIVATE car_racing_sim benchmark::benchmark)
    target_link_libraries(car_racing_sim_bench PRIVATE il::warnings)
  endif()
endif()

# The environment plugin (libil_car_racing.so): the cores behind the framework's Env interface.
if(TARGET car_racing_sim AND TARGET car_racing_render)
  il_add_plugin(car_racing SOURCES car_racing_env.cpp LIBRARIES car_racing_sim car_racing_render)
endif()
