#include "sim/car_racing_sim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "constants.h"

namespace car_racing {
namespace {

constexpr double DT = 1.0 / FPS;
constexpr std::array<double, 3> KERB_WHITE{255, 255, 255}, KERB_RED{255, 0, 0};

double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

b2PolygonShape polygon(const auto& units) {
  std::array<b2Vec2, 8> v;
  int n = 0;
  for (const auto& p : units) v[n++] = b2Vec2(static_cast<float>(p[0] * SIZE), static_cast<float>(p[1] * SIZE));
  b2PolygonShape shape;
  shape.Set(v.data(), n);
  return shape;
}

// Box2D 2.3's b2PolygonShape::ComputeMass (reference point = vertex average; 2.4 uses vertex 0).
// pybox2d runs the 2.3 core, so this reproduces its masses and inertias to the last bit.
b2MassData mass_23(const b2PolygonShape& s, float density) {
  b2Vec2 center(0.0f, 0.0f);
  float area = 0.0f, I = 0.0f;
  b2Vec2 ref(0.0f, 0.0f);
  for (int i = 0; i < s.m_count; ++i) ref += s.m_vertices[i];
  ref *= 1.0f / static_cast<float>(s.m_count);
  const float k_inv3 = 1.0f / 3.0f;
  for (int i = 0; i < s.m_count; ++i) {
    const b2Vec2 e1 = s.m_vertices[i] - ref;
    const b2Vec2 e2 = i + 1 < s.m_count ? s.m_vertices[i + 1] - ref : s.m_vertices[0] - ref;
    const float D = b2Cross(e1, e2);
    const float triangleArea = 0.5f * D;
    area += triangleArea;
    center += triangleArea * k_inv3 * (e1 + e2);
    const float ex1 = e1.x, ey1 = e1.y, ex2 = e2.x, ey2 = e2.y;
    const float intx2 = ex1 * ex1 + ex2 * ex1 + ex2 * ex2;
    const float inty2 = ey1 * ey1 + ey2 * ey1 + ey2 * ey2;
    I += (0.25f * k_inv3 * D) * (intx2 + inty2);
  }
  b2MassData md;
  md.mass = density * area;
  center *= 1.0f / area;
  md.center = center + ref;
  md.I = density * I;
  md.I += md.mass * (b2Dot(md.center, md.center) - b2Dot(center, center));
  return md;
}

// Box2D 2.3's b2Body::ResetMassData over the fixture list (newest first), with mass_23. Returns
// what it passed to SetMassData.
b2MassData set_mass_23(b2Body* body) {
  float mass = 0.0f, I = 0.0f;
  b2Vec2 local_center(0.0f, 0.0f);
  for (b2Fixture* f = body->GetFixtureList(); f; f = f->GetNext()) {
    if (f->GetDensity() == 0.0f) continue;
    const b2MassData md = mass_23(*static_cast<const b2PolygonShape*>(f->GetShape()), f->GetDensity());
    mass += md.mass;
    local_center += md.mass * md.center;
    I += md.I;
  }
  const float inv_mass = 1.0f / mass;
  local_center *= inv_mass;
  // SetMassData computes m_I = I - mass * dot(center, center) exactly like ResetMassData.
  b2MassData md;
  md.mass = mass;
  md.center = local_center;
  md.I = I;
  body->SetMassData(&md);
  return md;
}

// The solver's copy of a body Box2D has just created or stepped.
void pull(SolverBody& s, const b2Body* b) {
  s.c = b->GetWorldCenter();
  s.a = b->GetAngle();
  s.v = b->GetLinearVelocity();
  s.w = b->GetAngularVelocity();
  s.xf = b->GetTransform();
  s.awake = b->IsAwake();
}

double wrap_pi(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}

}  // namespace

const std::array<std::string_view, STATE_DIM>& state_names() {
  static const std::array<std::string_view, STATE_DIM> names = {
      "vx_forward",       "vy_lateral",  "yaw_rate",       "omega_fl",      "omega_fr",     "omega_rl",
      "omega_rr",         "steer_angle", "lateral_offset", "heading_error", "ahead0_right", "ahead0_fwd",
      "ahead1_right",     "ahead1_fwd",  "ahead2_right",   "ahead2_fwd",    "ahead3_right", "ahead3_fwd",
      "ahead4_right",     "ahead4_fwd",  "ahead5_right",   "ahead5_fwd",    "ahead6_right", "ahead6_fwd",
      "ahead7_right",     "ahead7_fwd",  "ahead8_right",   "ahead8_fwd",    "ahead9_right", "ahead9_fwd",
      "visited_fraction", "on_grass_fl", "on_grass_fr",    "on_grass_rl",   "on_grass_rr"};
  return names;
}

class CarRacingSim::Listener : public b2ContactListener {
 public:
  explicit Listener(CarRacingSim* sim) : sim_(sim) {}
  void BeginContact(b2Contact* c) override { sim_->contact(c, true); }
  void EndContact(b2Contact* c) override { sim_->contact(c, false); }

