// runner export-dataset SRC --format minari --id NAMESPACE/NAME-vN --out DIR: converts a dataset
// (old single-file or Minari layout; SRC may be a run's stage folder holding one) into a Minari
// dataset DIR/<id>/data/{main_data.hdf5, metadata.json}, so that MINARI_DATASETS_PATH=DIR
// minari.load_dataset(id) reads it (il::export_minari_dataset).
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"
#include "il/dataset.h"
#include "il/error.h"

namespace fs = std::filesystem;

namespace {

struct ExportArgs {
  std::string src, format = "minari", id, out;
} g_args;

}  // namespace

void setup_export_dataset(CLI::App& cmd) {
  auto* c = &cmd;
  c->add_option("src", g_args.src, "A dataset (folder or .h5 file) or a run's stage folder holding one")->required();
  c->add_option("--format", g_args.format, "Output format (only 'minari')")->check(CLI::IsMember({"minari"}));
  c->add_option("--id", g_args.id, "Minari dataset id, (namespace/)name-vN, e.g. my_env/expert-v0")->required();
  c->add_option("--out", g_args.out, "Minari datasets root (what MINARI_DATASETS_PATH names)")->required();
}

int run_export_dataset(const RunnerContext&) {
  const fs::path dir = il::export_minari_dataset(g_args.src, g_args.id, g_args.out);
  std::cout << dir.string() << "\n";
  return 0;
}
