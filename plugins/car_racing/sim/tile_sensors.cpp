#include "sim/tile_sensors.h"

#include <algorithm>
#include <cmath>

namespace car_racing {

namespace {

constexpr float CELL = 8.0f;  // metres; a tile is ~3.5 x 13.3 m, a car fixture under 2 m
constexpr float MARGIN = b2_aabbExtension;

bool near(const b2AABB& a, const b2AABB& b) {
  return a.lowerBound.x - MARGIN <= b.upperBound.x && b.lowerBound.x - MARGIN <= a.upperBound.x &&
         a.lowerBound.y - MARGIN <= b.upperBound.y && b.lowerBound.y - MARGIN <= a.upperBound.y;
}

}  // namespace

void TileSensors::clear() {
  tiles_ = nullptr;
  aabbs_.clear();
  start_.clear();
  items_.clear();
  nx_ = ny_ = 0;
  for (auto& t : touching_) t.clear();
}

void TileSensors::build(std::span<const b2PolygonShape> tiles) {
  clear();
  tiles_ = tiles.data();
  const int n = static_cast<int>(tiles.size());
  b2Transform identity;
  identity.SetIdentity();
  aabbs_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) tiles[i].ComputeAABB(&aabbs_[i], identity, 0);
  if (n == 0) return;
  b2AABB all = aabbs_[0];
  for (int i = 1; i < n; ++i)
    all = b2AABB{b2Min(all.lowerBound, aabbs_[i].lowerBound), b2Max(all.upperBound, aabbs_[i].upperBound)};
  x0_ = all.lowerBound.x - MARGIN;
  y0_ = all.lowerBound.y - MARGIN;
  nx_ = static_cast<int>((all.upperBound.x + MARGIN - x0_) / CELL) + 1;
  ny_ = static_cast<int>((all.upperBound.y + MARGIN - y0_) / CELL) + 1;
  // Each tile goes into every cell its margin-grown AABB touches: counts, prefix sums, fill.
  auto cells = [&](const b2AABB& a, auto&& fn) {
    const int cx0 = std::max(0, static_cast<int>((a.lowerBound.x - MARGIN - x0_) / CELL));
    const int cy0 = std::max(0, static_cast<int>((a.lowerBound.y - MARGIN - y0_) / CELL));
    const int cx1 = std::min(nx_ - 1, static_cast<int>((a.upperBound.x + MARGIN - x0_) / CELL));
    const int cy1 = std::min(ny_ - 1, static_cast<int>((a.upperBound.y + MARGIN - y0_) / CELL));
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) fn(cy * nx_ + cx);
  };
  start_.assign(static_cast<std::size_t>(nx_ * ny_ + 1), 0);
  for (int i = 0; i < n; ++i) cells(aabbs_[i], [&](int c) { start_[c + 1] += 1; });
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(static_cast<std::size_t>(start_.back()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i) cells(aabbs_[i], [&](int c) { items_[fill[c]++] = i; });
  stamp_.assign(static_cast<std::size_t>(n), 0);
  query_ = 0;
}

void TileSensors::find_touching(const b2Shape& shape, const b2Transform& xf, std::vector<int>& out) {
  if (nx_ == 0) return;
  b2AABB box;
  shape.ComputeAABB(&box, xf, 0);
  // Outside the grid (or not finite): no tile is near.
  const float fx0 = (box.lowerBound.x - x0_) / CELL, fy0 = (box.lowerBound.y - y0_) / CELL;
  const float fx1 = (box.upperBound.x - x0_) / CELL, fy1 = (box.upperBound.y - y0_) / CELL;
  if (!(fx1 >= 0 && fy1 >= 0 && fx0 < static_cast<float>(nx_) && fy0 < static_cast<float>(ny_))) return;
  const int cx0 = static_cast<int>(std::max(fx0, 0.0f)), cy0 = static_cast<int>(std::max(fy0, 0.0f));
  const int cx1 = static_cast<int>(std::min(fx1, static_cast<float>(nx_ - 1)));
  const int cy1 = static_cast<int>(std::min(fy1, static_cast<float>(ny_ - 1)));
  if (++query_ == 0) {  // the stamps wrapped: forget them
    std::fill(stamp_.begin(), stamp_.end(), 0);
    query_ = 1;
  }
  b2Transform identity;
  identity.SetIdentity();
  for (int cy = cy0; cy <= cy1; ++cy)
    for (int cx = cx0; cx <= cx1; ++cx) {
      const int c = cy * nx_ + cx;
      for (int k = start_[c]; k < start_[c + 1]; ++k) {
        const int t = items_[k];
        if (stamp_[t] == query_) continue;
        stamp_[t] = query_;
        if (near(box, aabbs_[t]) && b2TestOverlap(&shape, 0, &tiles_[t], 0, xf, identity)) out.push_back(t);
      }
    }
}

}  // namespace car_racing
