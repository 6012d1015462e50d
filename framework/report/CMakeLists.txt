# il_report: result reports of runs. Generic sections (evaluations, stage metric curves, stages),
# the report page (Markdown + HTML), the one gnuplot driver (also the sweep report's), tables, run
# loading, the side-by-side video (OpenCV, H.264 through libavcodec) and the contribution interface of report plugins
# (il/report/page.h). Kept out of il_sdk so the core stays free of OpenCV; used by `runner report`,
# the `report` stage plugin and report plugins (e.g. imitation_report).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc videoio)
add_library(il_report SHARED
  report.cpp run_data.cpp page.cpp gnuplot.cpp format.cpp table.cpp series.cpp
  summary_tables.cpp rewards_boxplot.cpp stage_metrics.cpp video.cpp h264.cpp mp4.cpp)
add_library(il::report ALIAS il_report)
set_target_properties(il_report PROPERTIES OUTPUT_NAME il_report VERSION ${PROJECT_VERSION} SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(il_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(il_report PRIVATE ${OpenCV_INCLUDE_DIRS})
# yaml-cpp is public: RunData (il/report/run_data.h) carries the run's spec.yaml.
target_link_libraries(il_report PUBLIC il_sdk yaml-cpp PRIVATE opencv_core opencv_imgcodecs opencv_imgproc opencv_videoio)
target_link_libraries(il_report PRIVATE il::warnings)
# The video's H.264 encoder (h264.cpp): FFmpeg's libraries, which OpenCV's videoio uses as well.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
target_link_libraries(il_report PRIVATE PkgConfig::LIBAV)
# OpenMP: the video steps its players on the OpenMP team libtorch computes on (video.cpp says why).
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(il_report PRIVATE OpenMP::OpenMP_CXX)
endif()
# Exported (il::report) for out-of-tree report plugins; OpenCV stays private, so not needed there.
set_target_properties(il_report PROPERTIES EXPORT_NAME report INSTALL_RPATH "$ORIGIN")
install(TARGETS il_report EXPORT ILFrameworkTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/il/report.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il)
install(DIRECTORY include/il/report DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il)

# The sweep report draws its figures with the same gnuplot driver.
if(TARGET il_sweep)
  target_link_libraries(il_sweep PRIVATE il_report)
endif()

# `runner report`: its command file lives with the runner's, but is added to the runner here, where
# il_report (and with it OpenCV) is defined.
target_sources(runner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runner/cmd_report.cpp)
target_link_libraries(runner PRIVATE il_report)
