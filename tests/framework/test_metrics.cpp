// JSON Lines metrics stay valid under many (and concurrent) writes; truncated and corrupt files.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "il/error.h"
#include "il/metrics.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

TEST(Metrics, ManyConcurrentWritesGiveValidJsonLines) {
  TempDir d;
  auto path = d.path / "metrics.jsonl";
  {
    il::MetricsWriter w(path);
    std::vector<std::thread> ts;
    for (int t = 0; t < 4; ++t)
      ts.emplace_back([&, t] {
        for (int i = 0; i < 2500; ++i)
          w.write("stage" + std::to_string(t), i,
                  {{"train/loss", i * 0.5}, {"rollout/ep_rew_mean", -1.0 * i}, {"nan", std::nan("")}});
      });
    for (auto& t : ts) t.join();
  }
  auto recs = il::read_metrics(path);
  ASSERT_EQ(recs.size(), 10000u);
  std::vector<int> count(4);
  for (const auto& r : recs) {
    ASSERT_EQ(r.values.size(), 3u);
    count[r.stage.back() - '0']++;
  }
  for (int c : count) EXPECT_EQ(c, 2500);
}

TEST(Metrics, TruncatedLastRecordIsSkipped) {
  TempDir d;
  auto path = d.path / "metrics.jsonl";
  write_text(path, "{\"stage\":\"a\",\"step\":0,\"x\":1}\n{\"stage\":\"a\",\"st");
  EXPECT_EQ(il::read_metrics(path).size(), 1u);
}

TEST(Metrics, CorruptRecordIsAnErrorNamingItsLine) {
  TempDir d;
  auto path = d.path / "metrics.jsonl";
  write_text(path, "{\"stage\":\"a\",\"step\":0}\nnot json\n{\"stage\":\"a\",\"step\":1}\n");
  try {
    il::read_metrics(path);
    FAIL();
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl:2"), std::string::npos) << e.what();
  }
}

TEST(Metrics, MissingFileIsAnError) {
  TempDir d;
  EXPECT_THROW(il::read_metrics(d.path / "missing.jsonl"), il::Error);
}
