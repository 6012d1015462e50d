// CarRacing-v3 simulation core (docs/car_racing.md §4, §7-§9): one Box2D 2.4.1 world, the track tiles as static
// sensors, Gymnasium's car with its Python-side wheel model, the contact listener, reward and
// termination. No rendering and no framework dependency; `fill_scene` hands the renderer what it
// needs (render/scene.h). Everything Gymnasium computes in double is computed in double here, in
// the same operation order; Box2D values are float as in pybox2d.
//
// Deliberate deviations from a literal transcription, none observable in Gymnasium's outputs:
// - hull and wheel mass data are computed the Box2D 2.3 way (pybox2d's core) and set with
//   SetMassData: pose identical to the reference for the first ~10 steps instead of ~1 (docs/car_racing.md §10.2);
// - the tiles are not Box2D fixtures: TileSensors (sim/tile_sensors.h) reports their contacts
//   (with box2d_solver, the oracle: fixtures of one static body instead of one body each);
// - a wheel's tile set is a contact count (every tile has road_friction 1.0).
// - the car's bodies and joints are stepped by CarSolver (sim/car_solver.h), Box2D's own step
//   for them to the bit, without its fixed-point tail (§10.5).
// Step k's trajectory then matches the reference rewards/tile counts exactly over the recorded 300
// steps; the hull pose drifts by Box2D 2.4's revolute-joint solver (0.27 m @99, 0.85 m @299).
#pragma once
#include <box2d/box2d.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "constants.h"
#include "render/scene.h"
#include "sim/car_solver.h"
#include "sim/numpy_rng.h"
#include "sim/tile_sensors.h"
#include "sim/track.h"

namespace car_racing {

struct SimOptions {
  double lap_complete_percent = 0.95;
  bool domain_randomize = false;
  bool continuous = true;  // informational for the wrapper; both step() and step_discrete() work
  // The registered env is wrapped in TimeLimit(1000); on by default so truncation is testable here.
  bool time_limit = true;
  int max_episode_steps = MAX_EPISODE_STEPS;
  // Step the car with b2World::Step itself instead of CarSolver (sim/car_solver.h): the oracle
  // the solver is tested against; results are bit-identical, only slower.
  bool box2d_solver = false;
  // Whose arithmetic the car solver reproduces (sim/car_solver.h): Box2D 2.4.1's, or 2.3.0's,
  // the core of pybox2d that Gymnasium runs on. 2.3 needs the car solver (box2d_solver is 2.4.1).
  Box2DVersion physics = Box2DVersion::V2_4;
};

// What env.step returns (observation aside); truncated comes from the optional TimeLimit.
struct StepResult {
  double reward = 0;
  bool terminated = false;
  bool truncated = false;
  bool lap_finished = false;  // info["lap_finished"]; meaningful only when terminated
};

// Box2D body read-out (float, as Box2D stores it).
// A skid mark (docs/car_racing.md §12; drawn only in the human / rgb_array views, never in observations).
inline constexpr int MAX_PARTICLES = 30, MAX_PARTICLE_POINTS = 30;
struct SkidParticle {
  std::array<std::array<double, 2>, MAX_PARTICLE_POINTS> poly{};  // world points, drawn as a 2-px polyline
  int count = 0;
  bool grass = false;
  std::array<double, 3> color{};  // (0,0,0) on road, MUD_COLOR (102,102,0) on grass
};

struct BodyState {
  float x = 0, y = 0, angle = 0, vx = 0, vy = 0, angular_velocity = 0;
};

// Everything a trace line needs after a step (the fields of the reference trajectory.json).
struct SimRecord {
  BodyState hull;
  std::array<BodyState, 4> wheels;  // FL, FR, RL, RR
  std::array<double, 4> wheel_omega{}, wheel_phase{};
  std::array<float, 4> joint_angle{};
  int tile_visited_count = 0;
  double reward_accumulated = 0;
  double t = 0;
  int elapsed_steps = 0;
};

// ---------------------------------------------------------------------------------------------
// Privileged `state` observation for experts (float32, STATE_DIM values). Car frame: +forward is
// the hull's local +y (the driving direction), +right its local +x. Units are SI, unscaled.
//   0       vx_forward        m/s    hull velocity along its forward axis
//   1       vy_lateral        m/s    hull velocity along its right axis
//   2       yaw_rate          rad/s  hull angular velocity (Box2D sign: + = counter-clockwise)
//   3..6    omega_fl..rr      rad/s  wheel spin of the Python wheel model (FL, FR, RL, RR)
//   7       steer_angle       rad    front-left revolute joint angle (wheel - hull), in [-0.4, 0.4]
//   8       lateral_offset    m      signed distance from the centre line of the nearest tile,
//                                    + = car is right of it (road half-width is 6.667 m)
//   9       heading_error     rad    hull angle - track direction (beta) of the nearest tile,
//                                    wrapped to [-pi, pi); + = car points left of the track
//   10..29  ahead_k_{right,fwd} m    centre-line points track[nearest + 2(k+1)], k = 0..9, in the
//                                    car frame: (right, forward) pairs
//   30      visited_fraction  1      tile_visited_count / N
//   31..34  on_grass_fl..rr   0/1    1 when the wheel touches no tile (grass friction)
// ---------------------------------------------------------------------------------------------
inline constexpr int STATE_AHEAD_POINTS = 10;
inline constexpr int STATE_AHEAD_STRIDE = 2;
inline constexpr int STATE_DIM = 10 + 2 * STATE_AHEAD_POINTS + 1 + 4;
// Name per index, for printing the layout.
const std::array<std::string_view, STATE_DIM>& state_names();

class CarRacingSim {
 public:
  explicit CarRacingSim(SimOptions opts = {});
  ~CarRacingSim();
  CarRacingSim(const CarRacingSim&) = delete;
  CarRacingSim& operator=(const CarRacingSim&) = delete;

