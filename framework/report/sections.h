// Internal to the report library: the generic sections every report has, whatever the run.
#pragma once
#include "il/report/page.h"

namespace il::report {

// "Summary": one row per evaluation (declared roles first): mean ± std, 95 % CI, the env's
// declared episode metrics, episode length, expert labels, training wall time; summary.csv.
void summary_section(Page& page);
// Figure rewards_boxplot: the episode rewards of every evaluation.
void rewards_boxplot(Page& page);
// "Stage metrics": per stage that logged a metric at two steps or more, its metrics against step.
void stage_metrics(Page& page);
// "Stages" (at the end): every stage of every run, its plugin, status and wall time.
void stages_section(Page& page);

}  // namespace il::report
