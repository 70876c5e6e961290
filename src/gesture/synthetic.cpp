#include "onlinesurg/gesture/synthetic.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector3d kRestLeft(-30, 0, 0);
const Eigen::Vector3d kRestRight(30, 0, 0);

/// A canonical gesture: positions of the dominant (d) and other (o) hand as functions of the
/// phase u ∈ [0, 1], plus gripper/force per phase, and a nominal duration.
struct Shape {
  std::function<Eigen::Vector3d(double)> dominant;
  std::function<Eigen::Vector3d(double)> other;
  std::function<std::array<double, 2>(double)> gripper;  // dominant, other
  std::function<std::array<double, 2>(double)> force;    // magnitudes in N
  double duration_s = 2.0;
};

/// A multiplicative spread 1 + var·n with n standard normal clipped to ±2 (never near zero).
double jitter(Random& rng, double var) { return 1 + var * std::clamp(rng.normal(), -2.0, 2.0); }

double smooth(double u) { return u * u * u * (10 + u * (-15 + 6 * u)); }  // minimum jerk 0..1

Eigen::Vector3d random_direction(Random& rng) {
  Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitX();
}

Shape knot_shape(Random& rng, double var) {
  const int loops = 1 + static_cast<int>(rng.index(3));
  const double radius = 14.0 * jitter(rng, var);
  const double tilt = 0.5 + 0.3 * var * rng.normal();
  const double lift = 4.0 * rng.uniform(0.5, 1.5);
  Shape s;
  s.duration_s = 1.6 * loops * jitter(rng, 0.5 * var);
  auto loop = [=](double u) {
    const double th = 2 * kPi * loops * u;
    return Eigen::Vector3d(radius * (std::cos(th) - 1), radius * std::sin(th),
                           tilt * radius * std::sin(th) + lift * std::sin(kPi * u));
  };
  s.dominant = [=](double u) { return Eigen::Vector3d(kRestRight + loop(u)); };
  s.other = [=](double u) {
    Eigen::Vector3d p = loop(u);
    p.x() = -p.x();  // mirror-symmetric
    return Eigen::Vector3d(kRestLeft + p);
  };
  return s;
}

Shape suture_shape(Random& rng, double var) {
  const int strokes = 4 + static_cast<int>(rng.index(5));
  const double advance = 7.0 * jitter(rng, var);
  const double depth = 10.0 * jitter(rng, var);
  const double sway = 4.0 * jitter(rng, var);
  const double follow = rng.uniform() < 0.5 ? 0.0 : rng.uniform(0.3, 0.5);
  Shape s;
  s.duration_s = 0.9 * strokes * jitter(rng, 0.5 * var);
  auto stroke = [=](double u) {
    const double w = u * strokes;
    const double frac = w - std::floor(w);
    return Eigen::Vector3d(advance * w - advance * strokes / 2, sway * std::sin(2 * kPi * frac),
                           -depth * std::sin(kPi * frac));
  };
  s.dominant = [=](double u) { return Eigen::Vector3d(kRestRight + stroke(u) - stroke(0)); };
  s.other = [=](double u) { return Eigen::Vector3d(kRestLeft + follow * (stroke(u) - stroke(0))); };
  return s;
}

Shape retract_shape(Random& rng, double var) {
  const double length = rng.uniform(50, 80);
  Eigen::Vector3d dir(0.15 * rng.normal(), -1.0, 0.35 + 0.15 * rng.normal());
  dir.normalize();
  const Eigen::Vector3d bend = 0.08 * length * (1 + var) * random_direction(rng);
  Shape s;
  s.duration_s = 1.8 * jitter(rng, 0.5 * var);
  s.dominant = [=](double u) {
    const double v = smooth(u);
    return Eigen::Vector3d(kRestRight + length * v * dir + bend * std::sin(kPi * v));
  };
  s.other = [=](double) { return kRestLeft; };
  return s;
}