  // reset(seed, options={"randomize": randomize}): reseed when a seed is given (a missing
  // generator is created from OS entropy otherwise), draw DR colours, generate the track, build
  // the car and perform Gymnasium's uncontrolled step(None).
  void reset(std::optional<uint64_t> seed = std::nullopt, bool randomize = true);
  // Same, with a seed of any size as 32-bit words, least significant first.
  void reset_words(std::span<const uint32_t> seed_words, bool randomize = true);

  // Continuous action [steer, gas, brake] (float32 like the action space, widened to double).
  // Not clipped (Gymnasium does not clip either, except gas inside car.gas). Throws
  // std::invalid_argument on NaN/inf.
  StepResult step(float steer, float gas, float brake);
  // Discrete(5): 0 nothing, 1 right, 2 left, 3 gas, 4 brake. Throws std::invalid_argument otherwise.
  StepResult step_discrete(int action);

  // The frame Gymnasium renders inside the last step()/reset(): state after world.Step, HUD score
  // = env.reward before that step's -0.1. scene.road points at the live render list.
  void fill_scene(Scene& scene) const;
  // Skid marks, oldest first (scene.h has no slot for them; the human view reads them here).
  int num_particles() const { return particle_count_; }
  const SkidParticle& particle(int i) const { return particles_[(particle_head_ + i) % MAX_PARTICLES]; }
  void state(std::span<float, STATE_DIM> out) const;

  // Read-outs (body read-outs require a reset first).
  bool has_episode() const { return hull_ != nullptr; }
  const SimOptions& options() const { return opts_; }
  BodyState hull() const;
  SimRecord record() const;
  // Box2D's own bodies: their mass data and fixtures; their pose is current only with box2d_solver.
  const b2Body* hull_b2() const { return hull_; }
  const b2Body* wheel_b2(int i) const { return wheels_[i].body; }
  BodyState wheel_body(int i) const;
  double wheel_omega(int i) const { return wheels_[i].omega; }
  double wheel_phase(int i) const { return wheels_[i].phase; }
  double wheel_gas(int i) const { return wheels_[i].gas; }
  double wheel_steer(int i) const { return wheels_[i].steer; }  // steering target (front wheels)
  double wheel_brake(int i) const { return wheels_[i].brake; }
  float joint_angle(int i) const { return car_.joint_angle(i); }
  // Velocity iterations the last step's solve ran before its fixed point (0 with box2d_solver).
  int last_velocity_iterations() const { return car_.last_velocity_iterations(); }
  bool wheel_on_grass(int i) const { return wheels_[i].tile_contacts == 0; }
  int tile_visited_count() const { return tile_visited_count_; }
  int num_tiles() const { return static_cast<int>(track_.points.size()); }
  bool tile_visited(int i) const { return tiles_[i].visited; }
  const std::array<double, 3>& tile_color(int i) const { return tiles_[i].color; }
  const b2PolygonShape& tile_shape(int i) const { return tile_shapes_[i]; }
  double reward() const { return reward_; }  // env.reward (accumulated)
  double t() const { return t_; }
  int elapsed_steps() const { return elapsed_steps_; }  // step() calls since reset (TimeLimit)
  bool new_lap() const { return new_lap_; }
  const Track& track() const { return track_; }
  int track_attempts() const { return track_.attempts; }
  const std::vector<RoadQuad>& road() const { return road_; }
  const std::array<double, 3>& road_color() const { return road_color_; }
  const std::array<double, 3>& bg_color() const { return bg_color_; }
  const std::array<double, 3>& grass_color() const { return grass_color_; }
  const NumpyRng* rng() const { return rng_ ? &*rng_ : nullptr; }
  int nearest_tile() const { return nearest_; }
  b2World& world() { return world_; }

