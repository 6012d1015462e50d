// Hand-checkable cases for the pygame / SDL_gfx primitives (docs/car_racing.md §11.3, §11.8-§11.11).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "render/raster.h"
#include "render/renderer.h"

namespace car_racing {
namespace {

int count_color(const Canvas& cv, uint32_t c) {
  int n = 0;
  for (uint32_t p : cv.px) n += p == c;
  return n;
}

TEST(RenderPrimitives, PygameRectangleFillsInclusive) {
  Canvas cv(50, 40);
  const int x[4] = {30, 30, 10, 10}, y[4] = {25, 5, 5, 25};
  pg_polygon(cv, x, y, 4, rgb(1, 2, 3));
  for (int yy = 0; yy < 40; ++yy)
    for (int xx = 0; xx < 50; ++xx)
      EXPECT_EQ(cv.row(yy)[xx], (xx >= 10 && xx <= 30 && yy >= 5 && yy <= 25) ? rgb(1, 2, 3) : 0u);
}

TEST(RenderPrimitives, PygameFlatPolygonIsOneRun) {
  Canvas cv(20, 10);
  const int x[3] = {3, 12, 7}, y[3] = {4, 4, 4};
  pg_polygon(cv, x, y, 3, rgb(9, 9, 9));
  EXPECT_EQ(count_color(cv, rgb(9, 9, 9)), 10);
  EXPECT_EQ(cv.row(4)[3], rgb(9, 9, 9));
  EXPECT_EQ(cv.row(4)[12], rgb(9, 9, 9));
}

TEST(RenderPrimitives, PygameClipsToCanvas) {
  Canvas cv(20, 10);
  const int x[4] = {-100, 100, 100, -100}, y[4] = {-50, -50, 50, 50};
  pg_polygon(cv, x, y, 4, rgb(5, 5, 5));
  EXPECT_EQ(count_color(cv, rgb(5, 5, 5)), 200);
}

// SDL_gfx's fill rounds the 16.16 crossings inwards by one unit, so an axis-aligned rectangle
// covers [x0, x1] x [y0, y1] as well (the last row through the y == maxy rule).
TEST(RenderPrimitives, GfxFilledRectangleCoversBothEdges) {
  Canvas cv(50, 40);
  const int16_t x[4] = {30, 10, 10, 30}, y[4] = {5, 5, 25, 25};
  gfx_filled_polygon(cv, x, y, 4, rgb(7, 7, 7));
  for (int yy = 0; yy < 40; ++yy)
    for (int xx = 0; xx < 50; ++xx)
      EXPECT_EQ(cv.row(yy)[xx], (xx >= 10 && xx <= 30 && yy >= 5 && yy <= 25) ? rgb(7, 7, 7) : 0u);
}

TEST(RenderPrimitives, AalineHorizontalIsOneOpaqueRunIncludingBothEnds) {
  int n = 0, opaque = 0;
  gfx_aaline(2, 3, 9, 3, 100, 100, [&](int x0, int x1, int y, int a) {
    EXPECT_EQ(x0, 2);
    EXPECT_EQ(x1, 9);
    EXPECT_EQ(y, 3);
    n++;
    opaque += a == 255;
  });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(opaque, 1);
}

TEST(RenderPrimitives, AalineVerticalIsOneOpaquePixelPerRowIncludingBothEnds) {
  std::vector<int> rows;
  gfx_aaline(4, 9, 4, 2, 100, 100, [&](int x0, int x1, int y, int a) {
    EXPECT_EQ(x0, 4);
    EXPECT_EQ(x1, 4);
    EXPECT_EQ(a, 255);
    rows.push_back(y);
  });
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows.front(), 2);
  EXPECT_EQ(rows.back(), 9);
}

// A diagonal: first endpoint opaque, dy - 1 steps of two blended pixels, last endpoint omitted.
TEST(RenderPrimitives, AalineDiagonalIsAnOpaqueFirstEndpointThenBlendedPairsWithoutTheLast) {
  std::vector<std::array<int, 3>> ops;
  gfx_aaline(10, 20, 5, 15, 100, 100, [&](int x0, int, int y, int a) { ops.push_back({x0, y, a}); });
  ASSERT_EQ(ops.size(), 1u + 2 * 4);
  EXPECT_EQ(ops[0], (std::array<int, 3>{10, 20, 255}));  // the first endpoint, although lower
  // dy == dx takes the x-major branch from the top endpoint (5, 15): adj = 1 << 32 wraps to 0,
  // so "acc <= old" holds at every step and y advances with x (SDL_gfx's wrap, kept on purpose).
  EXPECT_EQ(ops[1], (std::array<int, 3>{6, 16, (255 * 255) >> 8}));
  EXPECT_EQ(ops[2], (std::array<int, 3>{6, 17, 0}));
  EXPECT_EQ(ops[7], (std::array<int, 3>{9, 19, (255 * 255) >> 8}));
  EXPECT_EQ(ops[8], (std::array<int, 3>{9, 20, 0}));
}

// Leaving out the steps below row y_lo (the fast renderer's HUD band) jumps the accumulator over
// them: every op on the rows kept is the full line's, in the same order. Random lines of every
// slope, the 45-degree ones (adj wraps to 0) and lines that start off the canvas (clipped).
TEST(RenderPrimitives, AalineSkippingRowsBelowYLoKeepsTheRestExactly) {
  using Op = std::array<int, 4>;
  auto ops_of = [](int x1, int y1, int x2, int y2, int y_lo) {
    std::vector<Op> v;
    auto op = [&](int x0, int x1_, int y, int a) {
      if (y >= y_lo) v.push_back({x0, x1_, y, a});
    };
    auto pair = [&](int x, int a, int xn, int an, int y) {
      op(x, x, y, a);
      op(xn, xn, y, an);
    };
    auto xpair = [&](int x, int a, int an, int y, int yn) {
      op(x, x, y, a);
      op(x, x, yn, an);
    };
    gfx_aaline(x1, y1, x2, y2, 1000, 800, op, pair, xpair, y_lo);
    return v;
  };
  uint64_t s = 12345;
  auto rnd = [&](int lo, int hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + int((s >> 33) % uint64_t(hi - lo + 1));
  };
  int checked = 0, skipped_any = 0;
  for (int t = 0; t < 20000; ++t) {
    int x1 = rnd(-300, 1300), y1 = rnd(-300, 1100), x2, y2;
    if (t % 4 == 0) {  // 45 degrees
      const int d = rnd(-700, 700);
      x2 = x1 + d;
      y2 = y1 + (rnd(0, 1) ? d : -d);
    } else {
      x2 = rnd(-300, 1300);
      y2 = rnd(-300, 1100);
    }
    const int y_lo = rnd(0, 3) ? 100 : rnd(0, 800);
    const auto all = ops_of(x1, y1, x2, y2, 0);
    std::vector<Op> kept;
    for (const Op& o : all)
      if (o[2] >= y_lo) kept.push_back(o);
    ASSERT_EQ(ops_of(x1, y1, x2, y2, y_lo), kept) << x1 << "," << y1 << " -> " << x2 << "," << y2 << " y_lo " << y_lo;
    checked += !kept.empty();
    skipped_any += kept.size() < all.size();
  }
  EXPECT_GT(checked, 5000);
  EXPECT_GT(skipped_any, 2000);
}

TEST(RenderPrimitives, AalineEntirelyOffTheCanvasDrawsNothing) {
  int n = 0;
  gfx_aaline(-10, -5, -3, -20, 100, 100, [&](int, int, int, int) { n++; });
  EXPECT_EQ(n, 0);
}

TEST(RenderPrimitives, BlendFloorsTowardMinusInfinity) {
  // d + floor((c - d) a / 256): 200 + floor(-200 * 128 / 256) = 100; 0 + floor(255 * 1 / 256) = 0.
  EXPECT_EQ(blend_pixel(rgb(200, 0, 10), rgb(0, 255, 9), 128), rgb(100, 127, 9));
  EXPECT_EQ(blend_pixel(rgb(0, 0, 0), rgb(255, 255, 255), 1), rgb(0, 0, 0));
  EXPECT_EQ(blend_pixel(rgb(10, 10, 10), rgb(9, 9, 9), 1), rgb(9, 9, 9));  // floor(-1/256) = -1
  EXPECT_EQ(blend_pixel(rgb(1, 2, 3), rgb(4, 5, 6), 255), rgb(4, 5, 6));
}

TEST(RenderPrimitives, SmoothscaleOfConstantIsConstant) {
  for (uint32_t v : {0u, 1u, 77u, 102u, 204u, 230u, 255u}) {
    Canvas cv(1000, 800);
    cv.clear(rgb(int(v), 255 - int(v), 128));
    std::vector<uint8_t> out(96 * 96 * 3);
    smoothscale_reference(cv, out.data(), 96, 96);
    for (int i = 0; i < 96 * 96; ++i) {
      // The 14-bit truncations darken slightly (77 -> 75), as pygame's SSE smoothscale does.
      ASSERT_LE(out[3 * i], v) << i;
      ASSERT_GE(out[3 * i] + 3, int(v)) << i;
      ASSERT_EQ(out[3 * i], out[0]);
      ASSERT_EQ(out[3 * i + 1], out[1]);
    }
  }
}

TEST(RenderPrimitives, ShrinkAxisReciprocalIsDstOverSrcIn16BitFixedPoint) {
  ShrinkAxis x(1000, 96), y(800, 96);
  EXPECT_EQ(x.recip, 6291);
  EXPECT_EQ(y.recip, 7864);
}

TEST(RenderPrimitives, ShrinkAxisOutputsStartOnTheFirstSampleAndEndOnTheLast) {
  ShrinkAxis x(1000, 96), y(800, 96);
  EXPECT_EQ(x.last.back(), 999);  // exactly n_dst outputs, the last one on the last sample
  EXPECT_LE(y.last.back(), 799);
  EXPECT_EQ(x.full0[0], 0);
}

TEST(RenderPrimitives, RotateRadQuarterTurnsAreExact) {
  double ox, oy;
  Rotation(M_PI / 2).apply(3, 4, ox, oy);
  EXPECT_EQ(ox, -4);
  EXPECT_EQ(oy, 3);
  Rotation(-M_PI / 2).apply(3, 4, ox, oy);
  EXPECT_EQ(ox, 4);
  EXPECT_EQ(oy, -3);
  Rotation(2 * M_PI).apply(3, 4, ox, oy);
  EXPECT_EQ(ox, 3);
  EXPECT_EQ(oy, 4);
}

TEST(RenderPrimitives, RotateRadOfOtherAnglesIsCosAndSin) {
  double ox, oy;
  Rotation r(0.3);
  r.apply(1, 0, ox, oy);
  EXPECT_EQ(ox, std::cos(0.3));
  EXPECT_EQ(oy, std::sin(0.3));
}

TEST(RenderPrimitives, GfxCoordTruncatesTowardZeroAndWrapsToSint16) {
  EXPECT_EQ(gfx_coord(-0.9), 0);
  EXPECT_EQ(gfx_coord(12.99), 12);
  EXPECT_EQ(gfx_coord(65536.0 + 5.5), 5);  // Sint16 wrap
  EXPECT_EQ(gfx_coord(32768.0), -32768);
}

TEST(RenderPrimitives, PgCoordTruncatesTowardZero) { EXPECT_EQ(pg_coord(-3.7), -3); }

TEST(RenderPrimitives, ScoreStringIsZeroPaddedToFourCharactersIncludingTheSign) {
  EXPECT_EQ(score_string(0.0), "0000");
  EXPECT_EQ(score_string(-0.1), "-000");
  EXPECT_EQ(score_string(6.2696), "0006");
  EXPECT_EQ(score_string(-5.7), "-006");
  EXPECT_EQ(score_string(-100.4), "-100");
}

TEST(RenderPrimitives, ScoreStringRoundsHalfToEven) {
  EXPECT_EQ(score_string(2.5), "0002");  // half to even
  EXPECT_EQ(score_string(3.5), "0004");
}

TEST(RenderPrimitives, ScoreStringKeepsEveryDigitOfLongerScores) { EXPECT_EQ(score_string(12345.2), "12345"); }

}  // namespace
}  // namespace car_racing
