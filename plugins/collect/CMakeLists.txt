find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
il_add_plugin(collect SOURCES collect.cpp LIBRARIES opencv_core opencv_imgcodecs opencv_imgproc)
target_include_directories(collect PRIVATE ${OpenCV_INCLUDE_DIRS})
