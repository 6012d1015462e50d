// RNG (docs/car_racing.md §5) and track generation (§6) against numpy / the Gymnasium recordings.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/numpy_rng.h"
#include "sim/track.h"
#include "test_sim_common.h"

using namespace car_racing;

namespace {

uint128 hex128(const std::string& s) {
  uint128 v = 0;
  for (size_t i = 2; i < s.size(); ++i) {
    const char c = s[i];
    v = v * 16 + static_cast<unsigned>(c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10);
  }
  return v;
}

Track make_track(NumpyRng& rng) {
  Track t;
  std::vector<TrackPoint> scratch;
  generate_track(rng, t, scratch);
  return t;
}

}  // namespace

TEST(SimRng, Seed0GivesNumpysSeedSequenceStateAndRawOutputs) {
  const auto words = NumpyRng::seed_words(0);
  ASSERT_EQ(words, std::vector<uint32_t>{0});
  EXPECT_EQ(NumpyRng::seed_pool(words), (std::array<uint32_t, 4>{0xfe40eb07, 0x4f363a36, 0x4eb2009d, 0xc89a7aa7}));
  EXPECT_EQ(NumpyRng::generate_state(words), (std::array<uint64_t, 4>{0xdb2cd7e7b0f478beULL, 0xabf4641a2c71ba49ULL,
                                                                      0x20c6ed6d9d7b8d41ULL, 0x2c4099de223c39d4ULL}));
  NumpyRng rng(0);
  EXPECT_TRUE(rng.state() == hex128("0x1aa1b5345996452d09585eb7a69561e3"));
  EXPECT_TRUE(rng.inc() == hex128("0x418ddadb3af71a82588133bc447873a9"));
  const uint64_t raw[5] = {11749869230777074271ULL, 4976686463289251617ULL, 755828109848996024ULL,
                           304881062738325533ULL, 15002187965291974971ULL};
  for (uint64_t r : raw) EXPECT_EQ(rng.next64(), r);
}

TEST(SimRng, RandomGivesNumpysDoublesForSeed0) {
  NumpyRng rng(0);
  const double d[5] = {0.6369616873214543, 0.2697867137638703, 0.04097352393619469, 0.016527635528529094,
                       0.8132702392002724};
  for (double v : d) EXPECT_EQ(rng.random(), v);
}

TEST(SimRng, UniformGivesNumpysValuesForSeed0) {
  NumpyRng rng(0);
  const double d[5] = {0.20010741575072397, 0.08475599579967073, 0.012872212178963479, 0.005192309835763666,
                       0.25549638088547894};
  for (double v : d) EXPECT_EQ(rng.uniform(0, 2 * M_PI / 20), v);
}

TEST(SimRng, AlternatingUniformRangesGiveNumpysValuesForSeed0) {
  NumpyRng rng(0);
  EXPECT_EQ(rng.uniform(0, 2 * M_PI * 1 / 12), 0x1.55844394e8d94p-2);
  EXPECT_EQ(rng.uniform(50, 150), 0x1.33ea28d44c745p+6);
  EXPECT_EQ(rng.uniform(0, 2 * M_PI * 1 / 12), 0x1.5f7f48f9277c8p-6);
  EXPECT_EQ(rng.uniform(50, 150), 0x1.9d38dc18fc313p+5);
  EXPECT_EQ(rng.uniform(0, 2 * M_PI * 1 / 12), 0.4258273014757982);
  EXPECT_EQ(rng.uniform(50, 150), 141.27555772777217);
}

TEST(SimRng, RawOutputsAndUniformsGiveNumpysValuesForSeed42) {
  NumpyRng rng(42);
  NumpyRng raw(42);
  EXPECT_EQ(raw.next64(), 0xc621fbcd16d92688ULL);
  EXPECT_EQ(raw.next64(), 0x705a5661a791ffc1ULL);
  EXPECT_EQ(rng.uniform(0, 2 * M_PI * 1 / 12), 0x1.9ef7dfc089fb5p-2);
  EXPECT_EQ(rng.uniform(50, 150), 0x1.778d26f895d41p+6);
  EXPECT_EQ(rng.uniform(0, 2 * M_PI * 1 / 12), 0x1.cc59abe6ecf6bp-2);
  EXPECT_EQ(rng.uniform(50, 150), 0x1.def27c760260dp+6);
}

TEST(SimRng, DomainRandomizationDrawsGiveNumpysValuesForSeed0) {
  NumpyRng rng(0);
  const double road[3] = {133.76195433750541, 56.65520989041276, 8.604440026600885};
  const double bg[3] = {3.47080346099111, 170.78675023205722, 191.67867122832155};
  for (double v : road) EXPECT_EQ(rng.uniform(0, 210), v);
  for (double v : bg) EXPECT_EQ(rng.uniform(0, 210), v);
  EXPECT_EQ(rng.integers(3), 1);
}

TEST(SimRng, IntegersKeepsTheUpperHalfWordBuffered) {
  NumpyRng rng(0);
  for (int k = 0; k < 6; ++k) rng.uniform(0, 210);  // the domain randomisation colour draws
  rng.integers(3);
  EXPECT_TRUE(rng.has_uint32());  // the upper half stays buffered for the next integers()
}