Shape measure_shape(Random& rng, double var) {
  const double reach = rng.uniform(0.6, 0.85);
  const Eigen::Vector3d bend = 6.0 * (1 + var) * random_direction(rng);
  const int other_moves = static_cast<int>(rng.index(3));  // 0: rests, 1 or 2 small movements
  const Eigen::Vector3d other_dir = random_direction(rng);
  const double other_amp = rng.uniform(4, 8);
  Shape s;
  s.duration_s = 2.2 * jitter(rng, 0.5 * var);
  s.dominant = [=](double u) {
    const double v = std::sin(kPi * smooth(u));  // toward the other hand and back
    return Eigen::Vector3d(kRestRight + reach * v * (kRestLeft - kRestRight) + bend * v);
  };
  s.other = [=](double u) {
    if (other_moves == 0) return kRestLeft;
    return Eigen::Vector3d(kRestLeft + other_amp * std::sin(kPi * other_moves * u) * other_dir);
  };
  return s;
}

Shape null_shape(Random& rng) {
  // Piecewise point-to-point reaches of either hand; grasps with forces at the targets.
  const int reaches = 2 + static_cast<int>(rng.index(4));
  struct Reach {
    int hand;
    Eigen::Vector3d delta;
    bool grasp;
    double force;
  };
  std::vector<Reach> plan;
  for (int k = 0; k < reaches; ++k) {
    plan.push_back({static_cast<int>(rng.index(2)), rng.uniform(5, 25) * random_direction(rng),
                    rng.uniform() < 0.7, rng.uniform(0.3, 3.0)});
  }
  Shape s;
  s.duration_s = 1.5 * reaches * rng.uniform(0.8, 1.3);
  // Each reach: approach the tissue (first half), close the gripper, then pull or transport it
  // with a contact force (second half, a bent path).
  auto position = [plan, reaches](double u, int hand) {
    Eigen::Vector3d p = hand == 0 ? kRestRight : kRestLeft;
    const double w = std::min(u * reaches, reaches - 1e-12);
    for (int k = 0; k < reaches; ++k) {
      const Reach& r = plan[static_cast<std::size_t>(k)];
      if (r.hand != hand) continue;
      const double local = std::clamp(w - k, 0.0, 1.0);
      p += r.delta * smooth(std::clamp(local * 2.0, 0.0, 1.0));
      const Eigen::Vector3d pull(0.4 * r.delta.y(), -0.5 * r.delta.norm(), 0.3 * r.delta.x());
      p += pull * smooth(std::clamp(local * 2.0 - 1.0, 0.0, 1.0));
    }
    return p;
  };
  auto contact = [plan, reaches](double u, int hand) -> std::array<double, 2> {
    const double w = std::min(u * reaches, reaches - 1e-12);
    const int k = static_cast<int>(w);
    const double local = w - k;
    const Reach& r = plan[static_cast<std::size_t>(k)];
    if (r.hand != hand || !r.grasp || local < 0.45) return {0.0, 0.0};
    return {1.0, r.force};
  };
  s.dominant = [position](double u) { return position(u, 0); };
  s.other = [position](double u) { return position(u, 1); };
  s.gripper = [contact](double u) {
    return std::array<double, 2>{contact(u, 0)[0], contact(u, 1)[0]};
  };
  s.force = [contact](double u) {
    return std::array<double, 2>{contact(u, 0)[1], contact(u, 1)[1]};
  };
  return s;
}

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

const char* to_string(GestureKind kind) {
  return enum_name(kind, {"knot_tying", "suture", "retract", "measure_distance", "null"});
}

GestureKind gesture_from_name(const std::string& name) {
  for (int k = 0; k <= kGestureKinds; ++k) {
    if (name == to_string(static_cast<GestureKind>(k))) return static_cast<GestureKind>(k);
  }
  throw InvalidArgument("unknown gesture '" + name +
                        "' (knot_tying, suture, retract, measure_distance, null)");
}

SyntheticUser teacher_user(std::uint64_t seed) {
  SyntheticUser u;
  u.name = "teacher";
  u.seed = seed;
  u.variation = 0.2;  // a teacher who varies the execution on purpose, as when teaching
  return u;
}

