# il_test_support: the helpers every test suite links (tests/support/include/il_test/support.h).
add_library(il_test_support STATIC support.cpp log_files.cpp)
target_include_directories(il_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(il_test_support PUBLIC il::host GTest::gtest PRIVATE il::warnings)
target_compile_definitions(il_test_support PRIVATE
  IL_TEST_RUNNER="$<TARGET_FILE:runner>" IL_TEST_PLUGIN_DIR="${IL_PLUGIN_BUILD_DIR}"
  IL_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
