// car_racing_pilot: the control law of the scripted privileged CarRacing-v3 controller, shared by
// the policy plugin and the tuning tool. Header-only, no framework or Box2D dependency: it reads
// only the 35-float `state` vector of CarRacingSim::state() (layout in sim/car_racing_sim.h).
//
// Control law (stateless, deterministic; one call per observation; frame x = right, y = forward):
//  1. Path. The centre line: the nearest centre point Q0 (from lateral_offset / heading_error)
//     and the 10 ahead points (every 2 tiles, ~7 m apart, ~70 m ahead). With line_width > 0 it is
//     replaced by a racing line: offsets o_k along the centre-line normals that minimise the sum of
//     squared second differences of the path (discrete curvature energy), |o_k| <= line_width,
//     the first point pinned at the car (40 sweeps of exact coordinate descent).
//  2. Steering: pure pursuit. Look-ahead L = clamp(lookahead_base + lookahead_gain * v,
//     lookahead_min, lookahead_max), optionally capped so the chord cuts a curve of curvature
//     kappa by at most cut_max (L <= sqrt(8 cut_max / kappa)); the target is the first point of
//     the path at distance L; the arc through it has curvature k = 2 x / L^2 and the front-wheel
//     angle is atan(wheelbase * k) * steer_gain, plus: yaw_damping * (yaw-rate error),
//     slip_steer * sideslip angle atan(v_lat / v) (counter-steer: catches the rear stepping out
//     at high speed), and an edge guard (edge_gain per m of |lateral offset| beyond edge_offset).
//  3. Speed profile. Curvature kappa_i of the path at each point (turning angle between chords
//     curv_window points long, over their length). Allowed speed in a curve
//     v_c = clamp(sqrt(a_lat / kappa), v_min, v_max); the target speed now is the smallest
//     sqrt(v_c^2 + 2 a_brake max(0, s_i - brake_margin - t_react v)) over the points (s_i = path
//     distance): the speed from which the car can still brake down to v_c in time.
//  4. Longitudinal control on the speed error e = v_target - v:
//     e > 0: gas = clamp(gas_gain * e, 0, 1), cut to 0 when the rear wheels spin (rear wheel
//     speed omega * r more than slip_limit m/s above v) or the sideslip exceeds beta_gas_cut;
//     e < -brake_deadband: brake = clamp(brake_gain * (-e - deadband), 0, brake_max) (optionally
//     reduced while steering), brake_max < 0.9 so the wheels never lock (brake >= 0.9 zeroes the
//     wheel spin in the car model).
// Car-model facts behind the numbers (measured with car_racing_pilot_eval --probe): mass 7.3 kg,
// but the front wheels' moment of inertia (1.6 kg m^2 at r = 0.54 m) limits full-gas acceleration
// to ~45 m/s^2; braking reaches 120-170 m/s^2 at brake 0.4-0.8; Box2D caps speed at 100 m/s
// (2 m per step). A single missed tile means no lap completion (tile 0 is visited at the start,
// so Gymnasium's 95 % rule never fires), so robustness matters more than the last metre per second.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

