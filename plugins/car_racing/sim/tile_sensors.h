// Tile contacts without Box2D's broad phase (docs/car_racing.md §8, §10.6). The tiles are sensors:
// Box2D's only job with them is to report, at the start of each step, which car fixtures began or
// stopped touching which tile, where "touching" is b2TestOverlap of the two shapes at the bodies'
// current transforms. This does the same with a uniform grid over the tiles instead of ~300
// fixtures in Box2D's tree (whose creation was ~40 % of a reset): a fixture's candidates are the
// tiles whose AABB comes within b2_aabbExtension of its own (Box2D keeps a contact for every
// pair whose fattened AABBs overlap, so every touching pair is among them), and touching is the
// same b2TestOverlap call Box2D makes for sensors. SimOptions::box2d_solver keeps Box2D's own
// contacts as the oracle.
#pragma once
#include <box2d/box2d.h>

#include <cstdint>
#include <span>
#include <vector>

namespace car_racing {

class TileSensors {
 public:
  // One entry per tile: its shape in world coordinates (the road body sits at the origin).
  void build(std::span<const b2PolygonShape> tiles);
  void clear();

  // The fixtures of the car, each checked against the tiles; the index is the caller's.
  void set_fixture_count(int n) { touching_.assign(static_cast<std::size_t>(n), {}); }

  // Fixture `f` (shape at transform xf) against the tiles: calls event(tile, begin) for every
  // tile it began (true) or stopped (false) touching since its last update, stops first.
  template <class Event>
  void update(int f, const b2Shape& shape, const b2Transform& xf, Event&& event) {
    std::vector<int>& was = touching_[static_cast<std::size_t>(f)];
    now_.clear();
    find_touching(shape, xf, now_);
    for (int t : was)
      if (!contains(now_, t)) event(t, false);
    for (int t : now_)
      if (!contains(was, t)) event(t, true);
    was.swap(now_);
  }

 private:
  static bool contains(const std::vector<int>& v, int t) {
    for (int x : v)
      if (x == t) return true;
    return false;
  }
  void find_touching(const b2Shape& shape, const b2Transform& xf, std::vector<int>& out);

  const b2PolygonShape* tiles_ = nullptr;
  std::vector<b2AABB> aabbs_;
  // The grid: cells of CELL metres from (x0_, y0_); cell c holds items_[start_[c] .. start_[c + 1]).
  float x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, items_;
  std::vector<uint32_t> stamp_;  // per tile: the query that last saw it (de-duplication)
  uint32_t query_ = 0;
  std::vector<std::vector<int>> touching_;  // per fixture: the tiles it touches, as last updated
  std::vector<int> now_;
};

}  // namespace car_racing