 private:
  CarRacingSim* sim_;
};

CarRacingSim::CarRacingSim(SimOptions opts)
    : opts_(opts), world_(b2Vec2(0.0f, 0.0f)), listener_(std::make_unique<Listener>(this)) {
  if (opts_.box2d_solver && opts_.physics != Box2DVersion::V2_4)
    throw std::invalid_argument("CarRacingSim: box2d_solver steps with Box2D 2.4.1; physics 2.3 needs the car solver");
  world_.SetContactListener(listener_.get());
  tiles_.reserve(1024);
  tile_shapes_.reserve(1024);
  road_.reserve(2048);
  track_scratch_.reserve(2600);
  // Gymnasium's constructor draws one DR colour set from an OS-entropy generator.
  if (opts_.domain_randomize) {
    rng_.emplace(NumpyRng::from_os_entropy());
    begin_reset();  // only the colour draw matters here; no bodies exist yet
  }
}

CarRacingSim::~CarRacingSim() {
  listening_ = false;
  world_.SetContactListener(nullptr);
}

void CarRacingSim::contact(b2Contact* c, bool begin) {
  if (!listening_) return;
  auto* ua = reinterpret_cast<Tag*>(c->GetFixtureA()->GetUserData().pointer);
  auto* ub = reinterpret_cast<Tag*>(c->GetFixtureB()->GetUserData().pointer);
  Tag* tile_tag = nullptr;
  Tag* other = nullptr;
  if (ua && ua->kind == Kind::Tile) tile_tag = ua, other = ub;
  if (ub && ub->kind == Kind::Tile) tile_tag = ub, other = ua;
  if (!tile_tag) return;
  touch(tiles_[tile_tag->index], other && other->kind == Kind::Wheel ? &wheels_[other->index] : nullptr, begin);
}

void CarRacingSim::touch(TileRec& tile, Wheel* wheel, bool begin) {
  // Gymnasium recolours in place on begin and end, for the hull too: touched tiles lose their shade.
  tile.color = road_color_;
  if (!wheel) return;
  Wheel& w = *wheel;
  if (begin) {
    w.tile_contacts += 1;
    if (!tile.visited) visit(tile);
  } else {
    w.tile_contacts -= 1;
  }
}

void CarRacingSim::visit(TileRec& tile) {
  tile.visited = true;
  const double n = static_cast<double>(track_.points.size());
  reward_ += 1000.0 / n;
  tile_visited_count_ += 1;
  if (tile.tag.index == 0 && tile_visited_count_ / n > opts_.lap_complete_percent) new_lap_ = true;
}

void CarRacingSim::destroy_episode() {
  listening_ = false;
  if (road_body_) world_.DestroyBody(road_body_);
  road_body_ = nullptr;
  tiles_.clear();
  tile_shapes_.clear();
  sensors_.clear();
  road_.clear();
  if (hull_) {
    world_.DestroyBody(hull_);
    for (Wheel& w : wheels_) world_.DestroyBody(w.body);
    hull_ = nullptr;
  }
}

// Steps 2-4 of Gymnasium's reset (before the track).
void CarRacingSim::begin_reset() {
  if (!opts_.domain_randomize) return;
  // randomize=false keeps the previous colours (and draws nothing).
  for (double& c : road_color_) c = rng_->uniform(0, 210);
  for (double& c : bg_color_) c = rng_->uniform(0, 210);
  grass_color_ = bg_color_;
  const int64_t idx = rng_->integers(3);
  grass_color_[idx] += 20;
}

void CarRacingSim::reset(std::optional<uint64_t> seed, bool randomize) {
  if (seed) {
    // SeedSequence entropy words, least significant first, without a heap vector.
    const std::array<uint32_t, 2> words{static_cast<uint32_t>(*seed), static_cast<uint32_t>(*seed >> 32)};
    reset_words(std::span<const uint32_t>(words.data(), words[1] != 0 ? 2 : 1), randomize);
    return;
  }
  if (!rng_) rng_.emplace(NumpyRng::from_os_entropy());
  destroy_episode();
  if (randomize) begin_reset();
  finish_reset();
}

void CarRacingSim::reset_words(std::span<const uint32_t> seed_words, bool randomize) {
  rng_.emplace(seed_words);
  destroy_episode();
  if (randomize) begin_reset();
  finish_reset();
}

void CarRacingSim::finish_reset() {
  reward_ = prev_reward_ = hud_score_ = 0;
  tile_visited_count_ = 0;
  t_ = 0;
  new_lap_ = false;
  elapsed_steps_ = 0;
  particle_count_ = 0;  // particles belong to the (new) Car
  particle_head_ = static_cast<int>(next_serial_ % MAX_PARTICLES);
  generate_track(*rng_, track_, track_scratch_);
  create_tiles();
  const TrackPoint& p0 = track_.points[0];
  create_car(p0.beta, p0.x, p0.y);
  // Box2D's broad phase keeps every new proxy in its move buffer until a step pairs it. The world
  // is only stepped with box2d_solver, so flush the buffer here (the car's own fixtures never
  // pair: joints and filters exclude it); otherwise it grows by 8 proxies an episode and every
  // DestroyBody searches it.
  if (!opts_.box2d_solver) world_.Step(0.0f, 0, 0);
  update_nearest(true);
  listening_ = true;
  physics_step(false);
}

void CarRacingSim::create_tiles() {
  const int n = static_cast<int>(track_.points.size());
  // Sized before any address is taken: fixture user data and render-list colours point into it.
  tiles_.resize(n);
  tile_shapes_.resize(n);
  b2BodyDef bd;  // static, at the origin
  if (opts_.box2d_solver) road_body_ = world_.CreateBody(&bd);
  for (int i = 0; i < n; ++i) {
    TileRec& tile = tiles_[i];
    tile.tag = {Kind::Tile, i};
    tile.visited = false;
    tile.road_friction = 1.0;
    const double c = 0.01 * (i % 3) * 255;
    for (int k = 0; k < 3; ++k) tile.color[k] = road_color_[k] + c;
    std::array<b2Vec2, 4> v;
    for (int k = 0; k < 4; ++k)
      v[k] = b2Vec2(static_cast<float>(track_.tile_quads[i][k][0]), static_cast<float>(track_.tile_quads[i][k][1]));
    b2PolygonShape& shape = tile_shapes_[i];
    shape.Set(v.data(), 4);
    if (road_body_) {
      b2FixtureDef fd;
      fd.shape = &shape;
      fd.isSensor = true;
      fd.userData.pointer = reinterpret_cast<uintptr_t>(&tile.tag);
      road_body_->CreateFixture(&fd);
    }
    road_.push_back({track_.tile_quads[i], &tile.color});
    if (track_.border[i]) road_.push_back({track_.kerb_quads[i], i % 2 == 0 ? &KERB_WHITE : &KERB_RED});
  }
  if (!road_body_) {
    sensors_.build(tile_shapes_);
    sensors_.set_fixture_count(8);  // the hull's four, then the wheels'
  }
}

// What b2World::Step does first (b2ContactManager::Collide): every fixture of an awake body
// against the tiles at the current poses. A sleeping body's contacts are not updated.
void CarRacingSim::update_tile_contacts() {
  for (int f = 0; f < 8; ++f) {
    const int body = f < 4 ? CarSolver::HULL : f - 3;
    const SolverBody& b = car_.bodies[body];
    if (!b.awake) continue;
    const b2Fixture* fixture = f < 4 ? hull_fixtures_[f] : wheels_[f - 4].body->GetFixtureList();
    Wheel* wheel = f < 4 ? nullptr : &wheels_[f - 4];
    sensors_.update(f, *fixture->GetShape(), b.xf, [&](int tile, bool begin) { touch(tiles_[tile], wheel, begin); });
  }
}

void CarRacingSim::create_car(double angle, double x, double y) {
  b2BodyDef hd;
  hd.type = b2_dynamicBody;
  hd.position = b2Vec2(static_cast<float>(x), static_cast<float>(y));
  hd.angle = static_cast<float>(angle);
  hull_ = world_.CreateBody(&hd);
  const b2PolygonShape hull_shapes[4] = {polygon(HULL_POLY1), polygon(HULL_POLY2), polygon(HULL_POLY3),
                                         polygon(HULL_POLY4)};
  for (int k = 0; k < 4; ++k) {
    b2FixtureDef fd;
    fd.shape = &hull_shapes[k];
    fd.density = 1.0f;
    hull_fixtures_[k] = hull_->CreateFixture(&fd);
  }
  car_ = CarSolver{};
  car_.version = opts_.physics;
  CarSolver::set_mass(car_.bodies[CarSolver::HULL], set_mass_23(hull_));
  pull(car_.bodies[CarSolver::HULL], hull_);

  const b2PolygonShape wheel_shape = polygon(WHEEL_POLY);
  for (int k = 0; k < 4; ++k) {
    Wheel& w = wheels_[k];
    w = Wheel{};
    w.tag = {Kind::Wheel, k};
    const double wx = WHEELPOS[k][0], wy = WHEELPOS[k][1];
    b2BodyDef wd;
    wd.type = b2_dynamicBody;
    // Quirk copied on purpose: the offset is not rotated by the start angle (docs/car_racing.md §7).
    wd.position = b2Vec2(static_cast<float>(x + wx * SIZE), static_cast<float>(y + wy * SIZE));
    wd.angle = static_cast<float>(angle);
    w.body = world_.CreateBody(&wd);
    b2FixtureDef fd;
    fd.shape = &wheel_shape;
    fd.density = 0.1f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x001;
    fd.restitution = 0.0f;
    fd.userData.pointer = reinterpret_cast<uintptr_t>(&w.tag);
    w.body->CreateFixture(&fd);
    SolverBody& sb = car_.bodies[1 + k];
    CarSolver::set_mass(sb, set_mass_23(w.body));
    pull(sb, w.body);

    b2RevoluteJointDef jd;
    jd.bodyA = hull_;
    jd.bodyB = w.body;
    jd.localAnchorA = b2Vec2(static_cast<float>(wx * SIZE), static_cast<float>(wy * SIZE));
    jd.localAnchorB = b2Vec2(0.0f, 0.0f);
    jd.enableMotor = true;
    jd.enableLimit = true;
    jd.maxMotorTorque = static_cast<float>(180 * 900 * SIZE * SIZE);
    jd.motorSpeed = 0.0f;
    jd.lowerAngle = -0.4f;
    jd.upperAngle = +0.4f;
    w.joint = static_cast<b2RevoluteJoint*>(world_.CreateJoint(&jd));
    SolverJoint& sj = car_.joints[k];
    sj.body_b = 1 + k;
    sj.local_anchor_a = jd.localAnchorA;
    sj.local_anchor_b = jd.localAnchorB;
    sj.reference_angle = jd.referenceAngle;
    sj.lower_angle = jd.lowerAngle;
    sj.upper_angle = jd.upperAngle;
    sj.max_motor_torque = jd.maxMotorTorque;
    sj.motor_speed = jd.motorSpeed;
  }
}

void CarRacingSim::apply_controls(double steer, double gas, double brake) {
  wheels_[0].steer = steer;
  wheels_[1].steer = steer;
  gas = std::min(std::max(gas, 0.0), 1.0);
  for (int k = 2; k < 4; ++k) {
    double diff = gas - wheels_[k].gas;
    if (diff > 0.1) diff = 0.1;  // gas ramps up by at most 0.1 per step, drops instantly
    wheels_[k].gas += diff;
  }
  for (Wheel& w : wheels_) w.brake = brake;
}

void CarRacingSim::car_step(double dt) {
  const double wheel_rad = 1.0 * WHEEL_R * SIZE;
  const double tyre_k = 205000 * SIZE * SIZE;
  for (int k = 0; k < 4; ++k) {
    Wheel& w = wheels_[k];
    SolverBody& body = car_.bodies[1 + k];
    const double angle = car_.joint_angle(k);
    const double dir = sign(w.steer - angle);
    const double val = std::abs(w.steer - angle);
    const auto motor_speed = static_cast<float>(dir * std::min(50.0 * val, 3.0));
    if (opts_.box2d_solver)
      w.joint->SetMotorSpeed(motor_speed);
    else
      car_.set_motor_speed(k, motor_speed);

    double friction_limit = FRICTION_LIMIT * 0.6;
    if (w.tile_contacts > 0) friction_limit = std::max(friction_limit, FRICTION_LIMIT * 1.0);

    const b2Vec2 forw = b2Mul(body.xf.q, b2Vec2(0.0f, 1.0f));  // b2Body::GetWorldVector
    const b2Vec2 side = b2Mul(body.xf.q, b2Vec2(1.0f, 0.0f));
    const b2Vec2 v = body.v;
    const double vf = static_cast<double>(forw.x) * v.x + static_cast<double>(forw.y) * v.y;
    const double vs = static_cast<double>(side.x) * v.x + static_cast<double>(side.y) * v.y;

    w.omega += dt * ENGINE_POWER * w.gas / WHEEL_MOMENT_OF_INERTIA / (std::abs(w.omega) + 5.0);
    if (w.brake >= 0.9) {
      w.omega = 0;
    } else if (w.brake > 0) {
      const double brake_dir = -sign(w.omega);
      double bval = 15 * w.brake;
      if (std::abs(bval) > std::abs(w.omega)) bval = std::abs(w.omega);
      w.omega += brake_dir * bval;
    }
    w.phase += w.omega * dt;

    const double vr = w.omega * wheel_rad;
    double f_force = -vf + vr;
    double p_force = -vs;
    f_force *= tyre_k;
    p_force *= tyre_k;
    double force = std::sqrt(f_force * f_force + p_force * p_force);
    if (std::abs(force) > 2.0 * friction_limit) {
      skid(k, w.tile_contacts == 0);
    } else {
      w.skid_start = false;
      w.skid_serial = 0;
    }
    if (std::abs(force) > friction_limit) {
      f_force /= force;
      p_force /= force;
      force = friction_limit;
      f_force *= force;
      p_force *= force;
    }
    w.omega -= dt * f_force * wheel_rad / WHEEL_MOMENT_OF_INERTIA;
    const b2Vec2 f(static_cast<float>(p_force * side.x + f_force * forw.x),
                   static_cast<float>(p_force * side.y + f_force * forw.y));
    if (opts_.box2d_solver)
      w.body->ApplyForceToCenter(f, true);
    else
      body.apply_force_to_center(f, car_.version);
  }
}

// b2World::Step(1/FPS, 6 * 30, 2 * 30), as Gymnasium calls it.
void CarRacingSim::solve_car() {
  constexpr int velocity_iterations = 6 * 30, position_iterations = 2 * 30;
  if (opts_.box2d_solver) {
    world_.Step(static_cast<float>(DT), velocity_iterations, position_iterations);
    for (int i = 0; i < 5; ++i) pull(car_.bodies[i], b2_body(i));
    return;
  }
  // Box2D's Step updates the contacts before it solves, at the poses of the previous step.
  update_tile_contacts();
  car_.step(static_cast<float>(DT), velocity_iterations, position_iterations, inv_dt0_);
}

void CarRacingSim::skid(int k, bool grass) {
  Wheel& w = wheels_[k];
  const b2Vec2 pos = wheel_solver_body(k).xf.p;
  if (w.skid_serial != 0 && w.skid_grass == grass && w.skid_len < MAX_PARTICLE_POINTS) {
    const int slot = static_cast<int>(w.skid_serial % MAX_PARTICLES);
    if (particle_serial_[slot] == w.skid_serial) {
      SkidParticle& p = particles_[slot];
      p.poly[p.count++] = {pos.x, pos.y};
    }
    w.skid_len += 1;
  } else if (!w.skid_start) {
    w.skid_start = true;
  } else {
    // pybox2d's skid_start is a live reference to the wheel position: both points are "now".
    if (particle_count_ == MAX_PARTICLES) {
      particle_head_ = (particle_head_ + 1) % MAX_PARTICLES;
      particle_count_ -= 1;
    }
    const uint64_t serial = next_serial_++;
    const int slot = static_cast<int>(serial % MAX_PARTICLES);
    // Slots are used round-robin, so the new slot is always the one just freed or unused.
    particle_serial_[slot] = serial;
    SkidParticle& p = particles_[slot];
    p.count = 2;
    p.poly[0] = p.poly[1] = {pos.x, pos.y};
    p.grass = grass;
    p.color = grass ? std::array<double, 3>{102, 102, 0} : std::array<double, 3>{0, 0, 0};
    particle_count_ += 1;
    w.skid_serial = serial;
    w.skid_len = 2;
    w.skid_grass = grass;
    w.skid_start = false;
  }
}

StepResult CarRacingSim::physics_step(bool has_action) {
  car_step(DT);
  solve_car();
  t_ += 1.0 / FPS;
  hud_score_ = reward_;  // the frame is rendered here, before this step's -0.1
  update_nearest(false);

  StepResult r;
  if (!has_action) return r;
  reward_ -= 0.1;
  r.reward = reward_ - prev_reward_;
  prev_reward_ = reward_;
  if (tile_visited_count_ == num_tiles() || new_lap_) {
    r.terminated = true;
    r.lap_finished = true;
  }
  const b2Vec2 p = hull_body().xf.p;
  if (std::abs(static_cast<double>(p.x)) > PLAYFIELD || std::abs(static_cast<double>(p.y)) > PLAYFIELD) {
    r.terminated = true;
    r.lap_finished = false;
    r.reward = -100;
  }
  elapsed_steps_ += 1;
  if (opts_.time_limit && elapsed_steps_ >= opts_.max_episode_steps) r.truncated = true;
  return r;
}

StepResult CarRacingSim::step(float steer, float gas, float brake) {
  if (!hull_) throw std::logic_error("CarRacingSim::step called before reset");
  if (!std::isfinite(steer) || !std::isfinite(gas) || !std::isfinite(brake))
    throw std::invalid_argument("CarRacing action must be finite, got [" + std::to_string(steer) + ", " +
                                std::to_string(gas) + ", " + std::to_string(brake) + "]");
  apply_controls(-static_cast<double>(steer), static_cast<double>(gas), static_cast<double>(brake));
  return physics_step(true);
}

StepResult CarRacingSim::step_discrete(int a) {
  if (!hull_) throw std::logic_error("CarRacingSim::step_discrete called before reset");
  if (a < 0 || a > 4)
    throw std::invalid_argument("CarRacing discrete action must be in {0,1,2,3,4}, got " + std::to_string(a));
  apply_controls(-0.6 * (a == 1) + 0.6 * (a == 2), 0.2 * (a == 3), 0.8 * (a == 4));
  return physics_step(true);
}

BodyState CarRacingSim::hull() const {
  BodyState s;
  const SolverBody& b = hull_body();
  s = {b.xf.p.x, b.xf.p.y, b.a, b.v.x, b.v.y, b.w};
  return s;
}

SimRecord CarRacingSim::record() const {
  if (!hull_) throw std::logic_error("CarRacingSim::record called before reset");
  SimRecord r;
  r.hull = hull();
  for (int k = 0; k < 4; ++k) {
    r.wheels[k] = wheel_body(k);
    r.wheel_omega[k] = wheels_[k].omega;
    r.wheel_phase[k] = wheels_[k].phase;
    r.joint_angle[k] = car_.joint_angle(k);
  }
  r.tile_visited_count = tile_visited_count_;
  r.reward_accumulated = reward_;
  r.t = t_;
  r.elapsed_steps = elapsed_steps_;
  return r;
}

BodyState CarRacingSim::wheel_body(int i) const {
  const SolverBody& b = wheel_solver_body(i);
  return {b.xf.p.x, b.xf.p.y, b.a, b.v.x, b.v.y, b.w};
}

namespace {
Transform2f to_tf(const b2Transform& xf) { return {xf.p.x, xf.p.y, xf.q.s, xf.q.c}; }
FixturePoly to_poly(const b2Fixture* f) {
  const auto* s = static_cast<const b2PolygonShape*>(f->GetShape());
  FixturePoly p;
  p.count = s->m_count;
  for (int i = 0; i < s->m_count; ++i) p.v[i] = {s->m_vertices[i].x, s->m_vertices[i].y};
  return p;
}
}  // namespace

void CarRacingSim::fill_scene(Scene& scene) const {
  if (!hull_) throw std::logic_error("CarRacingSim::fill_scene called before reset");
  scene.bg_color = bg_color_;
  scene.grass_color = grass_color_;
  scene.road = &road_;
  scene.t = t_;
  SceneCar& car = scene.car;
  const SolverBody& hull = hull_body();
  car.hull = to_tf(hull.xf);
  for (int k = 0; k < 4; ++k) {
    car.hull_fixtures[k] = to_poly(hull_fixtures_[k]);
    car.wheel[k] = to_tf(wheel_solver_body(k).xf);
    car.wheel_fixture[k] = to_poly(wheels_[k].body->GetFixtureList());
    car.wheel_phase[k] = wheels_[k].phase;
    scene.hud.wheel_omega[k] = wheels_[k].omega;
  }
  car.hull_angle = hull.a;
  car.hull_x = hull.xf.p.x;
  car.hull_y = hull.xf.p.y;
  const b2Vec2 v = hull.v;
  const double vx = v.x, vy = v.y;
  scene.hud.true_speed = std::sqrt(vx * vx + vy * vy);
  scene.hud.steer_joint_angle = car_.joint_angle(0);
  scene.hud.hull_angular_velocity = hull.w;
  scene.hud.score = hud_score_;
}

// Nearest track point by hill climbing from the previous one (the car moves < 1 tile per step).
void CarRacingSim::update_nearest(bool full_search) {
  const int n = num_tiles();
  const b2Vec2 p = hull_body().xf.p;
  auto d2 = [&](int i) {
    const TrackPoint& q = track_.points[i];
    const double dx = p.x - q.x, dy = p.y - q.y;
    return dx * dx + dy * dy;
  };
  if (full_search) {
    int best = 0;
    for (int i = 1; i < n; ++i)
      if (d2(i) < d2(best)) best = i;
    nearest_ = best;
    return;
  }
  int best = nearest_;
  double bd = d2(best);
  for (int dir : {1, -1}) {
    while (true) {
      const int j = ((best + dir) % n + n) % n;
      const double dj = d2(j);
      if (dj >= bd) break;
      best = j;
      bd = dj;
    }
  }
  // Far from the previous point (teleport, big shortcut): the local search may be stuck.
  if (bd > 50.0 * 50.0) {
    for (int i = 0; i < n; ++i)
      if (d2(i) < bd) bd = d2(i), best = i;
  }
  nearest_ = best;
}

void CarRacingSim::state(std::span<float, STATE_DIM> out) const {
  if (!hull_) throw std::logic_error("CarRacingSim::state called before reset");
  const SolverBody& hull = hull_body();
  const b2Vec2 p = hull.xf.p, v = hull.v;
  const double a = hull.a;
  const double ca = std::cos(a), sa = std::sin(a);
  // right = (cos a, sin a), forward = (-sin a, cos a): Box2D local +x and +y.
  auto right_of = [&](double dx, double dy) { return dx * ca + dy * sa; };
  auto fwd_of = [&](double dx, double dy) { return -dx * sa + dy * ca; };
  out[0] = static_cast<float>(fwd_of(v.x, v.y));
  out[1] = static_cast<float>(right_of(v.x, v.y));
  out[2] = hull.w;
  for (int k = 0; k < 4; ++k) out[3 + k] = static_cast<float>(wheels_[k].omega);
  out[7] = car_.joint_angle(0);
  const int n = num_tiles();
  const TrackPoint& q = track_.points[nearest_];
  const double dx = p.x - q.x, dy = p.y - q.y;
  out[8] = static_cast<float>(dx * std::cos(q.beta) + dy * std::sin(q.beta));
  out[9] = static_cast<float>(wrap_pi(a - q.beta));
  for (int k = 0; k < STATE_AHEAD_POINTS; ++k) {
    const TrackPoint& r = track_.points[(nearest_ + STATE_AHEAD_STRIDE * (k + 1)) % n];
    const double ex = r.x - p.x, ey = r.y - p.y;
    out[10 + 2 * k] = static_cast<float>(right_of(ex, ey));
    out[11 + 2 * k] = static_cast<float>(fwd_of(ex, ey));
  }
  out[30] = static_cast<float>(static_cast<double>(tile_visited_count_) / n);
  for (int k = 0; k < 4; ++k) out[31 + k] = wheels_[k].tile_contacts == 0 ? 1.0f : 0.0f;
}

void CarRacingSim::debug_translate_car(double dx, double dy) {
  // The solver's bodies hold the pose (Box2D's are only stepped with box2d_solver); both move.
  for (int i = 0; i < 5; ++i) {
    SolverBody& body = car_.bodies[i];
    const b2Vec2 p(static_cast<float>(body.xf.p.x + dx), static_cast<float>(body.xf.p.y + dy));
    const float angle = body.a;
    b2_body(i)->SetTransform(p, angle);
    body.set_transform(p, angle);
  }
}

void CarRacingSim::debug_visit_tile(int i) {
  if (!tiles_[i].visited) visit(tiles_[i]);
}

void CarRacingSim::debug_unvisit_tile(int i) {
  if (tiles_[i].visited) {
    tiles_[i].visited = false;
    tile_visited_count_ -= 1;
    reward_ -= 1000.0 / num_tiles();
  }
}

}  // namespace car_racing
