il_add_plugin(cem SOURCES cem.cpp)
