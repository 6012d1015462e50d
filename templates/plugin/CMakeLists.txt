# A new plugin project: copy this folder, rename the targets (a target's name is the plugin's
# name in specs) and build it against an installed framework:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/prefix && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(my_plugins CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ILFramework REQUIRED)  # add COMPONENTS nn imitation for torch plugins
il_add_plugin(my_env SOURCES my_env.cpp)
il_add_plugin(my_expert SOURCES my_expert.cpp)
il_add_plugin(my_algorithm SOURCES my_algorithm.cpp)