  // Test-only hooks (not part of Gymnasium's behaviour).
  void debug_translate_car(double dx, double dy);  // move hull and wheels rigidly
  void debug_visit_tile(int i);                    // what a wheel BeginContact does
  void debug_unvisit_tile(int i);

 private:
  enum class Kind : uint8_t { Tile, Wheel };
  struct Tag {
    Kind kind;
    int index;
  };
  struct TileRec {
    Tag tag{Kind::Tile, 0};
    bool visited = false;
    double road_friction = 1.0;
    std::array<double, 3> color{};
  };
  struct Wheel {
    Tag tag{Kind::Wheel, 0};
    b2Body* body = nullptr;
    b2RevoluteJoint* joint = nullptr;
    double gas = 0, brake = 0, steer = 0, phase = 0, omega = 0;
    int tile_contacts = 0;  // |w.tiles|: all tiles have road_friction 1.0, so a count suffices
    // w.skid_particle: serial of the particle (0 = none) plus its length and grass flag, kept here
    // because Python keeps extending a particle even after it was dropped from the list.
    uint64_t skid_serial = 0;
    int skid_len = 0;
    bool skid_grass = false;
    bool skid_start = false;  // w.skid_start is not None
  };
  class Listener;

  void begin_reset();
  void finish_reset();
  void destroy_episode();
  void create_tiles();
  void create_car(double angle, double x, double y);
  void apply_controls(double steer, double gas, double brake);
  void car_step(double dt);
  StepResult physics_step(bool has_action);
  void visit(TileRec& tile);
  void contact(b2Contact* c, bool begin);
  void touch(TileRec& tile, Wheel* wheel, bool begin);  // a tile contact began or ended
  void update_tile_contacts();
  void update_nearest(bool full_search);
  void skid(int wheel, bool grass);
  void solve_car();
  const SolverBody& hull_body() const { return car_.bodies[CarSolver::HULL]; }
  const SolverBody& wheel_solver_body(int k) const { return car_.bodies[1 + k]; }
  b2Body* b2_body(int i) { return i == CarSolver::HULL ? hull_ : wheels_[i - 1].body; }

  SimOptions opts_;
  b2World world_;
  std::unique_ptr<Listener> listener_;
  bool listening_ = false;  // off while destroying bodies (EndContact fires from DestroyBody)
  std::optional<NumpyRng> rng_;

  std::array<double, 3> road_color_{102, 102, 102}, bg_color_{102, 204, 102}, grass_color_{102, 230, 102};
  Track track_;
  std::vector<TrackPoint> track_scratch_;
  std::vector<TileRec> tiles_;
  std::vector<b2PolygonShape> tile_shapes_;  // world coordinates
  TileSensors sensors_;                      // the tile contacts, unless box2d_solver
  // With box2d_solver, all tile sensors are fixtures of this one static body (pybox2d: one body
  // per tile). Sensors never reach the solver, so physics and callbacks are unchanged, and Box2D
  // does not walk ~300 static bodies several times per step (~10% of the step time).
  b2Body* road_body_ = nullptr;
  std::vector<RoadQuad> road_;

  b2Body* hull_ = nullptr;
  std::array<b2Fixture*, 4> hull_fixtures_{};  // creation order POLY1..4
  std::array<Wheel, 4> wheels_{};
  // The car's bodies and joints as the solver steps them; every read-out of the car comes from
  // here. Box2D's bodies follow (SetTransform) so that its contact manager sees the car.
  CarSolver car_;
  float inv_dt0_ = 0.0f;  // b2World::m_inv_dt0 for the solver (the world outlives the car)

  double reward_ = 0, prev_reward_ = 0, hud_score_ = 0, t_ = 0;
  int tile_visited_count_ = 0, elapsed_steps_ = 0;
  bool new_lap_ = false;
  int nearest_ = 0;

  std::array<SkidParticle, MAX_PARTICLES> particles_{};
  std::array<uint64_t, MAX_PARTICLES> particle_serial_{};
  int particle_head_ = 0, particle_count_ = 0;
  uint64_t next_serial_ = 1;
};

}  // namespace car_racing
