// fuzz_dataset: the dataset reader (il::Dataset::load) of both layouts. An input starting with
// "MINARI\n" is a Minari dataset: metadata.json, the separator "\n\0\n", then main_data.hdf5,
// written into a dataset folder; any other input is a single-file dataset. It is loaded (all
// parts, then the first stored part alone); a loaded dataset is read through (transitions, gather
// of every row). Expected outcomes: a dataset or il::Error. libhdf5 itself is not instrumented:
// its crashes show up, its branches do not guide the fuzzer.
#include <cstdint>
#include <numeric>

#include "fuzz_support.h"
#include "il/dataset.h"

namespace {

void read_through(const il::Dataset& d) {
  const auto& t = d.transitions();
  int64_t rows = 0;
  for (const auto& [b, e] : d.episode_rows()) {
    if (b < 0 || e < b || e > t.size()) il_fuzz::fail("episode rows outside the transitions");
    rows += e - b;
  }
  if (rows != t.size()) il_fuzz::fail("episode rows do not cover the transitions");
  if (d.episodes().size() != d.episode_rows().size()) il_fuzz::fail("episodes and their rows differ in number");
  std::vector<int64_t> all(static_cast<std::size_t>(std::min<int64_t>(t.size(), 4096)));
  std::iota(all.begin(), all.end(), 0);
  il::ObservationBatch batch(t.space(), static_cast<int64_t>(all.size()));
  std::vector<float> labels;
  t.gather(all, batch, &labels);
  volatile float sink = 0;
  for (float x : labels) sink = sink + x;
  for (const auto& p : t.parts()) {
    const auto n = t.part_bytes(p) * static_cast<std::size_t>(t.size());
    const uint8_t* bytes = t.part(p);
    volatile uint8_t s = 0;
    for (std::size_t i = 0; i < n; i += 61) s = s ^ bytes[i];
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = il_fuzz::fresh_scratch();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::filesystem::path file = dir / "dataset.h5";
  constexpr std::string_view kMinari = "MINARI\n", kSep{"\n\0\n", 3};
  if (in.substr(0, kMinari.size()) == kMinari) {
    const auto rest = in.substr(kMinari.size());
    const auto cut = rest.find(kSep);
    file = dir / "ds";
    il_fuzz::write(file / "data" / "metadata.json", rest.substr(0, cut));
    il_fuzz::write(file / "data" / "main_data.hdf5",
                   cut == std::string_view::npos ? std::string_view() : rest.substr(cut + kSep.size()));
  } else {
    il_fuzz::write(file, in);
  }
  try {
    auto d = il::Dataset::load_in_process(file);
    read_through(d);
    if (!d.transitions().parts().empty())
      read_through(il::Dataset::load_in_process(file, {d.transitions().parts()[0]}));
  } catch (const il::Error&) {}
  return 0;
}
