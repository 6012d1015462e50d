// Internal to imitation_report: the study's sections (expert -> BC -> DAgger, the shift
// diagnostic), drawn from what the study's plugins logged and the roles the spec declares.
#pragma once
#include <map>
#include <optional>
#include <string>

#include "il/report/page.h"

namespace imitation_report {

using il::report::Page;
using il::report::RunData;

// The roles this report compares: the spec's `compare: {expert: STAGE, bc: STAGE, dagger: STAGE}`,
// or other role names given as the plugin's parameters (`report_sections: [{plugin:
// imitation_report, bc: clone}]` for `compare: {..., clone: eval_clone}`).
struct Roles {
  std::string expert = "expert", bc = "bc", dagger = "dagger";
  // The plugin's options (il::declare_fields): each role is a parameter of the same name.
  template <class F>
  void fields(F& f) {
    f("expert", expert, "The compare: role of the expert's evaluation");
    f("bc", bc, "The compare: role of the behavioural-cloning learner's evaluation");
    f("dagger", dagger, "The compare: role of the DAgger learner's evaluation");
  }
};

// A run's stages found by what they logged ("" : none): train/approx_kl (a PPO expert's training),
// val/loss (BC's loss), dagger/round (the DAgger curve), a samples.png (the demonstrations).
struct StudyStages {
  std::string ppo, bc, dagger, collect;
  std::optional<double> target_kl;  // the PPO stage's target_kl (spec.yaml)
};
StudyStages find_stages(const RunData& r);

// Shift-diagnostic losses at the BC diagnostic (round 0) or after the last DAgger round.
struct ShiftNumbers {
  std::optional<double> expert, learner;
  std::optional<double> round;
};
ShiftNumbers shift_at(const RunData& r, bool last);
// A shift metric per round: x = dagger/round when logged, else round 0 (the BC diagnostic) or the
// DAgger stage's step.
std::map<double, double> shift_series(const RunData& r, const std::string& key);

void answer_section(Page& page, const Roles& roles);       // "Did DAgger fix BC's distribution shift?"
void shift_table(Page& page, const Roles& roles);          // "Distribution shift": BC vs DAgger, measured
void training_figures(Page& page);                         // ppo_metrics, bc_loss
void samples_figure(Page& page);                           // samples (the demonstrations' frames)
void dagger_figure(Page& page, const Roles& roles);        // dagger_curve
void shift_figure(Page& page);                             // shift
void label_budget_figure(Page& page, const Roles& roles);  // label_budget (several runs)
void video_figure(Page& page, const Roles& roles);         // video: expert | BC | DAgger

}  // namespace imitation_report
