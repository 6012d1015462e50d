if(TARGET il_report)
  il_add_plugin(report SOURCES report.cpp LIBRARIES il_report)
endif()