SyntheticUser random_user(std::uint64_t seed, const std::string& name) {
  Random rng(mix(seed, 0x5eed));
  SyntheticUser u;
  u.name = name;
  u.seed = seed;
  u.scale = rng.uniform(0.7, 1.4);
  u.speed = rng.uniform(0.6, 1.6);
  u.yaw_rad = rng.uniform(-25, 25) * kPi / 180;
  u.pitch_rad = rng.uniform(-15, 15) * kPi / 180;
  u.left_handed = rng.uniform() < 0.2;
  u.tremor_mm = rng.uniform(0.1, 0.5);
  u.pause_probability = rng.uniform(0.1, 0.4);
  u.variation = rng.uniform(0.1, 0.2);
  return u;
}

bool SynthOptions::is_valid(std::string* why) const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    return invalid(why, detail::concat("rate_hz must be > 0, got ", rate_hz));
  }
  return true;
}

namespace {

/// The canonical shape of a gesture kind, drawn from `rng` with variation `var`; no gripper or
/// force profile means zero.
Shape gesture_shape(GestureKind kind, Random& rng, double var) {
  Shape shape;
  switch (kind) {
    case GestureKind::kKnotTying:
      shape = knot_shape(rng, var);
      break;
    case GestureKind::kSuture:
      shape = suture_shape(rng, var);
      break;
    case GestureKind::kRetract:
      shape = retract_shape(rng, var);
      break;
    case GestureKind::kMeasureDistance:
      shape = measure_shape(rng, var);
      break;
    case GestureKind::kNull:
      shape = null_shape(rng);
      break;
  }
  if (!shape.gripper) shape.gripper = [](double) { return std::array<double, 2>{0.0, 0.0}; };
  if (!shape.force) shape.force = [](double) { return std::array<double, 2>{0.0, 0.0}; };
  return shape;
}

/// How one execution is placed and timed: the user's pose (rotation about the midpoint between
/// the rest positions, scale), the speed and its warp, a pause, and the still time around it.
struct Execution {
  double scale;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d origin;
  double duration, warp;  // s of the movement; non-uniform speed
  bool pause;
  double pause_at, pause_s;  // phase where the hand stops, and for how long
  double lead_s, total;      // still at the start after the pedal press; whole recording, s

  Execution(const SyntheticUser& user, const Shape& shape, Random& rng, double var)
      : scale(user.scale * jitter(rng, var)),
        rotation(
            (Eigen::AngleAxisd(user.yaw_rad + 0.5 * var * rng.normal(), Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(user.pitch_rad + 0.5 * var * rng.normal(), Eigen::Vector3d::UnitX()))
                .toRotationMatrix()),
        origin(rng.normal(0, 5), 80 + rng.normal(0, 5), rng.normal(0, 5)),
        duration(std::max(0.6, shape.duration_s / (user.speed * jitter(rng, 0.5 * var)))),
        warp(std::clamp(rng.normal(0, 0.25), -0.6, 0.6)),
        pause(rng.uniform() < user.pause_probability),
        pause_at(rng.uniform(0.2, 0.8)),
        pause_s(pause ? rng.uniform(0.3, 1.0) : 0.0),
        lead_s(rng.uniform(0.1, 0.4)),
        total(lead_s + duration + pause_s + rng.uniform(0.1, 0.4)) {}

  /// The gesture phase u ∈ [0, 1] at recording time `time`.
  [[nodiscard]] double phase(double time) const {
    double active = time - lead_s;
    if (pause && active > pause_at * duration)
      active = std::max(pause_at * duration, active - pause_s);
    const double tau = std::clamp(active / duration, 0.0, 1.0);
    return std::clamp(tau + warp * std::sin(2 * kPi * tau) / (2 * kPi), 0.0, 1.0);
  }
};

/// One sample of both hands at phase u: the canonical positions with tremor and drift, placed
/// by the execution, mirrored for a left-handed user; gripper and (noisy) force.
void sample_hands(const Shape& shape, const Execution& x, const SyntheticUser& user, double u,
                  Eigen::Vector3d (&drift)[2], Random& rng, TrajectorySample& s) {
  const Eigen::Vector3d canonical[2] = {shape.other(u), shape.dominant(u)};  // [left, right]
  const auto grip = shape.gripper(u);
  const auto force = shape.force(u);
  for (int hand = 0; hand < 2; ++hand) {
    Eigen::Vector3d p = canonical[hand];
    const double g = hand == kRight ? grip[0] : grip[1];
    const double f = hand == kRight ? force[0] : force[1];
    drift[hand] = 0.9 * drift[hand] +
                  0.3 * user.tremor_mm * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    p += user.tremor_mm * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) + drift[hand];
    Eigen::Vector3d world = x.origin + x.rotation * (x.scale * p);
    Eigen::Vector3d force_vec = (f > 0 ? f : 0.05 * std::abs(rng.normal())) * random_direction(rng);
    int slot = hand;
    if (user.left_handed) {
      world.x() = 2 * x.origin.x() - world.x();  // mirror about the user's midplane
      slot = 1 - hand;
    }
    InstrumentState& st = s.instrument[static_cast<std::size_t>(slot)];
    st.position_mm = world;
    st.force_n = force_vec;
    st.gripper = g;
  }
}

}  // namespace

