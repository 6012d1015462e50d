// imitation_report: the report plugin of the imitation study (expert -> demonstrations -> BC ->
// DAgger, with the distribution-shift diagnostic). Named in a spec as
//   compare: {expert: eval_expert, bc: eval_bc, dagger: eval_dagger}
//   report_sections: [{plugin: imitation_report}]
// it adds to the framework's generic report: the answer to "did DAgger fix BC's distribution
// shift?" (before the summary), the distribution-shift table, the PPO expert's and BC's training
// figures, the demonstrations' sample frames, the DAgger learning curve, the shift diagnostic, the
// label-budget figure (several runs) and the expert | BC | DAgger video.
#include "il/files.h"
#include "il/plugin.h"
#include "il/report/run_data.h"
#include "study.h"

namespace imitation_report {

StudyStages find_stages(const RunData& r) {
  StudyStages s;
  s.dagger = r.first_stage_logging("dagger/round");
  s.ppo = r.first_stage_logging("train/approx_kl");
  for (const auto& st : r.stages)
    if (st != s.dagger && st != s.ppo && r.logged(st, "val/loss")) {
      s.bc = st;
      break;
    }
  for (const auto& st : r.stages)
    if (il::entry_exists(r.dir / st / "samples.png")) {
      s.collect = st;
      break;
    }
  if (!s.ppo.empty() && r.spec && r.spec[s.ppo] && r.spec[s.ppo]["target_kl"]) {
    double t = r.spec[s.ppo]["target_kl"].as<double>(0.0);
    if (t > 0) s.target_kl = t;
  }
  return s;
}

namespace {

class ImitationReport final : public il::report::Contributor {
 public:
  explicit ImitationReport(Roles roles) : roles_(std::move(roles)) {}
  std::string role_title(const std::string& role) const override {
    if (role == roles_.expert) return "Expert";
    if (role == roles_.bc) return "BC";
    if (role == roles_.dagger) return "DAgger";
    return "";
  }
  void contribute(Page& page) override {
    answer_section(page, roles_);
    shift_table(page, roles_);
    training_figures(page);
    samples_figure(page);
    dagger_figure(page, roles_);
    shift_figure(page);
    label_budget_figure(page, roles_);
    video_figure(page, roles_);
  }

 private:
  Roles roles_;
};

void describe(il::Schema& s) { il::declare_fields<Roles>(s); }
// Three different, non-empty role names.
void validate(const il::Params& p) {
  const auto r = il::read_fields<Roles>(p);
  if (r.expert.empty() || r.bc.empty() || r.dagger.empty() || r.expert == r.bc || r.expert == r.dagger ||
      r.bc == r.dagger)
    throw il::Error("imitation_report: expert, bc and dagger must name three different compare: roles, got '" +
                    r.expert + "', '" + r.bc + "', '" + r.dagger + "'");
}
il::PluginObject* create(const il::Params& p, const il::CreateContext&) {
  return new ImitationReport(il::read_fields<Roles>(p));
}

}  // namespace

}  // namespace imitation_report

IL_PLUGIN_V(
    il::PluginKind::Report,
    "Report sections of the imitation study: DAgger vs BC answer, shift diagnostic, DAgger curve, video",
    "Adds to a run's report, for the roles declared by compare: {expert: STAGE, bc: STAGE, dagger: STAGE}: "
    "the answer to 'did DAgger fix BC's distribution shift?', the distribution-shift table and figure "
    "(shift/* metrics), the PPO expert's training grid (train/approx_kl, ...), BC's loss (val/loss), the "
    "demonstrations' samples.png, the DAgger learning curve (dagger/round), the label budget over several "
    "runs and the expert | BC | DAgger video. Name it in a spec: report_sections: [{plugin: imitation_report}]; "
    "other role names with its parameters, e.g. [{plugin: imitation_report, bc: clone}].",
    imitation_report::describe, imitation_report::create, nullptr, imitation_report::validate)