namespace car_racing_pilot {

inline constexpr int STATE_DIM = 35;
inline constexpr int AHEAD_POINTS = 10;
inline constexpr double WHEEL_RADIUS = 27 * 0.02;      // WHEEL_R * SIZE (m)
inline constexpr double WHEELBASE = (80 + 82) * 0.02;  // front to rear axle (m)

struct PilotParams {
  // steering
  double lookahead_base = 7.2;   // m
  double lookahead_gain = 0.16;  // s (m per m/s)
  double lookahead_min = 6.0;    // m
  double lookahead_max = 40.0;   // m
  double steer_gain = 1.2;
  double yaw_damping = 0.0;    // rad of wheel angle per rad/s of yaw-rate error
  double line_width = 2.4;     // m: racing line kept within +-line_width of the centre (0 = centre line)
  double edge_offset = 100.0;  // m from the centre line beyond which the edge guard steers back
  double edge_gain = 0.0;      // rad of wheel angle per m beyond edge_offset
  // speed profile
  double a_lat = 220.0;       // m/s^2, lateral acceleration allowed in curves
  double a_brake = 125.0;     // m/s^2, deceleration assumed for the braking distance
  double brake_margin = 5.5;  // m subtracted from each braking distance
  double v_max = 100.0;       // m/s
  double v_min = 15.0;        // m/s, never plan below this
  double curv_window = 2.0;   // curvature chords span this many ahead points (1 = 2 tiles, ~7 m)
  double t_react = 0.0;       // s of travel at the current speed subtracted from braking distances
  double cut_max = 100.0;     // m, look-ahead capped so a chord cuts a curve by at most this much
  // longitudinal
  double gas_gain = 1.0;            // per m/s
  double brake_gain = 0.09;         // per m/s
  double brake_deadband = 1.2;      // m/s
  double brake_max = 0.8;           // < 0.9 (lock)
  double slip_limit = 6.6;          // m/s of rear-wheel spin above which gas is cut
  double beta_gas_cut = 10.0;       // rad of hull sideslip above which the gas is cut (10 = off)
  double slip_steer = 1.25;         // counter-steer per rad of hull sideslip atan(v_lateral / v)
  double brake_steer_relief = 0.0;  // brake scaled by 1 - relief * |steer| / 0.4 (friction circle)
};

// Name, member, documentation and range of every parameter (the plugin schema and the tuning
// tool are generated from this table, so defaults live in one place: PilotParams above).
struct PilotParamInfo {
  const char* name;
  double PilotParams::*member;
  const char* doc;
  double lo, hi;
};
inline constexpr std::array<PilotParamInfo, 25> PILOT_PARAMS = {{
    {"lookahead_base", &PilotParams::lookahead_base, "Pure-pursuit look-ahead at standstill (m)", 0, 100},
    {"lookahead_gain", &PilotParams::lookahead_gain, "Look-ahead growth per m/s of speed (s)", 0, 10},
    {"lookahead_min", &PilotParams::lookahead_min, "Minimum look-ahead (m)", 0.5, 100},
    {"lookahead_max", &PilotParams::lookahead_max, "Maximum look-ahead (m); the state sees ~70 m ahead", 0.5, 100},
    {"steer_gain", &PilotParams::steer_gain, "Gain on the pure-pursuit wheel angle", 0, 10},
    {"yaw_damping", &PilotParams::yaw_damping, "Steer per rad/s of yaw-rate error (desired = v * curvature)", -10, 10},
    {"line_width", &PilotParams::line_width,
     "Racing line: minimum-curvature path within +-line_width of the centre line (m; 0 = centre line)", 0, 6.5},
    {"edge_offset", &PilotParams::edge_offset, "Lateral offset beyond which the edge guard steers back to the road (m)",
     0, 100},
    {"edge_gain", &PilotParams::edge_gain, "Edge guard: wheel angle per m beyond edge_offset (rad/m)", 0, 10},
    {"a_lat", &PilotParams::a_lat, "Lateral acceleration limit of the speed profile (m/s^2)", 1, 1000},
    {"a_brake", &PilotParams::a_brake, "Deceleration assumed for braking distances (m/s^2)", 1, 1000},
    {"brake_margin", &PilotParams::brake_margin, "Distance subtracted from each braking distance (m)", -50, 100},
    {"v_max", &PilotParams::v_max, "Maximum target speed (m/s)", 1, 200},
    {"v_min", &PilotParams::v_min, "Minimum curve speed of the profile (m/s)", 0, 200},
    {"curv_window", &PilotParams::curv_window, "Curvature chord length in ahead points (rounded, 1..4)", 1, 4},
    {"t_react", &PilotParams::t_react, "Reaction time: travel at the current speed taken off braking distances (s)", 0,
     5},
    {"cut_max", &PilotParams::cut_max, "Look-ahead capped at sqrt(8 cut_max / kappa): max corner cut of the chord (m)",
     0.1, 1000},
    {"gas_gain", &PilotParams::gas_gain, "Gas per m/s of speed deficit", 0, 100},
    {"brake_gain", &PilotParams::brake_gain, "Brake per m/s of speed excess", 0, 100},
    {"brake_deadband", &PilotParams::brake_deadband, "Speed excess tolerated before braking (m/s)", 0, 100},
    {"brake_max", &PilotParams::brake_max, "Maximum brake (< 0.9: brake >= 0.9 locks the wheels)", 0, 1},
    {"slip_limit", &PilotParams::slip_limit, "Rear-wheel spin (m/s above the car speed) that cuts the gas", 0, 1000},
    {"beta_gas_cut", &PilotParams::beta_gas_cut, "Hull sideslip angle above which the gas is cut (rad; 10 = off)", 0,
     10},
    {"slip_steer", &PilotParams::slip_steer, "Counter-steer per rad of hull sideslip (rad/rad)", -10, 10},
    {"brake_steer_relief", &PilotParams::brake_steer_relief,
     "Brake reduction with steering: brake *= 1 - relief |steer| / 0.4", 0, 1},
}};

struct PilotDebug {
  double v = 0, v_target = 0, lookahead = 0, kappa_max = 0;
};

namespace detail {
struct P2 {
  double x, y;
};
inline double dist(P2 a, P2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
}  // namespace detail

// Writes the action [steer, gas, brake] for one state vector.
inline void pilot_act(const float* s, const PilotParams& p, float* action, PilotDebug* dbg = nullptr) {
  using detail::P2;
  const double v = s[0];
  const double yaw_rate = s[2];
  const double d = s[8], e = s[9];
  // path: Q0 then the ahead points
  std::array<P2, AHEAD_POINTS + 1> path;
  path[0] = {-d * std::cos(e), d * std::sin(e)};
  for (int k = 0; k < AHEAD_POINTS; ++k) path[k + 1] = {s[10 + 2 * k], s[11 + 2 * k]};
  if (p.line_width > 0) {
    // Racing line: offsets o_k along the centre-line normals minimising the squared second
    // differences of the path (a discrete curvature energy), |o_k| <= line_width, the first point
    // pinned at the car. Coordinate descent with the exact minimiser of each o_k, then clamping.
    std::array<P2, AHEAD_POINTS + 1> c = path, n;
    n[0] = {std::cos(e), -std::sin(e)};  // the track's right direction in the car frame
    for (int k = 1; k <= AHEAD_POINTS; ++k) {
      const P2 a = c[k - 1], b = c[std::min(k + 1, AHEAD_POINTS)];
      const double tx = b.x - a.x, ty = b.y - a.y, tl = std::max(1e-9, std::hypot(tx, ty));
      n[k] = {ty / tl, -tx / tl};
    }
    std::array<double, AHEAD_POINTS + 1> o{};
    o[0] = d;
    for (int k = 1; k <= AHEAD_POINTS; ++k) o[k] = std::clamp(d, -p.line_width, p.line_width);
    auto pt = [&](int k) { return P2{c[k].x + o[k] * n[k].x, c[k].y + o[k] * n[k].y}; };
    for (int it = 0; it < 40; ++it) {
      for (int k = 1; k <= AHEAD_POINTS; ++k) {
        // E(o_k) = sum over j in {k-1, k, k+1} of |D_j|^2, D_j = p_{j-1} - 2 p_j + p_{j+1}, j in 1..9
        double num = 0, den = 0;
        const double save = o[k];
        o[k] = 0;
        for (int j = k - 1; j <= k + 1; ++j) {
          if (j < 1 || j > AHEAD_POINTS - 1) continue;
          const P2 a = pt(j - 1), b = pt(j), cc = pt(j + 1);
          const double Dx = a.x - 2 * b.x + cc.x, Dy = a.y - 2 * b.y + cc.y;
          const double coef = j == k ? -2.0 : 1.0;
          num += coef * (Dx * n[k].x + Dy * n[k].y);
          den += coef * coef;
        }
        o[k] = den > 0 ? std::clamp(-num / den, -p.line_width, p.line_width) : save;
      }
    }
    path[0] = {0.0, 0.0};
    for (int k = 1; k <= AHEAD_POINTS; ++k) path[k] = pt(k);
  }
  // arc length along the path, from Q0
  std::array<double, AHEAD_POINTS + 1> arc{};
  for (int k = 1; k <= AHEAD_POINTS; ++k) arc[k] = arc[k - 1] + detail::dist(path[k - 1], path[k]);
  // curvature at each interior point (signed, + = turning right) by the turning angle of the chords
  std::array<double, AHEAD_POINTS + 1> kappa{};
  const int w = std::clamp(static_cast<int>(std::lround(p.curv_window)), 1, 4);
  for (int k = w; k <= AHEAD_POINTS - w; ++k) {
    const P2 a = path[k - w], b = path[k], c = path[k + w];
    const double ux = b.x - a.x, uy = b.y - a.y, wx = c.x - b.x, wy = c.y - b.y;
    // (x right, y forward) is a mirrored frame: a negative cross product means turning right.
    const double cross = ux * wy - uy * wx;
    const double dot = ux * wx + uy * wy;
    const double ang = std::atan2(-cross, dot);  // + = turning right
    const double len = 0.5 * (std::hypot(ux, uy) + std::hypot(wx, wy));
    kappa[k] = len > 1e-6 ? ang / len : 0.0;
  }
  for (int k = 0; k < w; ++k) kappa[k] = kappa[w];
  for (int k = AHEAD_POINTS - w + 1; k <= AHEAD_POINTS; ++k) kappa[k] = kappa[AHEAD_POINTS - w];

  // --- speed profile
  const double vabs = std::max(std::abs(v), 0.0);
  double v_target = p.v_max;
  double kmax = 0;
  for (int k = 0; k <= AHEAD_POINTS; ++k) {
    const double ka = std::abs(kappa[k]);
    kmax = std::max(kmax, ka);
    double vc = ka > 1e-9 ? std::sqrt(p.a_lat / ka) : p.v_max;
    vc = std::clamp(vc, p.v_min, p.v_max);
    const double sdist = std::max(0.0, arc[k] - p.brake_margin - p.t_react * vabs);
    v_target = std::min(v_target, std::sqrt(vc * vc + 2.0 * p.a_brake * sdist));
  }

  // --- steering (pure pursuit)
  double L = std::clamp(p.lookahead_base + p.lookahead_gain * vabs, p.lookahead_min, p.lookahead_max);
  {
    // a chord of length L over a curve of radius R cuts it by ~L^2 / (8 R): cap the cut
    double kl = 0;
    for (int k = 0; k <= AHEAD_POINTS && arc[k] <= L + 1e-9; ++k) kl = std::max(kl, std::abs(kappa[k]));
    if (kl > 1e-9) L = std::max(p.lookahead_min, std::min(L, std::sqrt(8.0 * p.cut_max / kl)));
  }
  P2 target = path[AHEAD_POINTS];
  for (int k = 0; k < AHEAD_POINTS; ++k) {
    const P2 a = path[k], b = path[k + 1];
    if (std::hypot(b.x, b.y) < L) continue;
    // first crossing of the circle |P| = L on segment a-b (a inside or the segment starts beyond)
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double A = dx * dx + dy * dy, B = 2 * (a.x * dx + a.y * dy), C = a.x * a.x + a.y * a.y - L * L;
    double t = 1.0;
    if (A > 1e-12) {
      const double disc = B * B - 4 * A * C;
      t = disc >= 0 ? (-B + std::sqrt(disc)) / (2 * A) : 1.0;
      t = std::clamp(t, 0.0, 1.0);
    }
    target = {a.x + t * dx, a.y + t * dy};
    break;
  }
  const double L2 = std::max(1.0, target.x * target.x + target.y * target.y);
  const double k_pp = 2.0 * target.x / L2;  // + = curve to the right
  double steer = std::atan(WHEELBASE * k_pp) * p.steer_gain;
  // yaw-rate damping: the desired yaw rate (Box2D sign, + = left) is -v * k_pp; turning more to
  // the left than desired needs more right steer (+).
  steer += p.yaw_damping * (yaw_rate + vabs * k_pp);
  // edge guard: a tile is only counted when a wheel touches it, and one missed tile means no lap
  // completion (Gymnasium's tile 0 is visited at the start): steer back before leaving the road
  // (d > 0 = right of the centre line, which needs left = negative steer)
  // counter-steer a slide: v_lateral > 0 (moving to the car's right) needs right steer (+)
  const double beta = std::atan2(static_cast<double>(s[1]), std::max(1.0, vabs));
  steer += p.slip_steer * beta;
  const double excess = std::abs(d) - p.edge_offset;
  if (excess > 0) steer -= p.edge_gain * excess * (d > 0 ? 1.0 : -1.0);
  steer = std::clamp(steer, -1.0, 1.0);

  // --- longitudinal
  const double err = v_target - v;
  double gas = 0, brake = 0;
  if (err > 0) {
    gas = std::clamp(p.gas_gain * err, 0.0, 1.0);
    const double rear = 0.5 * (s[5] + s[6]) * WHEEL_RADIUS;
    if (rear - v > p.slip_limit || std::abs(beta) > p.beta_gas_cut) gas = 0;
  } else if (-err > p.brake_deadband) {
    brake = std::clamp(p.brake_gain * (-err - p.brake_deadband), 0.0, p.brake_max);
    brake *= std::max(0.0, 1.0 - p.brake_steer_relief * std::min(1.0, std::abs(steer) / 0.4));
  }
  action[0] = static_cast<float>(steer);
  action[1] = static_cast<float>(gas);
  action[2] = static_cast<float>(brake);
  if (dbg) *dbg = {v, v_target, L, kmax};
}

}  // namespace car_racing_pilot
