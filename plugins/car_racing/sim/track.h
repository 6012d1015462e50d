// Track generation of CarRacing-v3 `_create_track` (docs/car_racing.md §6), in double with Python's operation
// order so that the points equal Gymnasium's bit for bit.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "sim/numpy_rng.h"

namespace car_racing {

struct TrackPoint {
  double alpha, beta, x, y;
};

using Quad = std::array<std::array<double, 2>, 4>;

struct Track {
  std::vector<TrackPoint> points;  // env.track, N = points.size()
  std::vector<uint8_t> border;     // kerb flag per tile (after the in-place spread)
  std::vector<Quad> tile_quads;    // [L1, R1, R2, L2] per tile (also the Box2D vertices)
  std::vector<Quad> kerb_quads;    // [K1in, K1out, K2out, K2in]; valid where border[i]
  int attempts = 0;                // how many times _create_track ran
  int kerb_count() const;
};

// One `_create_track` attempt: always draws its 24 doubles; false when Gymnasium would retry.
// On success fills `out` (its vectors are reused, so a reset allocates nothing once warmed up).
bool create_track_attempt(NumpyRng& rng, Track& out, std::vector<TrackPoint>& scratch);

// `while not _create_track(): pass` — retries continue the same RNG stream.
void generate_track(NumpyRng& rng, Track& out, std::vector<TrackPoint>& scratch);

}  // namespace car_racing