TEST(SimRng, SeedAbove32BitsActsAsItsLittleEndianWords) {
  EXPECT_EQ(NumpyRng::seed_words((1ULL << 40) + 7), (std::vector<uint32_t>{7, 256}));
  NumpyRng a((1ULL << 40) + 7);
  const uint32_t w[2] = {7, 256};
  NumpyRng b{std::span<const uint32_t>(w)};
  EXPECT_TRUE(a.state() == b.state());
}

TEST(SimTrack, TracksOfSeeds0To4MatchTheRecordingsBitForBit) {
  for (int seed = 0; seed < 5; ++seed) {
    SCOPED_TRACE(seed);
    const auto ref = test::load_json(test::ref_dir(seed) + "/track.json");
    NumpyRng rng(static_cast<uint64_t>(seed));
    const Track t = make_track(rng);
    ASSERT_EQ(t.points.size(), ref["num_tiles"].get<size_t>());
    EXPECT_EQ(t.attempts, ref["track_generation_attempts"].get<int>());
    for (size_t i = 0; i < t.points.size(); ++i) {
      const auto& r = ref["track"][i];
      ASSERT_EQ(t.points[i].alpha, r[0].get<double>()) << i;
      ASSERT_EQ(t.points[i].beta, r[1].get<double>()) << i;
      ASSERT_EQ(t.points[i].x, r[2].get<double>()) << i;
      ASSERT_EQ(t.points[i].y, r[3].get<double>()) << i;
    }
    // road_poly: tile quads each followed by its kerb quad.
    size_t k = 0;
    for (size_t i = 0; i < t.points.size(); ++i) {
      const auto& e = ref["road_poly"][k++];
      ASSERT_EQ(e["kind"], "tile");
      ASSERT_EQ(e["tile_index"].get<size_t>(), i);
      for (int v = 0; v < 4; ++v)
        for (int c = 0; c < 2; ++c) ASSERT_EQ(t.tile_quads[i][v][c], e["vertices"][v][c].get<double>());
      if (t.border[i]) {
        ASSERT_LT(k, ref["road_poly"].size());
        const auto& kq = ref["road_poly"][k++];
        ASSERT_NE(kq["kind"], "tile");
        for (int v = 0; v < 4; ++v)
          for (int c = 0; c < 2; ++c) ASSERT_EQ(t.kerb_quads[i][v][c], kq["vertices"][v][c].get<double>());
        const double g = i % 2 == 0 ? 255.0 : 0.0;
        EXPECT_EQ(kq["color"][1].get<double>(), g);
      }
    }
    EXPECT_EQ(k, ref["road_poly"].size());
    EXPECT_TRUE(rng.state() == hex128(ref["rng_after_reset"]["state_hex"].get<std::string>()));
  }
}

TEST(SimTrack, CheckSeedsGiveTheSpecsFirstPointTileCountAttemptsAndKerbs) {
  struct Case {
    uint64_t seed;
    size_t n;
    int attempts;
    int kerbs;
    double a, b, x, y;
  };
  const Case cases[] = {
      {0, 319, 1, 75, -0.24767602953826717, -0.08902079459066227, 220.3853777482272, -52.16356239328516},
      {1, 275, 1, 55, -0.26035313616750955, -0.13744237520572603, 217.53147682409394, -54.35557919914339},
      {42, 283, 1, 63, -0.26168746819177713, -1.3133235980426123, 114.8374287814211, -28.95908809181966},
      {123456789, 288, 1, 56, -0.2575938521760559, -0.09175106955189348, 220.03201699062916, -54.39696192458964},
      {(1ULL << 40) + 7, 273, 1, 49, -0.2561611720593753, -1.2279598696481153, 133.00745404034342, -32.7967618808081},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.seed);
    NumpyRng rng(c.seed);
    const Track t = make_track(rng);
    EXPECT_EQ(t.points.size(), c.n);
    EXPECT_EQ(t.attempts, c.attempts);
    EXPECT_EQ(t.kerb_count(), c.kerbs);
    EXPECT_EQ(t.points[0].alpha, c.a);
    EXPECT_EQ(t.points[0].beta, c.b);
    EXPECT_EQ(t.points[0].x, c.x);
    EXPECT_EQ(t.points[0].y, c.y);
  }
}

TEST(SimTrack, RetrySeeds36And242NeedTwoAttemptsAndGiveTheSpecsTileCounts) {
  for (auto [seed, n] : {std::pair<uint64_t, size_t>{36, 290}, {242, 238}}) {
    NumpyRng rng(seed);
    const Track t = make_track(rng);
    EXPECT_EQ(t.points.size(), n) << seed;
    EXPECT_EQ(t.attempts, 2) << seed;
  }
}

TEST(SimTrack, OnlyTheListedSeedsOfTheFirst300NeedASecondAttemptAndNoneAThird) {
  // docs/car_racing.md §6.4: in seeds 0..299 exactly these need a second attempt (all for the glue check).
  const std::vector<int> retry = {36, 100, 105, 118, 128, 133, 136, 152, 166, 172, 176, 221, 225, 231, 242, 265};
  Track t;
  std::vector<TrackPoint> scratch;
  std::vector<int> found;
  for (int seed = 0; seed < 300; ++seed) {
    NumpyRng rng(static_cast<uint64_t>(seed));
    generate_track(rng, t, scratch);
    ASSERT_LE(t.attempts, 2) << seed;
    if (t.attempts == 2) found.push_back(seed);
  }
  EXPECT_EQ(found, retry);
}