Trajectory synthesize_demo(GestureKind kind, const SyntheticUser& user, int repetition,
                           const SynthOptions& options) {
  check_options(options, "SynthOptions");
  check_argument(user.scale > 0 && user.speed > 0 && user.tremor_mm >= 0 && user.variation >= 0,
                 "synthesize_demo: user '", user.name,
                 "' needs scale, speed > 0 and tremor, variation >= 0");
  Random rng(mix(mix(user.seed, static_cast<std::uint64_t>(kind)),
                 static_cast<std::uint64_t>(repetition)));
  const double var = user.variation;
  const Shape shape = gesture_shape(kind, rng, var);
  const Execution execution(user, shape, rng, var);
  const double dt = 1.0 / options.rate_hz;
  Eigen::Vector3d drift[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Trajectory t;
  for (int n = 0; n * dt <= execution.total; ++n) {
    const double time = n * dt;
    const double u = execution.phase(time);
    TrajectorySample s;
    s.time_s = time + 0.004 * rng.normal();  // sampling jitter
    if (n > 0) s.time_s = std::max(s.time_s, t.samples.back().time_s + 1e-4);
    sample_hands(shape, execution, user, u, drift, rng, s);
    t.samples.push_back(s);
  }
  return t;
}

std::vector<SyntheticDemo> synthesize_set(const std::vector<SyntheticUser>& users, int per_gesture,
                                          bool with_null, const SynthOptions& options) {
  check_argument(per_gesture >= 1, "synthesize_set: per_gesture must be >= 1, got ", per_gesture);
  const std::uint64_t total = static_cast<std::uint64_t>(users.size()) *
                              static_cast<std::uint64_t>(kGestureKinds + (with_null ? 1 : 0)) *
                              static_cast<std::uint64_t>(per_gesture);
  check_argument(total <= kMaxSyntheticDemos, "synthesize_set: ", total,
                 " demonstrations exceed the limit kMaxSyntheticDemos = ", kMaxSyntheticDemos);
  std::vector<SyntheticDemo> demos;
  for (const SyntheticUser& user : users) {
    for (int k = 0; k < kGestureKinds + (with_null ? 1 : 0); ++k) {
      for (int r = 0; r < per_gesture; ++r) {
        const auto kind = static_cast<GestureKind>(k);
        demos.push_back({kind, user.name, r, synthesize_demo(kind, user, r, options)});
      }
    }
  }
  return demos;
}

}  // namespace onlinesurg::gesture

namespace onlinesurg::gesture {

std::size_t write_synthetic_set(const std::filesystem::path& dir,
                                const std::vector<SyntheticDemo>& demos) {
  std::size_t files = 0;
  for (const SyntheticDemo& d : demos) {
    const std::filesystem::path folder = dir / d.user / to_string(d.kind);
    std::filesystem::create_directories(folder);
    char name[32];
    std::snprintf(name, sizeof name, "%03d.csv", d.repetition);
    write_trajectory_csv(folder / name, d.trajectory);
    ++files;
  }
  return files;
}

}  // namespace onlinesurg::gesture
