#pragma once
/// \file
/// Prescribed rigid motion of machine parts. A part's pose at time t is computed from its
/// motion laws directly (never by accumulating increments), so it is exact for any time step
/// and a restart needs no motion state.
///
/// Convention: a part's geometry is given (imported) in world coordinates at its rest pose;
/// the pose maps a rest point x to R x + d. Every law is written in world coordinates of the
/// rest pose. Laws listed one after another compose: the first acts first, the next moves
/// the result (so a swing about a pivot followed by a translation moves the pivot too).
#include <array>
#include <limits>
#include <vector>

#include "rubble/core/hd.hpp"
#include "rubble/core/vec3.hpp"

namespace rubble {

/// Row-major 3x3 matrix.
struct Mat3 {
  std::array<double, 9> a{1, 0, 0, 0, 1, 0, 0, 0, 1};
  RUBBLE_HD double operator()(int r, int c) const { return a[3 * r + c]; }
  RUBBLE_HD double& operator()(int r, int c) { return a[3 * r + c]; }
};

RUBBLE_HD Vec3 operator*(const Mat3& m, Vec3 v) {
  return {m.a[0] * v.x + m.a[1] * v.y + m.a[2] * v.z, m.a[3] * v.x + m.a[4] * v.y + m.a[5] * v.z,
          m.a[6] * v.x + m.a[7] * v.y + m.a[8] * v.z};
}
Mat3 operator*(const Mat3& p, const Mat3& q);
Mat3 transpose(const Mat3& m);
/// Rotation by `angle` [rad] about the unit vector `axis` (right hand).
Mat3 rotation_matrix(Vec3 axis, double angle);
/// Rotation angle of R in [0, pi] (from its trace).
double rotation_angle(const Mat3& r);

/// A rigid pose and its first two time derivatives. A rest point x is at R x + d; a body
/// point now at p moves with u(p) = v + w x (p - d) and accelerates with
/// a(p) = acc + alpha x (p - d) + w x (w x (p - d)).
struct RigidState {
  Mat3 rot;
  Vec3 d;     ///< image of the rest-frame origin [m]
  Vec3 w;     ///< angular velocity [rad/s]
  Vec3 v;     ///< velocity of the point at d [m/s]
  Vec3 alpha; ///< angular acceleration [rad/s^2]
  Vec3 acc;   ///< acceleration of the point at d [m/s^2]
};

RUBBLE_HD Vec3 point_velocity(const RigidState& s, Vec3 p) { return s.v + cross(s.w, p - s.d); }
Vec3 point_acceleration(const RigidState& s, Vec3 p);
/// outer after inner: x -> outer(inner(x)), with velocities and accelerations.
RigidState compose(const RigidState& outer, const RigidState& inner);
/// A rotation by theta about the axis through `point` with angular rate theta_dot and
/// angular acceleration theta_ddot (all about `axis`, a unit vector).
RigidState rotation_about(Vec3 point, Vec3 axis, double theta, double theta_dot, double theta_ddot);

enum class MotionKind : unsigned char {
  Rotation,    ///< about `axis` through `point` at `rate` rad/s, reached linearly over `ramp`
  Translation, ///< at `velocity`
  Oscillation, ///< d = amplitude sin(2 pi f s + phase) along `axis` (centred on the rest pose)
  Swing,       ///< about `axis` through `point` between angles `angle_min` and `angle_max`:
               ///< theta = mid - half cos(2 pi f s + phase), so it starts at angle_min
};

struct MotionLaw {
  MotionKind kind = MotionKind::Rotation;
  Vec3 axis{0, 0, 1};     ///< unit vector
  Vec3 point{};           ///< rotation/swing: a point on the axis [m]
  double rate = 0;        ///< rotation: angular velocity [rad/s] (signed, right hand about axis)
  double ramp = 0;        ///< rotation: time to reach `rate` from rest [s]
  Vec3 velocity{};        ///< translation [m/s]
  double amplitude = 0;   ///< oscillation [m]
  double frequency = 0;   ///< oscillation, swing [Hz]
  double phase = 0;       ///< oscillation, swing [rad]
  double angle_min = 0, angle_max = 0; ///< swing [rad], from the rest pose
  double start = 0;       ///< the law acts from this time [s] ...
  double stop = std::numeric_limits<double>::infinity(); ///< ... to this one, then holds its pose
};

/// Pose of one law at time t.
RigidState evaluate(const MotionLaw& law, double t);
/// Pose of laws applied in order (identity for none).
RigidState evaluate(const std::vector<MotionLaw>& laws, double t);
/// Whether a law list leaves the part at rest for all time.
bool is_static(const std::vector<MotionLaw>& laws);

/// Swing angle that puts a point at a given distance from a plane: the rest point `p`
/// rotated about (`pivot`, `axis`) by the returned angle lies `gap` from the plane through
/// `plane_point` with unit normal `plane_normal` (signed distance along the normal). Solved
/// on [-pi/2, pi/2] around the rest pose; throws InputError when the gap is out of reach.
double swing_angle_for_gap(Vec3 pivot, Vec3 axis, Vec3 p, Vec3 plane_point, Vec3 plane_normal, double gap);

} // namespace rubble
