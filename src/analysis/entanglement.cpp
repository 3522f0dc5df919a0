#include "src/analysis/entanglement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "src/core/errors.hpp"
#include "src/core/neighbours.hpp"
#include "src/core/text.hpp"

namespace tangle::analysis {
namespace {

/// Distance under which a point lies in a triangle's plane, relative to its longest edge.
constexpr double kInPlaneRelative = 1e-9;

/// Signed volume d . ((u - p) x (v - p)): the side of the directed edge u -> v on which the
/// line p + s d passes. Swapping u and v negates it exactly.
double edge_side(const Vec3& p, const Vec3& d, const Vec3& u, const Vec3& v) {
  return d.dot((u - p).cross(v - p));
}

/// Axis-aligned bounding box of the points added.
struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -Vec3::Constant(std::numeric_limits<double>::infinity());
  void add(const Vec3& x) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  bool overlaps(const Box& o) const { return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all(); }
};

/// Does a segment of the particle's backbone cross one of the nets?
bool backbone_crosses(const Spheres& spheres, const Particle& particle, const std::array<Triangle, 2>& nets) {
  const int end = particle.first_sphere + particle.sphere_count;
  for (int s = particle.first_sphere; s + 1 < end; ++s)
    for (const Triangle& net : nets)
      if (segment_crosses(net, spheres.x[s], spheres.x[s + 1])) return true;
  return false;
}

Vec3 particle_centre(const Spheres& spheres, const Particle& particle) {
  Vec3 sum = Vec3::Zero();
  for (int s = particle.first_sphere; s < particle.first_sphere + particle.sphere_count; ++s) sum += spheres.x[s];
  return sum / particle.sphere_count;
}

Box backbone_box(const Spheres& spheres, const Particle& particle) {
  Box box;
  for (int s = particle.first_sphere; s < particle.first_sphere + particle.sphere_count; ++s) box.add(spheres.x[s]);
  return box;
}

Box net_box(const std::array<Triangle, 2>& nets) {
  Box box;
  for (const Triangle& t : nets) {
    box.add(t.a);
    box.add(t.b);
    box.add(t.c);
  }
  return box;
}

/// The particle that owns all four vertex spheres; InvariantError otherwise.
int owning_particle(const System& system, const StapleVertices& v) {
  const int n = static_cast<int>(system.spheres.size());
  for (int s : {v.tip_left, v.elbow_left, v.elbow_right, v.tip_right})
    TANGLE_CHECK(s >= 0 && s < n, "staple vertex sphere " + std::to_string(s) + " out of range");
  const int p = system.spheres.particle[v.tip_left];
  for (int s : {v.elbow_left, v.elbow_right, v.tip_right})
    TANGLE_CHECK(system.spheres.particle[s] == p, "staple vertex spheres belong to different particles");
  return p;
}

}  // namespace

StapleVertices staple_vertices(const System& system, int particle) {
  TANGLE_CHECK(particle >= 0 && particle < static_cast<int>(system.particles.size()),
               "particle index " + std::to_string(particle) + " out of range");
  const Particle& p = system.particles[particle];
  if (p.vertex_spheres.size() != 4)
    throw InputError("particle '" + p.name + "' (shape '" + p.shape + "') is not a staple: its backbone has " +
                     std::to_string(p.vertex_spheres.size()) + " vertices, a staple's has 4");
  const std::vector<int>& v = p.vertex_spheres;
  return {p.first_sphere + v[0], p.first_sphere + v[1], p.first_sphere + v[2], p.first_sphere + v[3]};
}

std::vector<StapleVertices> staple_vertices(const System& system) {
  std::vector<StapleVertices> out;
  out.reserve(system.particles.size());
  for (std::size_t p = 0; p < system.particles.size(); ++p)
    out.push_back(staple_vertices(system, static_cast<int>(p)));
  return out;
}

Triangle::Triangle(const Vec3& a_, const Vec3& b_, const Vec3& c_)
    : a(a_), b(b_), c(c_), normal((b_ - a_).cross(c_ - a_)) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  in_plane = normal.norm() * kInPlaneRelative * longest;
}

