il_add_plugin(point_mass SOURCES point_mass.cpp)
