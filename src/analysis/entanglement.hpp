#pragma once
// Reciprocal entanglement of staples through their nets.
//
// Nets. A staple's four backbone vertices are its tips T and elbows E: T_L, E_L, E_R, T_R.
// The quadrilateral (E_L, E_R, T_R, T_L), bounded by the crown, the legs and the line joining
// the tips, is split along its diagonal E_L-T_R into two triangles, the nets
// (E_L, E_R, T_R) and (E_L, T_R, T_L). Each triangle stays planar however the staple deforms,
// so the nets are built from the current positions of the vertex spheres.
//
// Piercing. The backbone of a staple is the polyline through its sphere centres in order.
// Staple j pierces staple i when a segment of j's backbone crosses one of i's nets. Staples i
// and j are entangled when j pierces i and i pierces j. Only neighbours are tested: staples
// whose centre (mean of its sphere centres) lies within the pinball, a sphere of the given
// radius around staple i's centre (the paper's pinball radius is twice the crown length).
//
// Staples are identified by their position in the StapleVertices vector given to
// entanglement(); each names the global sphere indices of one particle's vertices.
#include <array>
#include <utility>
#include <vector>

#include "src/core/state.hpp"

namespace tangle::analysis {

/// Global sphere indices of a staple's backbone vertices: tips and elbows.
struct StapleVertices {
  int tip_left = -1, elbow_left = -1, elbow_right = -1, tip_right = -1;
};

/// The vertex spheres of a staple (Particle::vertex_spheres: the builder puts a sphere on
/// every backbone vertex), as global sphere indices. Throws InputError for a particle whose
/// backbone is not a staple's four vertices.
StapleVertices staple_vertices(const System& system, int particle);

/// staple_vertices() of every particle, in particle order.
std::vector<StapleVertices> staple_vertices(const System& system);

/// A triangle with the normal (b - a) x (c - a) of its plane (zero for a triangle of zero
/// area) and the tolerance on the signed plane distance under which a point lies in it;
/// both are set by the constructor from the vertices.
struct Triangle {
  Triangle(const Vec3& a, const Vec3& b, const Vec3& c);
  Vec3 a, b, c;
  Vec3 normal;
  double in_plane;  ///< |normal| x 1e-9 x the longest edge, on the scale of normal . (x - a)
};

/// Does the segment [p, q] cross the closed triangle? Conventions: a segment lying in the
/// triangle's plane (within Triangle::in_plane) does not cross, so a triangle of zero area
/// and a segment of zero length are never crossed; points of the triangle's edges and
/// vertices, and segment end points on the triangle, count as crossings. The edge tests of
/// two triangles sharing an edge are exact negatives of each other, so a segment passing
/// from one side of both nets to the other across their common diagonal crosses at least one.
bool segment_crosses(const Triangle& triangle, const Vec3& p, const Vec3& q);

/// The two nets of a staple, (E_L, E_R, T_R) and (E_L, T_R, T_L), at the current positions.
std::array<Triangle, 2> staple_nets(const Spheres& spheres, const StapleVertices& staple);

/// Does a segment of particle `piercing`'s backbone cross one of the staple's nets?
bool pierces(const System& system, int piercing, const StapleVertices& staple);

/// Are staples a and b (particle indices) latched: does either one's backbone cross the other's
/// nets? The pair test's B holds on while it is latched to both A and C.
bool latched(const System& system, int a, int b);

struct EntanglementResult {
  std::vector<int> particle;               ///< particle of each staple analysed
  std::vector<int> count;                  ///< T_i: number of staples entangled with staple i
  std::vector<std::pair<int, int>> pairs;  ///< entangled pairs (i, j), i < j, sorted
  double mean = 0;                         ///< T_ave, the mean of T_i; 0 when no staple
};

/// Reciprocal entanglement of the staples whose vertices are given, among neighbours within
/// the pinball radius [m] (InputError unless positive and finite). Indices in the result are
/// positions in `staples`; each particle may appear once.
EntanglementResult entanglement(const System& system, const std::vector<StapleVertices>& staples,
                                double pinball_radius);

/// Histogram of T: element t is the number of staples with T_i = t (empty for no staple).
std::vector<int> entanglement_histogram(const std::vector<int>& count);

}  // namespace tangle::analysis
