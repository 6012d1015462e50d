#include "sim/track.h"

#include <algorithm>
#include <cmath>

#include "constants.h"

namespace car_racing {
namespace {

constexpr double PI = M_PI;

// np.sign for doubles (the kerb code runs numpy's sign on Python floats).
double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

struct Checkpoint {
  double alpha, x, y;
};

}  // namespace

int Track::kerb_count() const {
  int n = 0;
  for (uint8_t b : border) n += b ? 1 : 0;
  return n;
}

bool create_track_attempt(NumpyRng& rng, Track& out, std::vector<TrackPoint>& track) {
  std::array<Checkpoint, CHECKPOINTS> checkpoints;
  double start_alpha = 0;
  for (int c = 0; c < CHECKPOINTS; ++c) {
    // Both values are drawn even where they are overwritten below (c = 0 and c = 11).
    const double noise = rng.uniform(0, 2 * PI * 1 / CHECKPOINTS);
    double alpha = 2 * PI * c / CHECKPOINTS + noise;
    double rad = rng.uniform(TRACK_RAD / 3, TRACK_RAD);
    if (c == 0) {
      alpha = 0;
      rad = 1.5 * TRACK_RAD;
    }
    if (c == CHECKPOINTS - 1) {
      alpha = 2 * PI * c / CHECKPOINTS;
      start_alpha = 2 * PI * (-0.5) / CHECKPOINTS;
      rad = 1.5 * TRACK_RAD;
    }
    checkpoints[c] = {alpha, rad * std::cos(alpha), rad * std::sin(alpha)};
  }

  double x = 1.5 * TRACK_RAD, y = 0, beta = 0;
  int dest_i = 0, laps = 0, no_freeze = 2500;
  bool visited_other_side = false;
  track.clear();
  while (true) {
    double alpha = std::atan2(y, x);
    if (visited_other_side && alpha > 0) {
      laps += 1;
      visited_other_side = false;
    }
    if (alpha < 0) {
      visited_other_side = true;
      alpha += 2 * PI;
    }
    double dest_x, dest_y;
    while (true) {
      bool failed = true;
      while (true) {
        const Checkpoint& cp = checkpoints[dest_i % CHECKPOINTS];
        dest_x = cp.x;
        dest_y = cp.y;
        if (alpha <= cp.alpha) {
          failed = false;
          break;
        }
        dest_i += 1;
        if (dest_i % CHECKPOINTS == 0) break;
      }
      if (!failed) break;
      alpha -= 2 * PI;
    }
    const double r1x = std::cos(beta), r1y = std::sin(beta);
    const double p1x = -r1y, p1y = r1x;
    const double dest_dx = dest_x - x, dest_dy = dest_y - y;
    double proj = r1x * dest_dx + r1y * dest_dy;
    while (beta - alpha > 1.5 * PI) beta -= 2 * PI;
    while (beta - alpha < -1.5 * PI) beta += 2 * PI;
    const double prev_beta = beta;
    proj *= SCALE;
    if (proj > 0.3) beta -= std::min(TRACK_TURN_RATE, std::abs(0.001 * proj));
    if (proj < -0.3) beta += std::min(TRACK_TURN_RATE, std::abs(0.001 * proj));
    x += p1x * TRACK_DETAIL_STEP;
    y += p1y * TRACK_DETAIL_STEP;
    track.push_back({alpha, prev_beta * 0.5 + beta * 0.5, x, y});
    if (laps > 4) break;
    no_freeze -= 1;
    if (no_freeze == 0) break;
  }

  // Closed loop i1..i2: scan backwards for the last two passes through start_alpha.
  int i1 = -1, i2 = -1;
  int i = static_cast<int>(track.size());
  while (true) {
    i -= 1;
    if (i == 0) return false;
    const bool pass = track[i].alpha > start_alpha && track[i - 1].alpha <= start_alpha;
    if (pass && i2 == -1) {
      i2 = i;
    } else if (pass && i1 == -1) {
      i1 = i;
      break;
    }
  }
  // Python slice track[i1 : i2 - 1].
  const int n = i2 - 1 - i1;
  if (n <= 0) return false;  // cannot happen for the stream, but keeps the indexing below safe
  auto& pts = out.points;
  pts.assign(track.begin() + i1, track.begin() + i1 + n);

  const double first_perp_x = std::cos(pts[0].beta), first_perp_y = std::sin(pts[0].beta);
  const double gx = first_perp_x * (pts[0].x - pts[n - 1].x);
  const double gy = first_perp_y * (pts[0].y - pts[n - 1].y);
  const double well_glued_together = std::sqrt(gx * gx + gy * gy);
  if (well_glued_together > TRACK_DETAIL_STEP) return false;

  auto at = [&](int k) -> const TrackPoint& { return pts[((k % n) + n) % n]; };
  auto& border = out.border;
  border.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    bool good = true;
    double oneside = 0;
    for (int neg = 0; neg < BORDER_MIN_COUNT; ++neg) {
      const double beta1 = at(k - neg).beta, beta2 = at(k - neg - 1).beta;
      good = good && std::abs(beta1 - beta2) > TRACK_TURN_RATE * 0.2;
      oneside += sign(beta1 - beta2);
    }
    good = good && std::abs(oneside) == BORDER_MIN_COUNT;
    border[k] = good;
  }
  // In place on purpose: early iterations spread into the wrapped end before it is visited.
  for (int k = 0; k < n; ++k)
    for (int neg = 0; neg < BORDER_MIN_COUNT; ++neg) border[((k - neg) % n + n) % n] |= border[k];

  out.tile_quads.resize(n);
  out.kerb_quads.resize(n);
  const double W = TRACK_WIDTH;
  for (int k = 0; k < n; ++k) {
    const TrackPoint& p1 = pts[k];
    const TrackPoint& p2 = at(k - 1);
    const double c1 = std::cos(p1.beta), s1 = std::sin(p1.beta);
    const double c2 = std::cos(p2.beta), s2 = std::sin(p2.beta);
    const std::array<double, 2> l1{p1.x - W * c1, p1.y - W * s1}, r1{p1.x + W * c1, p1.y + W * s1};
    const std::array<double, 2> l2{p2.x - W * c2, p2.y - W * s2}, r2{p2.x + W * c2, p2.y + W * s2};
    out.tile_quads[k] = {l1, r1, r2, l2};
    if (border[k]) {
      const double side = sign(p2.beta - p1.beta);
      const std::array<double, 2> b1l{p1.x + side * W * c1, p1.y + side * W * s1};
      const std::array<double, 2> b1r{p1.x + side * (W + BORDER) * c1, p1.y + side * (W + BORDER) * s1};
      const std::array<double, 2> b2l{p2.x + side * W * c2, p2.y + side * W * s2};
      const std::array<double, 2> b2r{p2.x + side * (W + BORDER) * c2, p2.y + side * (W + BORDER) * s2};
      out.kerb_quads[k] = {b1l, b1r, b2r, b2l};
    } else {
      out.kerb_quads[k] = {};
    }
  }
  return true;
}

void generate_track(NumpyRng& rng, Track& out, std::vector<TrackPoint>& scratch) {
  out.attempts = 0;
  while (true) {
    out.attempts += 1;
    if (create_track_attempt(rng, out, scratch)) return;
  }
}

}  // namespace car_racing
