#pragma once
// Lanes: kLanes doubles that one arithmetic operation treats at once (SIMD), as a scalar
// type for the templated kernels (docs/design.md §5.9). Every operation is the IEEE
// operation lane by lane, so a kernel run on Lanes gives, in each lane, the bits the same
// kernel gives on double. Lanes has no comparisons: a kernel branches on its inputs per lane,
// before it runs on Lanes.
#include <cmath>

#include "src/core/types.hpp"

namespace tangle {

inline constexpr int kLanes = 8;

struct Lanes {
  using Raw = double __attribute__((vector_size(kLanes * sizeof(double))));
  // Aligned to its size whatever the target: a kernel cloned for a wider instruction set
  // reads the same objects as the baseline code.
  alignas(sizeof(Raw)) Raw v;

  Lanes() : v{} {}
  Lanes(double x) : v(x - Raw{}) {}  // NOLINT: implicit, as a scalar's. x - 0 keeps -0.
  explicit Lanes(Raw r) : v(r) {}

  double operator[](int l) const { return v[l]; }
  void set(int l, double x) { v[l] = x; }

  Lanes& operator+=(const Lanes& o) { v += o.v; return *this; }
  Lanes& operator-=(const Lanes& o) { v -= o.v; return *this; }
  Lanes& operator*=(const Lanes& o) { v *= o.v; return *this; }
  Lanes& operator/=(const Lanes& o) { v /= o.v; return *this; }
  friend Lanes operator+(Lanes a, const Lanes& b) { return a += b; }
  friend Lanes operator-(Lanes a, const Lanes& b) { return a -= b; }
  friend Lanes operator*(Lanes a, const Lanes& b) { return a *= b; }
  friend Lanes operator/(Lanes a, const Lanes& b) { return a /= b; }
  friend Lanes operator-(const Lanes& a) { return Lanes(-a.v); }
  friend Lanes operator+(const Lanes& a) { return a; }
};

/// Lane-wise correctly rounded square root.
inline Lanes sqrt(const Lanes& a) {
  Lanes r;
  for (int l = 0; l < kLanes; ++l) r.v[l] = std::sqrt(a.v[l]);
  return r;
}

/// Lane l of a vector of Lanes.
template <int N>
Eigen::Matrix<double, N, 1> lane(const Eigen::Matrix<Lanes, N, 1>& m, int l) {
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k) out[k] = m[k][l];
  return out;
}

}  // namespace tangle

namespace Eigen {

/// Lanes as an Eigen scalar: real, signed, costed as one double.
template <>
struct NumTraits<tangle::Lanes> : NumTraits<double> {
  using Real = tangle::Lanes;
  using NonInteger = tangle::Lanes;
  using Nested = tangle::Lanes;
  using Literal = tangle::Lanes;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1, AddCost = 1, MulCost = 1 };
};

}  // namespace Eigen