bool segment_crosses(const Triangle& t, const Vec3& p, const Vec3& q) {
  const double sp = t.normal.dot(p - t.a), sq = t.normal.dot(q - t.a);
  const bool p_in = std::abs(sp) <= t.in_plane, q_in = std::abs(sq) <= t.in_plane;
  if (p_in && q_in) return false;                           // in the plane, or no plane at all
  if (!p_in && !q_in && (sp > 0) == (sq > 0)) return false;  // both ends on one side
  // The segment meets the plane: it crosses the triangle where its line does.
  const Vec3 d = q - p;
  const double ab = edge_side(p, d, t.a, t.b), bc = edge_side(p, d, t.b, t.c), ca = edge_side(p, d, t.c, t.a);
  return (ab >= 0 && bc >= 0 && ca >= 0) || (ab <= 0 && bc <= 0 && ca <= 0);
}

std::array<Triangle, 2> staple_nets(const Spheres& spheres, const StapleVertices& v) {
  const Vec3 &tl = spheres.x[v.tip_left], &el = spheres.x[v.elbow_left], &er = spheres.x[v.elbow_right],
             &tr = spheres.x[v.tip_right];
  return {Triangle(el, er, tr), Triangle(el, tr, tl)};
}

bool pierces(const System& system, int piercing, const StapleVertices& staple) {
  owning_particle(system, staple);  // checks the vertex indices
  TANGLE_CHECK(piercing >= 0 && piercing < static_cast<int>(system.particles.size()),
               "particle index " + std::to_string(piercing) + " out of range");
  return backbone_crosses(system.spheres, system.particles[piercing], staple_nets(system.spheres, staple));
}

bool latched(const System& system, int a, int b) {
  return pierces(system, a, staple_vertices(system, b)) || pierces(system, b, staple_vertices(system, a));
}

EntanglementResult entanglement(const System& system, const std::vector<StapleVertices>& staples,
                                double pinball_radius) {
  if (!(pinball_radius > 0 && std::isfinite(pinball_radius)))
    throw InputError("entanglement: pinball radius " + number_text(pinball_radius) +
                     " must be positive and finite");
  const Spheres& spheres = system.spheres;
  const int n = static_cast<int>(staples.size());
  EntanglementResult out;
  out.particle.resize(n);
  out.count.assign(n, 0);
  std::vector<bool> seen(system.particles.size(), false);
  std::vector<std::array<Triangle, 2>> nets;
  std::vector<Box> nets_box(n), backbone(n);
  std::vector<Vec3> centre(n);
  nets.reserve(n);
  for (int i = 0; i < n; ++i) {
    const int p = out.particle[i] = owning_particle(system, staples[i]);
    TANGLE_CHECK(!seen[p], "particle " + std::to_string(p) + " is given twice for entanglement");
    seen[p] = true;
    const Particle& particle = system.particles[p];
    nets.push_back(staple_nets(spheres, staples[i]));
    nets_box[i] = net_box(nets[i]);
    backbone[i] = backbone_box(spheres, particle);
    centre[i] = particle_centre(spheres, particle);
  }

  // A backbone can cross a net only where their bounding boxes overlap.
  auto pierces_net = [&](int piercing, int pierced) {
    return backbone[piercing].overlaps(nets_box[pierced]) &&
           backbone_crosses(spheres, system.particles[out.particle[piercing]], nets[pierced]);
  };
  for (const auto& [i, j] : pairs_within(centre, pinball_radius)) {
    if (!pierces_net(j, i) || !pierces_net(i, j)) continue;
    out.pairs.emplace_back(i, j);
    ++out.count[i];
    ++out.count[j];
  }
  if (n > 0) {
    long total = 0;
    for (int t : out.count) total += t;
    out.mean = double(total) / n;
  }
  return out;
}

std::vector<int> entanglement_histogram(const std::vector<int>& count) {
  std::vector<int> histogram;
  for (int t : count) {
    TANGLE_CHECK(t >= 0, "negative entanglement count");
    if (t >= static_cast<int>(histogram.size())) histogram.resize(t + 1, 0);
    ++histogram[t];
  }
  return histogram;
}

}  // namespace tangle::analysis
