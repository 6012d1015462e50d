#include "sim/car_solver.h"

#include <cfloat>
#include <cstring>

namespace car_racing {

namespace {

struct Position {
  b2Vec2 c;
  float a;
};
struct Velocity {
  b2Vec2 v;
  float w;
};

// What one velocity iteration reads and writes: the bodies' velocities and the joints'
// accumulated impulses. Equal bits before and after an iteration = a fixed point.
struct IterationState {
  std::array<Velocity, 5> vel;
  std::array<std::array<float, 6>, 4> impulses;
};

void capture(IterationState& s, const std::array<Velocity, 5>& vel, const std::array<SolverJoint, 4>& joints) {
  s.vel = vel;
  for (int k = 0; k < 4; ++k) {
    const SolverJoint& j = joints[k];
    s.impulses[k] = {j.impulse.x, j.impulse.y, j.motor_impulse, j.lower_impulse, j.upper_impulse, j.impulse_z};
  }
}

void restore(const IterationState& s, std::array<Velocity, 5>& vel, std::array<SolverJoint, 4>& joints) {
  vel = s.vel;
  for (int k = 0; k < 4; ++k) {
    SolverJoint& j = joints[k];
    j.impulse = {s.impulses[k][0], s.impulses[k][1]};
    j.motor_impulse = s.impulses[k][2];
    j.lower_impulse = s.impulses[k][3];
    j.upper_impulse = s.impulses[k][4];
    j.impulse_z = s.impulses[k][5];
  }
}

bool same_bits(const IterationState& x, const IterationState& y) {
  static_assert(sizeof(IterationState) == (5 * 3 + 4 * 6) * sizeof(float), "no padding to compare");
  return std::memcmp(&x, &y, sizeof(IterationState)) == 0;
}

// The point-to-point half of b2RevoluteJoint::SolvePositionConstraints, the same in 2.3 and 2.4,
// once the angular limit has moved the angles to aA, aB.
bool solve_point_position(const SolverJoint& j, const SolverBody& ba, const SolverBody& bb, Position& pa, Position& pb,
                          float aA, float aB, float angular_error) {
  b2Vec2 cA = pa.c, cB = pb.c;
  const b2Rot qA(aA), qB(aB);
  const b2Vec2 rA = b2Mul(qA, j.local_anchor_a - ba.local_center);
  const b2Vec2 rB = b2Mul(qB, j.local_anchor_b - bb.local_center);
  const b2Vec2 C = cB + rB - cA - rA;
  const float position_error = C.Length();
  const float mA = ba.inv_mass, mB = bb.inv_mass, iA = ba.inv_i, iB = bb.inv_i;
  b2Mat22 K;
  K.ex.x = mA + mB + iA * rA.y * rA.y + iB * rB.y * rB.y;
  K.ex.y = -iA * rA.x * rA.y - iB * rB.x * rB.y;
  K.ey.x = K.ex.y;
  K.ey.y = mA + mB + iA * rA.x * rA.x + iB * rB.x * rB.x;
  const b2Vec2 impulse = -K.Solve(C);
  cA -= mA * impulse;
  aA -= iA * b2Cross(rA, impulse);
  cB += mB * impulse;
  aB += iB * b2Cross(rB, impulse);
  pa = {cA, aA};
  pb = {cB, aB};
  return position_error <= b2_linearSlop && angular_error <= b2_angularSlop;
}

// The point constraint's velocity error, and the step that applies its solved impulse (the same
// in 2.3 and 2.4; only the solve in between differs).
b2Vec2 point_cdot(const SolverJoint& j, const Velocity& va, const Velocity& vb) {
  return vb.v + b2Cross(vb.w, j.r_b) - va.v - b2Cross(va.w, j.r_a);
}
void solve_point_velocity(SolverJoint& j, const b2Vec2& impulse, const SolverBody& ba, const SolverBody& bb,
                          Velocity& va, Velocity& vb) {
  j.impulse.x += impulse.x;
  j.impulse.y += impulse.y;
  va.v -= ba.inv_mass * impulse;
  va.w -= ba.inv_i * b2Cross(j.r_a, impulse);
  vb.v += bb.inv_mass * impulse;
  vb.w += bb.inv_i * b2Cross(j.r_b, impulse);
}

// b2RevoluteJoint::InitVelocityConstraints (motor and limit enabled, warm starting on).
void init_velocity(SolverJoint& j, const SolverBody& ba, const SolverBody& bb, const Position& pa, const Position& pb,
                   Velocity& va, Velocity& vb, float dt_ratio) {
  const float aA = pa.a, aB = pb.a;
  b2Vec2 vA = va.v, vB = vb.v;
  float wA = va.w, wB = vb.w;
  const b2Rot qA(aA), qB(aB);
  j.r_a = b2Mul(qA, j.local_anchor_a - ba.local_center);
  j.r_b = b2Mul(qB, j.local_anchor_b - bb.local_center);
  const float mA = ba.inv_mass, mB = bb.inv_mass, iA = ba.inv_i, iB = bb.inv_i;
  j.k.ex.x = mA + mB + j.r_a.y * j.r_a.y * iA + j.r_b.y * j.r_b.y * iB;
  j.k.ey.x = -j.r_a.y * j.r_a.x * iA - j.r_b.y * j.r_b.x * iB;
  j.k.ex.y = j.k.ey.x;
  j.k.ey.y = mA + mB + j.r_a.x * j.r_a.x * iA + j.r_b.x * j.r_b.x * iB;
  j.axial_mass = iA + iB;
  if (j.axial_mass > 0.0f) j.axial_mass = 1.0f / j.axial_mass;
  j.angle = aB - aA - j.reference_angle;

  j.impulse *= dt_ratio;
  j.motor_impulse *= dt_ratio;
  j.lower_impulse *= dt_ratio;
  j.upper_impulse *= dt_ratio;
  const float axial_impulse = j.motor_impulse + j.lower_impulse - j.upper_impulse;
  const b2Vec2 P(j.impulse.x, j.impulse.y);
  vA -= mA * P;
  wA -= iA * (b2Cross(j.r_a, P) + axial_impulse);
  vB += mB * P;
  wB += iB * (b2Cross(j.r_b, P) + axial_impulse);
  va = {vA, wA};
  vb = {vB, wB};
}

// b2RevoluteJoint::SolveVelocityConstraints (motor and limit enabled, rotation not fixed).
void solve_velocity(SolverJoint& j, const SolverBody& ba, const SolverBody& bb, Velocity& va, Velocity& vb, float dt,
                    float inv_dt) {
  b2Vec2 vA = va.v, vB = vb.v;
  float wA = va.w, wB = vb.w;
  const float iA = ba.inv_i, iB = bb.inv_i;
  {  // motor
    const float Cdot = wB - wA - j.motor_speed;
    float impulse = -j.axial_mass * Cdot;
    const float old_impulse = j.motor_impulse;
    const float max_impulse = dt * j.max_motor_torque;
    j.motor_impulse = b2Clamp(j.motor_impulse + impulse, -max_impulse, max_impulse);
    impulse = j.motor_impulse - old_impulse;
    wA -= iA * impulse;
    wB += iB * impulse;
  }
  // The two limits: the same update, C and Cdot signed so that C > 0 when satisfied (Box2D).
  auto limit = [&](float C, float Cdot, float& accumulated) {
    const float impulse = -j.axial_mass * (Cdot + b2Max(C, 0.0f) * inv_dt);
    const float old_impulse = accumulated;
    accumulated = b2Max(accumulated + impulse, 0.0f);
    return accumulated - old_impulse;
  };
  const float lower = limit(j.angle - j.lower_angle, wB - wA, j.lower_impulse);
  wA -= iA * lower;
  wB += iB * lower;
  const float upper = limit(j.upper_angle - j.angle, wA - wB, j.upper_impulse);
  wA += iA * upper;
  wB -= iB * upper;
  va = {vA, wA};
  vb = {vB, wB};
  solve_point_velocity(j, j.k.Solve(-point_cdot(j, va, vb)), ba, bb, va, vb);
}

// b2RevoluteJoint::SolvePositionConstraints: the angular limit, then the point.
bool solve_position(const SolverJoint& j, const SolverBody& ba, const SolverBody& bb, Position& pa, Position& pb) {
  float aA = pa.a, aB = pb.a;
  float angular_error = 0.0f;
  {  // angular limit
    const float angle = aB - aA - j.reference_angle;
    float C = 0.0f;
    if (b2Abs(j.upper_angle - j.lower_angle) < 2.0f * b2_angularSlop)
      C = b2Clamp(angle - j.lower_angle, -b2_maxAngularCorrection, b2_maxAngularCorrection);
    else if (angle <= j.lower_angle)
      C = b2Clamp(angle - j.lower_angle + b2_angularSlop, -b2_maxAngularCorrection, 0.0f);
    else if (angle >= j.upper_angle)
      C = b2Clamp(angle - j.upper_angle - b2_angularSlop, 0.0f, b2_maxAngularCorrection);
    const float limit_impulse = -j.axial_mass * C;
    aA -= ba.inv_i * limit_impulse;
    aB += bb.inv_i * limit_impulse;
    angular_error = b2Abs(C);
  }
  return solve_point_position(j, ba, bb, pa, pb, aA, aB, angular_error);
}

// Box2D 2.3.0's b2RevoluteJoint (pybox2d's): a limit state chosen per step, and while a limit is
// active one 3x3 block solve of the point and limit constraints.
enum LimitState { INACTIVE = 0, AT_LOWER = 1, AT_UPPER = 2, EQUAL = 3 };

void init_velocity_23(SolverJoint& j, const SolverBody& ba, const SolverBody& bb, const Position& pa,
                      const Position& pb, Velocity& va, Velocity& vb, float dt_ratio) {
  const float aA = pa.a, aB = pb.a;
  b2Vec2 vA = va.v, vB = vb.v;
  float wA = va.w, wB = vb.w;
  const b2Rot qA(aA), qB(aB);
  j.r_a = b2Mul(qA, j.local_anchor_a - ba.local_center);
  j.r_b = b2Mul(qB, j.local_anchor_b - bb.local_center);
  const float mA = ba.inv_mass, mB = bb.inv_mass, iA = ba.inv_i, iB = bb.inv_i;
  b2Mat33& m = j.mass3;
  m.ex.x = mA + mB + j.r_a.y * j.r_a.y * iA + j.r_b.y * j.r_b.y * iB;
  m.ey.x = -j.r_a.y * j.r_a.x * iA - j.r_b.y * j.r_b.x * iB;
  m.ez.x = -j.r_a.y * iA - j.r_b.y * iB;
  m.ex.y = m.ey.x;
  m.ey.y = mA + mB + j.r_a.x * j.r_a.x * iA + j.r_b.x * j.r_b.x * iB;
  m.ez.y = j.r_a.x * iA + j.r_b.x * iB;
  m.ex.z = m.ez.x;
  m.ey.z = m.ez.y;
  m.ez.z = iA + iB;
  j.motor_mass = iA + iB;
  if (j.motor_mass > 0.0f) j.motor_mass = 1.0f / j.motor_mass;
  const float joint_angle = aB - aA - j.reference_angle;
  if (b2Abs(j.upper_angle - j.lower_angle) < 2.0f * b2_angularSlop) {
    j.limit_state = EQUAL;
  } else if (joint_angle <= j.lower_angle) {
    if (j.limit_state != AT_LOWER) j.impulse_z = 0.0f;
    j.limit_state = AT_LOWER;
  } else if (joint_angle >= j.upper_angle) {
    if (j.limit_state != AT_UPPER) j.impulse_z = 0.0f;
    j.limit_state = AT_UPPER;
  } else {
    j.limit_state = INACTIVE;
    j.impulse_z = 0.0f;
  }
  // m_impulse *= dtRatio (a b2Vec3), m_motorImpulse *= dtRatio.
  j.impulse *= dt_ratio;
  j.impulse_z *= dt_ratio;
  j.motor_impulse *= dt_ratio;
  const b2Vec2 P(j.impulse.x, j.impulse.y);
  vA -= mA * P;
  wA -= iA * (b2Cross(j.r_a, P) + j.motor_impulse + j.impulse_z);
  vB += mB * P;
  wB += iB * (b2Cross(j.r_b, P) + j.motor_impulse + j.impulse_z);
  va = {vA, wA};
  vb = {vB, wB};
}

void solve_velocity_23(SolverJoint& j, const SolverBody& ba, const SolverBody& bb, Velocity& va, Velocity& vb,
                       float dt) {
  b2Vec2 vA = va.v, vB = vb.v;
  float wA = va.w, wB = vb.w;
  const float mA = ba.inv_mass, mB = bb.inv_mass, iA = ba.inv_i, iB = bb.inv_i;
  if (j.limit_state != EQUAL) {  // motor
    const float Cdot = wB - wA - j.motor_speed;
    float impulse = -j.motor_mass * Cdot;
    const float old_impulse = j.motor_impulse;
    const float max_impulse = dt * j.max_motor_torque;
    j.motor_impulse = b2Clamp(j.motor_impulse + impulse, -max_impulse, max_impulse);
    impulse = j.motor_impulse - old_impulse;
    wA -= iA * impulse;
    wB += iB * impulse;
  }
  if (j.limit_state != INACTIVE) {
    const b2Vec2 Cdot1 = vB + b2Cross(wB, j.r_b) - vA - b2Cross(wA, j.r_a);
    const float Cdot2 = wB - wA;
    const b2Vec3 Cdot(Cdot1.x, Cdot1.y, Cdot2);
    b2Vec3 impulse = -j.mass3.Solve33(Cdot);
    // The limit's impulse would change sign: solve the point constraint alone instead.
    const bool reduce = (j.limit_state == AT_LOWER && j.impulse_z + impulse.z < 0.0f) ||
                        (j.limit_state == AT_UPPER && j.impulse_z + impulse.z > 0.0f);
    if (reduce) {
      const b2Vec2 rhs = -Cdot1 + j.impulse_z * b2Vec2(j.mass3.ez.x, j.mass3.ez.y);
      const b2Vec2 reduced = j.mass3.Solve22(rhs);
      impulse.x = reduced.x;
      impulse.y = reduced.y;
      impulse.z = -j.impulse_z;
      j.impulse.x += reduced.x;
      j.impulse.y += reduced.y;
      j.impulse_z = 0.0f;
    } else {  // m_impulse += impulse
      j.impulse.x += impulse.x;
      j.impulse.y += impulse.y;
      j.impulse_z += impulse.z;
    }
    const b2Vec2 P(impulse.x, impulse.y);
    vA -= mA * P;
    wA -= iA * (b2Cross(j.r_a, P) + impulse.z);
    vB += mB * P;
    wB += iB * (b2Cross(j.r_b, P) + impulse.z);
    va = {vA, wA};
    vb = {vB, wB};
  } else {  // point to point
    va = {vA, wA};
    vb = {vB, wB};
    solve_point_velocity(j, j.mass3.Solve22(-point_cdot(j, va, vb)), ba, bb, va, vb);
  }
}

bool solve_position_23(const SolverJoint& j, const SolverBody& ba, const SolverBody& bb, Position& pa, Position& pb) {
  float aA = pa.a, aB = pb.a;
  float angular_error = 0.0f;
  if (j.limit_state != INACTIVE) {
    const float angle = aB - aA - j.reference_angle;
    float limit_impulse = 0.0f;
    if (j.limit_state == EQUAL) {
      const float C = b2Clamp(angle - j.lower_angle, -b2_maxAngularCorrection, b2_maxAngularCorrection);
      limit_impulse = -j.motor_mass * C;
      angular_error = b2Abs(C);
    } else if (j.limit_state == AT_LOWER) {
      float C = angle - j.lower_angle;
      angular_error = -C;
      C = b2Clamp(C + b2_angularSlop, -b2_maxAngularCorrection, 0.0f);
      limit_impulse = -j.motor_mass * C;
    } else {
      float C = angle - j.upper_angle;
      angular_error = C;
      C = b2Clamp(C - b2_angularSlop, 0.0f, b2_maxAngularCorrection);
      limit_impulse = -j.motor_mass * C;
    }
    aA -= ba.inv_i * limit_impulse;
    aB += bb.inv_i * limit_impulse;
  }
  return solve_point_position(j, ba, bb, pa, pb, aA, aB, angular_error);
}

}  // namespace

void SolverBody::set_awake(bool flag, Box2DVersion version) {
  if (flag) {
    if (version == Box2DVersion::V2_3 && awake) return;
    awake = true;
    sleep_time = 0.0f;
  } else {
    awake = false;
    sleep_time = 0.0f;
    v.SetZero();
    w = 0.0f;
    force.SetZero();
  }
}

void SolverBody::apply_force_to_center(const b2Vec2& f, Box2DVersion version) {
  if (!awake) set_awake(true, version);
  if (awake) force += f;
}

void SolverBody::set_transform(const b2Vec2& position, float angle) {
  xf.q.Set(angle);
  xf.p = position;
  c = b2Mul(xf, local_center);
  a = angle;
}

void CarSolver::set_mass(SolverBody& b, const b2MassData& md) {
  b.mass = md.mass > 0.0f ? md.mass : 1.0f;
  b.inv_mass = 1.0f / b.mass;
  b.inv_i = 0.0f;
  if (md.I > 0.0f) b.inv_i = 1.0f / (md.I - b.mass * b2Dot(md.center, md.center));
  b.local_center = md.center;
}

void CarSolver::set_motor_speed(int k, float speed) {
  SolverJoint& j = joints[k];
  if (speed != j.motor_speed || version == Box2DVersion::V2_3) {  // 2.3 wakes them on every call
    bodies[HULL].set_awake(true, version);
    bodies[j.body_b].set_awake(true, version);
    j.motor_speed = speed;
  }
}

void CarSolver::step(float dt, int velocity_iterations, int position_iterations, float& inv_dt0) {
  const float inv_dt = dt > 0.0f ? 1.0f / dt : 0.0f;
  const float dt_ratio = inv_dt0 * dt;
  last_velocity_iterations_ = 0;

  // b2World::Solve seeds the island with the first awake body of its body list (newest first:
  // wheels 3, 2, 1, 0, then the hull) and walks joints newest first: the seed wheel's joint, then
  // the hull's other joints 3..0. All five bodies join the island whatever the seed.
  int seed = -1;
  for (int b : {4, 3, 2, 1, 0})
    if (bodies[b].awake) {
      seed = b;
      break;
    }
  if (seed >= 0 && dt > 0.0f) {
    std::array<int, 4> order{};
    int n = 0;
    if (seed != HULL) order[n++] = seed - 1;
    for (int k : {3, 2, 1, 0})
      if (k != seed - 1) order[n++] = k;
    // The island wakes its bodies: 2.4 keeps their sleep timers, 2.3 calls SetAwake(true).
    for (SolverBody& b : bodies)
      if (version == Box2DVersion::V2_3)
        b.set_awake(true, version);
      else
        b.awake = true;
    const bool v23 = version == Box2DVersion::V2_3;

    // b2Island::Solve: integrate velocities (no gravity, no damping: the terms stay for the bits).
    const float h = dt;
    const b2Vec2 gravity(0.0f, 0.0f);
    std::array<Position, 5> pos{};
    std::array<Velocity, 5> vel{};
    for (int i = 0; i < 5; ++i) {
      const SolverBody& b = bodies[i];
      b2Vec2 v = b.v;
      float w = b.w;
      if (v23)
        v += h * (1.0f * gravity + b.inv_mass * b.force);
      else
        v += h * b.inv_mass * (1.0f * b.mass * gravity + b.force);
      w += h * b.inv_i * 0.0f;
      v *= 1.0f / (1.0f + h * 0.0f);
      w *= 1.0f / (1.0f + h * 0.0f);
      pos[i] = {b.c, b.a};
      vel[i] = {v, w};
    }
    for (int k : order) {
      SolverJoint& j = joints[k];
      if (v23)
        init_velocity_23(j, bodies[HULL], bodies[j.body_b], pos[HULL], pos[j.body_b], vel[HULL], vel[j.body_b],
                         dt_ratio);
      else
        init_velocity(j, bodies[HULL], bodies[j.body_b], pos[HULL], pos[j.body_b], vel[HULL], vel[j.body_b], dt_ratio);
    }
    // An iteration is a function of the velocities and impulses alone (everything else is fixed
    // for the step). When its result repeats the state of one iteration back (a fixed point) or
    // two back (a 2-cycle: float rounding often ends in one), every later iteration is known:
    // stop, keeping the state the last iteration would have left.
    std::array<IterationState, 3> seen;  // state after iteration i at seen[(i + 3) % 3]
    capture(seen[2], vel, joints);       // "after iteration -1"
    for (int it = 0; it < velocity_iterations; ++it) {
      for (int k : order) {
        SolverJoint& j = joints[k];
        if (v23)
          solve_velocity_23(j, bodies[HULL], bodies[j.body_b], vel[HULL], vel[j.body_b], dt);
        else
          solve_velocity(j, bodies[HULL], bodies[j.body_b], vel[HULL], vel[j.body_b], dt, inv_dt);
      }
      last_velocity_iterations_ = it + 1;
      IterationState& now = seen[it % 3];
      capture(now, vel, joints);
      if (same_bits(now, seen[(it + 2) % 3])) break;
      if (it >= 1 && same_bits(now, seen[(it + 1) % 3])) {
        if ((velocity_iterations - 1 - it) % 2 == 1) restore(seen[(it + 2) % 3], vel, joints);
        break;
      }
    }

    // Integrate positions.
    for (int i = 0; i < 5; ++i) {
      b2Vec2 c = pos[i].c;
      float a = pos[i].a;
      b2Vec2 v = vel[i].v;
      float w = vel[i].w;
      const b2Vec2 translation = h * v;
      if (b2Dot(translation, translation) > b2_maxTranslationSquared) {
        const float ratio = b2_maxTranslation / translation.Length();
        v *= ratio;
      }
      const float rotation = h * w;
      if (rotation * rotation > b2_maxRotationSquared) {
        const float ratio = b2_maxRotation / b2Abs(rotation);
        w *= ratio;
      }
      c += h * v;
      a += h * w;
      pos[i] = {c, a};
      vel[i] = {v, w};
    }
    bool position_solved = false;
    for (int it = 0; it < position_iterations; ++it) {
      bool joints_okay = true;
      for (int k : order) {
        const SolverJoint& j = joints[k];
        const bool ok = v23 ? solve_position_23(j, bodies[HULL], bodies[j.body_b], pos[HULL], pos[j.body_b])
                            : solve_position(j, bodies[HULL], bodies[j.body_b], pos[HULL], pos[j.body_b]);
        joints_okay = joints_okay && ok;
      }
      if (joints_okay) {  // the (empty) contact solver is always okay
        position_solved = true;
        break;
      }
    }
    for (int i = 0; i < 5; ++i) {
      SolverBody& b = bodies[i];
      b.c = pos[i].c;
      b.a = pos[i].a;
      b.v = vel[i].v;
      b.w = vel[i].w;
      b.xf.q.Set(b.a);  // b2Body::SynchronizeTransform
      b.xf.p = b.c - b2Mul(b.xf.q, b.local_center);
    }

    float min_sleep_time = b2_maxFloat;
    const float lin_tol_sqr = b2_linearSleepTolerance * b2_linearSleepTolerance;
    const float ang_tol_sqr = b2_angularSleepTolerance * b2_angularSleepTolerance;
    for (SolverBody& b : bodies) {
      if (b.w * b.w > ang_tol_sqr || b2Dot(b.v, b.v) > lin_tol_sqr) {
        b.sleep_time = 0.0f;
        min_sleep_time = 0.0f;
      } else {
        b.sleep_time += h;
        min_sleep_time = b2Min(min_sleep_time, b.sleep_time);
      }
    }
    if (min_sleep_time >= b2_timeToSleep && position_solved)
      for (SolverBody& b : bodies) b.set_awake(false, version);
  }
  if (dt > 0.0f) inv_dt0 = inv_dt;
  for (SolverBody& b : bodies) b.force.SetZero();  // b2World::ClearForces
}

}  // namespace car_racing
