il_add_plugin(evaluator SOURCES evaluator.cpp)
