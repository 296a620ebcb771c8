#pragma once
/// \file
/// Plain 3-vector of doubles with the few operations DEM needs. Trivially copyable, usable
/// on host and device.
#include <cmath>

#include "rubble/core/hd.hpp"

namespace rubble {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

/// N values of T that their user writes before it reads them, left uninitialized: an array of a
/// type with default member initializers (Vec3) is zeroed whole wherever it is declared, which
/// cost a memset in every call of the force loop's wall contacts.
template <class T, int N> struct Uninit {
  union Slot {
    T v;
    RUBBLE_HD Slot() {}
  } a[N];
  RUBBLE_HD T& operator[](int q) { return a[q].v; }
  RUBBLE_HD const T& operator[](int q) const { return a[q].v; }
};

RUBBLE_HD Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
RUBBLE_HD Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
RUBBLE_HD Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
RUBBLE_HD Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
RUBBLE_HD Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
RUBBLE_HD Vec3& operator+=(Vec3& a, Vec3 b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
RUBBLE_HD Vec3& operator-=(Vec3& a, Vec3 b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
RUBBLE_HD double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
RUBBLE_HD Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
RUBBLE_HD double norm2(Vec3 a) { return dot(a, a); }
RUBBLE_HD double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
RUBBLE_HD bool operator==(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

} // namespace rubble
