// export_minari_dataset: any dataset we can read, rewritten episode by episode as a Minari
// dataset under a datasets root (`runner export-dataset`).
#include <cstring>
#include <nlohmann/json.hpp>

#include "dataset_source.h"
#include "il/dataset.h"
#include "il/error.h"
#include "il/files.h"

namespace il {

namespace fs = std::filesystem;

namespace {

bool is_dataset_entry(const fs::path& p) {
  if (special_file_kind(p) == "a directory") return entry_exists(p / "data" / "metadata.json");
  return p.extension() == ".h5" || p.extension() == ".hdf5";
}

// A stage folder of a run (it holds one dataset: collect's `dataset`, an old `dataset.h5`, ...)
// stands for that dataset; anything else is handed to the reader as it is.
fs::path dataset_in(const fs::path& src) {
  if (special_file_kind(src) != "a directory" || entry_exists(src / "metadata.json") ||
      entry_exists(src / "data" / "metadata.json"))
    return src;
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(src, ec))
    if (is_dataset_entry(e.path())) found.push_back(e.path());
  if (found.size() == 1) return found[0];
  std::string names;
  for (const auto& f : found) names += " " + f.filename().string();
  throw Error(src.string() + ": " +
              (found.empty() ? std::string("holds no dataset (a Minari dataset folder or an .h5 file)")
                             : "holds several datasets (" + names.substr(1) + "): name one"));
}

}  // namespace

fs::path export_minari_dataset(const fs::path& src_path, const std::string& dataset_id, const fs::path& out_root) {
  check_dataset_id(dataset_id);
  const fs::path target = out_root / dataset_id;
  if (entry_exists(target)) throw Error(target.string() + ": exists already; remove it or choose another --id");
  detail::DatasetSource src(dataset_in(src_path), {});
  DatasetMeta meta = src.meta();
  meta.layout = DatasetLayout::Minari;
  meta.dataset_id = dataset_id;
  if (meta.algorithm.empty()) meta.algorithm = "il";
  const ObservationSpace& space = src.space();
  const auto dim = static_cast<std::size_t>(src.actions().dim());
  std::unique_ptr<DatasetWriter> w;
  ObservationBatch one(space, 1);
  Observation view = one.at(0);
  auto row = [&](const detail::StoredEpisode& ep, int64_t t) -> const Observation& {
    for (std::size_t i = 0; i < src.parts().size(); ++i) {
      const auto b = space.at(src.parts()[i]).box.bytes();
      std::memcpy(view.bytes(view.index(src.parts()[i])), ep.obs[i].data() + static_cast<std::size_t>(t) * b, b);
    }
    return view;
  };
  for (int64_t e = 0; e < src.episodes(); ++e) {
    detail::StoredEpisode ep = src.read(e);
    // Separate labels (DAgger) are decided by the first episode; the writer needs to know up front.
    if (!w) w = std::make_unique<DatasetWriter>(target, space, src.actions(), meta, src.parts(), !ep.labels.empty());
    const std::vector<float>& labels = ep.labels.empty() ? ep.actions : ep.labels;
    const int h = w->begin_episode(ep.seed);
    for (int64_t t = 0; t < ep.length; ++t)
      w->add_step(h, row(ep, t), std::span<const float>(labels.data() + t * dim, dim), ep.rewards[t], ep.term[t],
                  ep.trunc[t], std::span<const float>(ep.actions.data() + t * dim, dim));
    w->end_episode(h, row(ep, ep.length));
  }
  src.finish();
  if (!w) w = std::make_unique<DatasetWriter>(target, space, src.actions(), meta, src.parts(), false);
  w->commit();
  // Minari's create_namespace marks each namespace folder with a namespace_metadata.json.
  for (fs::path ns = fs::path(dataset_id).parent_path(); !ns.empty(); ns = ns.parent_path())
    if (!entry_exists(out_root / ns / "namespace_metadata.json"))
      write_file_atomic(out_root / ns / "namespace_metadata.json", "{}");
  return target;
}

}  // namespace il
