# Renderer core: pygame-exact rasterisers, scene drawing, smoothscale (docs/car_racing.md §11).
file(GLOB CAR_RACING_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(CAR_RACING_RENDER_SOURCES)
  add_library(car_racing_render STATIC ${CAR_RACING_RENDER_SOURCES})
  target_include_directories(car_racing_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(car_racing_render PRIVATE il::warnings)
endif()

# car_racing_render_bench: frames/s of the oracle and the fast path on a recorded track (Google Benchmark).
find_package(box2d QUIET)
find_package(nlohmann_json QUIET)
find_package(OpenCV QUIET COMPONENTS core imgcodecs)
find_package(benchmark QUIET)
if(TARGET car_racing_render AND box2d_FOUND AND nlohmann_json_FOUND AND OpenCV_FOUND AND benchmark_FOUND)
  add_executable(car_racing_render_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/render_bench.cpp)
  target_link_libraries(car_racing_render_bench PRIVATE car_racing_render box2d::box2d benchmark::benchmark
                        nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
  target_include_directories(car_racing_render_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(car_racing_render_bench PRIVATE il::warnings)
  target_compile_definitions(car_racing_render_bench PRIVATE IL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endif()
