// Geometric properties of the wire cross-section (SectionSpec, src/scene/scene.hpp).
#include <algorithm>
#include <cmath>

#include "src/scene/scene.hpp"

namespace tangle {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

double SectionSpec::area() const {
  if (kind == Kind::Circle) return kPi * diameter * diameter / 4;
  return width * thickness;
}

double SectionSpec::inertia_e1() const {
  if (kind == Kind::Circle) return kPi * std::pow(diameter, 4) / 64;
  return width * std::pow(thickness, 3) / 12;
}

double SectionSpec::inertia_e2() const {
  if (kind == Kind::Circle) return kPi * std::pow(diameter, 4) / 64;
  return thickness * std::pow(width, 3) / 12;
}

double SectionSpec::torsion_constant() const {
  if (kind == Kind::Circle) return kPi * std::pow(diameter, 4) / 32;
  // Saint-Venant's approximation for a solid rectangle, a the longer and b the shorter side.
  const double a = std::max(width, thickness), b = std::min(width, thickness);
  const double r = b / a;
  return a * b * b * b * (1.0 / 3.0 - 0.21 * r * (1 - std::pow(r, 4) / 12));
}

double SectionSpec::plastic_modulus() const {
  if (kind == Kind::Circle) return diameter * diameter * diameter / 6;
  return width * thickness * thickness / 4;
}

}  // namespace tangle
