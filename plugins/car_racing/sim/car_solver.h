// The car's rigid-body step (docs/car_racing.md §10.5): what b2World::Step does to CarRacing's one
// island — the hull and four wheels joined by four revolute joints with motor and limit, no solid
// contact (the tiles are sensors), no gravity, no damping — in Box2D 2.4.1's own float arithmetic
// (its b2_math.h inlines, the operations of b2Island::Solve and b2RevoluteJoint in their order),
// so poses, velocities and sleep states are bit-identical to b2World::Step. The sim's contacts stay
// with Box2D; SimOptions::box2d_solver runs b2World::Step itself, the oracle this is tested
// against step by step (SimPhysics.CarSolverMatchesBox2dStepByStep).
//
// Why: CarRacing steps with 180 velocity iterations, and b2RevoluteJoint::SolveVelocityConstraints
// was ~60 % of a state-only step. Gauss-Seidel in float reaches a fixed point long before the
// 180th iteration: once a whole iteration leaves every velocity and accumulated impulse unchanged
// to the bit, the remaining iterations would compute exactly the same values, so the solve stops
// there with the same result.
#pragma once
#include <box2d/box2d.h>

#include <array>
#include <cstdint>

namespace car_racing {

// Which Box2D's arithmetic to reproduce: 2.4.1 (Debian's, what b2World::Step computes here) or
// 2.3.0 (the core pybox2d bundles, hence Gymnasium's): its velocity integration, wake rules and
// revolute joint (a limit state and a 3x3 block solve) differ.
enum class Box2DVersion { V2_4, V2_3 };

// A dynamic body as b2Body holds it (the fields b2Island::Solve reads and writes).
struct SolverBody {
  b2Vec2 local_center{0.0f, 0.0f};
  b2Vec2 c{0.0f, 0.0f};  // m_sweep.c: world centre of mass
  float a = 0.0f;        // m_sweep.a
  b2Vec2 v{0.0f, 0.0f};
  float w = 0.0f;
  b2Transform xf;  // m_xf, as SynchronizeTransform derives it from c and a
  b2Vec2 force{0.0f, 0.0f};
  float mass = 0.0f, inv_mass = 0.0f, inv_i = 0.0f;
  float sleep_time = 0.0f;
  bool awake = true;

  // b2Body::SetAwake (2.3 restarts the sleep timer only when the body was asleep).
  void set_awake(bool flag, Box2DVersion version);
  // b2Body::ApplyForceToCenter(force, wake = true).
  void apply_force_to_center(const b2Vec2& f, Box2DVersion version);
  // b2Body::SetTransform (bodies are moved only by tests).
  void set_transform(const b2Vec2& position, float angle);
};

// A b2RevoluteJoint with motor and limit; body A is the hull.
struct SolverJoint {
  int body_b = 0;
  b2Vec2 local_anchor_a{0.0f, 0.0f}, local_anchor_b{0.0f, 0.0f};
  float reference_angle = 0.0f, lower_angle = 0.0f, upper_angle = 0.0f;
  float max_motor_torque = 0.0f, motor_speed = 0.0f;
  b2Vec2 impulse{0.0f, 0.0f};
  float motor_impulse = 0.0f, lower_impulse = 0.0f, upper_impulse = 0.0f;
  // 2.3's joint: the limit's impulse is the third component of one (impulse.x, impulse.y, impulse_z).
  float impulse_z = 0.0f;
  int limit_state = 0;  // 2.3: e_inactiveLimit, e_atLowerLimit, e_atUpperLimit, e_equalLimits
  b2Mat33 mass3;
  float motor_mass = 0.0f;
  // Set by InitVelocityConstraints for the step.
  b2Vec2 r_a{0.0f, 0.0f}, r_b{0.0f, 0.0f};
  b2Mat22 k;
  float axial_mass = 0.0f, angle = 0.0f;
};

class CarSolver {
 public:
  static constexpr int HULL = 0;  // bodies: 0 the hull, 1 + k wheel k (FL, FR, RL, RR)

  std::array<SolverBody, 5> bodies{};
  std::array<SolverJoint, 4> joints{};  // joint k holds wheel k to the hull
  Box2DVersion version = Box2DVersion::V2_4;

  // b2Body::SetMassData: mass, I about the body origin and the local centre, as passed to it.
  static void set_mass(SolverBody& b, const b2MassData& md);
  // b2RevoluteJoint::GetJointAngle.
  float joint_angle(int k) const { return bodies[joints[k].body_b].a - bodies[HULL].a - joints[k].reference_angle; }
  // b2RevoluteJoint::SetMotorSpeed (wakes both bodies when the speed changes).
  void set_motor_speed(int k, float speed);

  // b2World::Step(dt, velocity_iterations, position_iterations) for these bodies, given no solid
  // contact. `inv_dt0` is the world's 1/dt of its previous step (0 before the first), kept by
  // the caller because the world outlives the car.
  void step(float dt, int velocity_iterations, int position_iterations, float& inv_dt0);

  // Velocity iterations the last step ran before reaching its fixed point (diagnostics, tests).
  int last_velocity_iterations() const { return last_velocity_iterations_; }

 private:
  int last_velocity_iterations_ = 0;
};

}  // namespace car_racing
