#pragma once
// A 2D vector of doubles: trivially copyable, so arrays of it stay plain structure-of-arrays
// columns that the force loop streams through.
#include <cmath>

namespace viscodem {

struct Vec2 {
    double x = 0.0;
    double y = 0.0;

    constexpr Vec2& operator+=(Vec2 o) {
        x += o.x;
        y += o.y;
        return *this;
    }
    constexpr Vec2& operator-=(Vec2 o) {
        x -= o.x;
        y -= o.y;
        return *this;
    }
    constexpr Vec2& operator*=(double s) {
        x *= s;
        y *= s;
        return *this;
    }
    friend constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
    friend constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
    friend constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
    friend constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
    friend constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
    friend constexpr Vec2 operator/(Vec2 a, double s) { return {a.x / s, a.y / s}; }
    friend constexpr bool operator==(Vec2, Vec2) = default;
};

constexpr double dot(Vec2 a, Vec2 b) {
    return a.x * b.x + a.y * b.y;
}
/// z-component of the 3D cross product: the 2D torque of force b at lever arm a.
constexpr double cross(Vec2 a, Vec2 b) {
    return a.x * b.y - a.y * b.x;
}
/// omega (along z) cross r: the velocity of a point at r on a body spinning at omega.
constexpr Vec2 cross(double omega, Vec2 r) {
    return {-omega * r.y, omega * r.x};
}
/// The normal turned a quarter counter-clockwise: the contact tangent.
constexpr Vec2 perp(Vec2 a) {
    return {-a.y, a.x};
}
inline double norm(Vec2 a) {
    return std::sqrt(dot(a, a));
}
constexpr double squared_norm(Vec2 a) {
    return dot(a, a);
}
inline Vec2 rotate(Vec2 a, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * a.x - s * a.y, s * a.x + c * a.y};
}

} // namespace viscodem
