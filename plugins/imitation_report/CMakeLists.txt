# imitation_report: the imitation study's report sections (a report plugin, il/report/page.h).
if(TARGET il_report)
  il_add_plugin(imitation_report SOURCES imitation_report.cpp answer.cpp shift.cpp training_figures.cpp
    dagger_figures.cpp media.cpp LIBRARIES il_report)
endif()
