# A stranger's plugins, built against an installed framework only (tests/stranger_study/README.md):
#   cmake -S tests/stranger_study -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B
#   PREFIX/bin/runner tests/stranger_study/study.yaml --plugin-path B
cmake_minimum_required(VERSION 3.25)
project(stranger_study CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ILFramework REQUIRED)
il_add_plugin(cart_reach SOURCES cart_reach.cpp)
il_add_plugin(cart_coach SOURCES cart_coach.cpp)
il_add_plugin(ridge_dagger SOURCES ridge_dagger.cpp)
