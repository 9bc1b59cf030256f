#include "coupling/sphere_membrane_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>

#include <omp.h>

#include "dem/contact_law.h"

namespace demfe::coupling {

namespace {
// Below this many candidate triangles in all the narrow phase runs on one thread: a thread team
// costs a few microseconds, a candidate about 0.1 microsecond.
constexpr std::size_t kParallelCandidates = 2048;
}  // namespace

ClosestPoint closest_point_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson §5.1.5: test the Voronoi regions of the vertices, then of the edges, else the face.
  // d1..d6 are projections of x onto the edges from each vertex; va, vb, vc are (scaled)
  // barycentric coordinates, whose sign tells on which side of an edge's region x lies.
  using R = ClosestPoint::Region;
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 ap = x - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, {{1.0, 0.0, 0.0}}, R::vertex, {{0, -1}}};

  const Vec3 bp = x - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, {{0.0, 1.0, 0.0}}, R::vertex, {{1, -1}}};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {{1.0 - v, v, 0.0}}, R::edge, {{0, 1}}};
  }

  const Vec3 cp = x - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, {{0.0, 0.0, 1.0}}, R::vertex, {{2, -1}}};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {{1.0 - w, 0.0, w}}, R::edge, {{0, 2}}};
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {{0.0, 1.0 - w, w}}, R::edge, {{1, 2}}};
  }

  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a + v * ab + w * ac, {{1.0 - v - w, v, w}}, R::face, {{-1, -1}}};
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SphereMembraneSettings." + what);
}

// Feature of the mesh that a closest point lies on, in global terms: face = triangle id,
// edge = sorted node pair, vertex = node (second entry unused).
struct Feature {
  ClosestPoint::Region region;
  unsigned a, b;
};

struct Candidate {
  unsigned triangle;
  ClosestPoint cp;
  double distance;  // |x - cp| [m]
  Feature feature;
};

Feature feature_of(unsigned t, const std::array<unsigned, 3>& tri, const ClosestPoint& cp) {
  switch (cp.region) {
    case ClosestPoint::Region::face:
      return {cp.region, t, 0u};
    case ClosestPoint::Region::edge: {
      const unsigned i = tri[static_cast<std::size_t>(cp.local[0])];
      const unsigned j = tri[static_cast<std::size_t>(cp.local[1])];
      return {cp.region, std::min(i, j), std::max(i, j)};
    }
    case ClosestPoint::Region::vertex:
      break;
  }
  return {cp.region, tri[static_cast<std::size_t>(cp.local[0])], 0u};
}

bool contains(const std::array<unsigned, 3>& tri, unsigned node) {
  return tri[0] == node || tri[1] == node || tri[2] == node;
}

// Does triangle `tri` contain the edge or vertex f?
bool contains(const std::array<unsigned, 3>& tri, const Feature& f) {
  if (f.region == ClosestPoint::Region::edge) return contains(tri, f.a) && contains(tri, f.b);
  return contains(tri, f.a);
}

// Strict total order of the contacts of one sphere: nearer first; at equal distance a face before
// an edge before a vertex (the enum order), then by key and candidate index, so that of two
// contacts that could each shadow the other exactly one survives.
bool precedes(const std::vector<Candidate>& c, std::size_t i, std::size_t j) {
  const auto key = [&](std::size_t k) {
    return std::make_tuple(c[k].distance, static_cast<int>(c[k].feature.region), c[k].feature.a,
                           c[k].feature.b, k);
  };
  return key(i) < key(j);
}

// Teschner et al. (2003), "Optimized spatial hashing for collision detection of deformable
// objects": XOR of the cell coordinates times large primes.
std::uint64_t cell_hash(std::int64_t i, std::int64_t j, std::int64_t k) {
  return (static_cast<std::uint64_t>(i) * 73856093u) ^ (static_cast<std::uint64_t>(j) * 19349663u) ^
         (static_cast<std::uint64_t>(k) * 83492791u);
}

// Calls visit(hash) for every grid cell that the box [lo, hi] overlaps.
template <class Visit>
void for_each_cell(const Vec3& lo, const Vec3& hi, const Vec3& origin, double cell, Visit&& visit) {
  const Eigen::Array3d a = ((lo - origin) / cell).array().floor();
  const Eigen::Array3d b = ((hi - origin) / cell).array().floor();
  const auto i0 = static_cast<std::int64_t>(a[0]), i1 = static_cast<std::int64_t>(b[0]);
  const auto j0 = static_cast<std::int64_t>(a[1]), j1 = static_cast<std::int64_t>(b[1]);
  const auto k0 = static_cast<std::int64_t>(a[2]), k1 = static_cast<std::int64_t>(b[2]);
  for (std::int64_t i = i0; i <= i1; ++i)
    for (std::int64_t j = j0; j <= j1; ++j)
      for (std::int64_t k = k0; k <= k1; ++k) visit(cell_hash(i, j, k));
}

}  // namespace

SphereMembraneContact::SphereMembraneContact(const SphereMembraneSettings& s) : settings_(s) {
  require(s.normal_stiffness > 0.0 && std::isfinite(s.normal_stiffness),
          "normal_stiffness must be positive and finite [N/m]");
  require(s.shear_stiffness >= 0.0 && std::isfinite(s.shear_stiffness),
          "shear_stiffness must be >= 0 and finite [N/m] (0: equal to normal_stiffness)");
  require(s.friction >= 0.0 && std::isfinite(s.friction), "friction must be >= 0 and finite");
  require(s.viscous_ratio >= 0.0 && std::isfinite(s.viscous_ratio),
          "viscous_ratio must be >= 0 and finite");
  require(s.skin_fraction >= 0.0 && std::isfinite(s.skin_fraction),
          "skin_fraction must be >= 0 and finite (a fraction of the smallest radius)");
  if (settings_.shear_stiffness == 0.0) settings_.shear_stiffness = settings_.normal_stiffness;
}

void SphereMembraneContact::build_grid(const MembraneSurface& surface, double inflation, double r_max) {
  const auto& x = *surface.positions;
  const auto& tris = *surface.triangles;
  TriangleGrid& g = grid_;
  const std::size_t nt = tris.size();
  g.box_min.resize(nt);
  g.box_max.resize(nt);
  g.visited.assign(nt, 0);
  double extent_sum = 0.0;
  g.origin = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3& a = x[tris[t][0]];
    const Vec3& b = x[tris[t][1]];
    const Vec3& c = x[tris[t][2]];
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    extent_sum += (hi - lo).maxCoeff();
    g.box_min[t] = lo.array() - inflation;
    g.box_max[t] = hi.array() + inflation;
    g.origin = g.origin.cwiseMin(g.box_min[t]);
  }
  // Cell edge = mean inflated box size: a triangle box then covers about 2^3 cells and, as the
  // cell is at least 2 r_max, a sphere box covers at most 2^3 cells, so building and querying are
  // both linear in the number of triangles and particles.
  g.cell = std::max(extent_sum / static_cast<double>(nt) + 2.0 * inflation, 2.0 * r_max);
  if (!(g.cell > 0.0)) g.cell = 1.0;  // all nodes coincide and no particle has a radius

  const auto cells_of = [&](std::size_t t, auto&& visit) {
    for_each_cell(g.box_min[t], g.box_max[t], g.origin, g.cell, visit);
  };
  std::size_t entries = 0;
  for (std::size_t t = 0; t < nt; ++t) cells_of(t, [&](std::uint64_t) { ++entries; });
  // At most half the buckets filled keeps hash collisions (extra candidates) rare.
  std::uint64_t buckets = 1;
  while (buckets < 2 * entries) buckets <<= 1;
  g.mask = buckets - 1;
  g.start.assign(buckets + 1, 0);
  for (std::size_t t = 0; t < nt; ++t)
    cells_of(t, [&](std::uint64_t h) { ++g.start[(h & g.mask) + 1]; });
  for (std::uint64_t b = 0; b < buckets; ++b) g.start[b + 1] += g.start[b];
  g.triangles.resize(entries);
  // Fill with start[b] as the cursor of bucket b; afterwards start[b] holds the old start[b + 1],
  // and one shift restores the offsets.
  for (std::size_t t = 0; t < nt; ++t)
    cells_of(
        t, [&](std::uint64_t h) { g.triangles[g.start[h & g.mask]++] = static_cast<unsigned>(t); });
  for (std::uint64_t b = buckets; b > 0; --b) g.start[b] = g.start[b - 1];
  g.start[0] = 0;
}

bool SphereMembraneContact::lists_hold(const dem::ParticleStore& p, const MembraneSurface& surface) const {
  const CandidateLists& l = lists_;
  const std::vector<Vec3>& nodes = *surface.positions;
  if (l.global_id.size() != p.size() || l.node_position.size() != nodes.size() ||
      l.triangle_count != surface.triangles->size())
    return false;
  double particle_move2 = 0.0, node_move2 = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.global_id[i] != l.global_id[i] || p.radius[i] != l.radius[i]) return false;
    particle_move2 = std::max(particle_move2, (p.position[i] - l.particle_position[i]).squaredNorm());
  }
  for (std::size_t n = 0; n < nodes.size(); ++n)
    node_move2 = std::max(node_move2, (nodes[n] - l.node_position[n]).squaredNorm());
  return std::sqrt(particle_move2) + std::sqrt(node_move2) <= l.skin;
}

void SphereMembraneContact::build_lists(const dem::ParticleStore& p, const MembraneSurface& surface) {
  CandidateLists& l = lists_;
  l.skin = settings_.skin_fraction * p.min_radius();
  build_grid(surface, l.skin, p.max_radius());
  TriangleGrid& g = grid_;
  l.start.assign(1, 0);
  l.triangles.clear();
  const std::vector<Vec3>& nodes = *surface.positions;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 lo = p.position[i].array() - p.radius[i], hi = p.position[i].array() + p.radius[i];
    // (r + skin)^2, with a relative margin of 1e-12 for the round-off of the distance.
    const double reach2 = (p.radius[i] + l.skin) * (p.radius[i] + l.skin) * (1.0 + 1e-12);
    const std::size_t first = l.triangles.size();
    for_each_cell(lo, hi, g.origin, g.cell, [&](std::uint64_t h) {
      const std::uint64_t b = h & g.mask;
      for (std::size_t e = g.start[b]; e < g.start[b + 1]; ++e) {
        const unsigned t = g.triangles[e];
        if (g.visited[t] == i + 1) continue;
        g.visited[t] = i + 1;
        if ((lo.array() > g.box_max[t].array()).any() || (hi.array() < g.box_min[t].array()).any()) continue;
        // Only a triangle within r + skin of the centre can come within r before the lists are
        // rebuilt: the distance of a point to a triangle changes by no more than the point's
        // displacement plus the largest displacement of the triangle's nodes (each point of the
        // triangle is a convex combination of them), and lists_hold bounds that sum by the skin.
        // The box test above lets through triangles up to sqrt(3)(r + skin) + the box diagonal
        // away; this keeps the narrow phase to the ones that matter.
        const auto& tri = (*surface.triangles)[t];
        const Vec3& x = p.position[i];
        const Vec3 cp = closest_point_on_triangle(x, nodes[tri[0]], nodes[tri[1]], nodes[tri[2]]).point;
        if ((x - cp).squaredNorm() > reach2) continue;
        l.triangles.push_back(t);
      }
    });
    // Ascending triangle order: the narrow phase then sees the same candidates in the same order
    // whenever the lists were built, so the forces do not depend on the skin.
    std::sort(l.triangles.begin() + static_cast<std::ptrdiff_t>(first), l.triangles.end());
    l.start.push_back(l.triangles.size());
  }
  l.global_id = p.global_id;
  l.radius = p.radius;
  l.particle_position = p.position;
  l.node_position = *surface.positions;
  l.triangle_count = surface.triangles->size();
  ++list_builds_;
}

namespace {
// The contacts of particle i with the triangles [first, last) of its candidate list, appended to
// out; returns the penetration message if its centre has crossed the membrane (empty if not).
std::string narrow_phase(std::size_t i, const dem::ParticleStore& p, const MembraneSurface& surface,
                         const unsigned* first, const unsigned* last, std::vector<Candidate>& candidates,
                         std::vector<MembraneContactGeometry>& out) {
  const auto& xn = *surface.positions;
  const auto& tris = *surface.triangles;
  const Vec3& x = p.position[i];
  const double r = p.radius[i];

  // Narrow phase: of the particle's candidate triangles, those whose box overlaps the sphere
  // box, and of these the ones closer than r. That reach also serves the penetration check:
  // a centre that crosses the membrane passes through it, so in the first step beyond it (a
  // step moves a grain far less than r) its nearest triangle and all that share the nearest
  // feature are closer than r.
  candidates.clear();
  const Vec3 lo = x.array() - r, hi = x.array() + r;
  for (const unsigned* e = first; e != last; ++e) {
    const unsigned t = *e;
    const auto& tri = tris[t];
    const Vec3& a = xn[tri[0]];
    const Vec3& b = xn[tri[1]];
    const Vec3& c = xn[tri[2]];
    if ((lo.array() > a.cwiseMax(b).cwiseMax(c).array()).any() ||
        (hi.array() < a.cwiseMin(b).cwiseMin(c).array()).any())
      continue;
    const ClosestPoint cp = closest_point_on_triangle(x, a, b, c);
    const double distance2 = (x - cp.point).squaredNorm();
    if (!(distance2 < r * r)) continue;
    candidates.push_back({t, cp, std::sqrt(distance2), feature_of(t, tri, cp)});
  }
  if (candidates.empty()) return {};

  // Penetration: the centre is outside if it lies on the outer side of its closest triangle.
  // Where the closest point is a shared edge or vertex, all triangles around it are equally
  // close and the side is judged against their angle-weighted pseudo-normal (Baerentzen &
  // Aanaes 2005: weight = the triangle's angle at the vertex; pi for an edge, i.e. equal
  // weights), which gives the correct sign at any interior edge or vertex of the mesh.
  std::size_t nearest = 0;
  for (std::size_t k = 1; k < candidates.size(); ++k)
    if (candidates[k].distance < candidates[nearest].distance) nearest = k;
  const double d_min = candidates[nearest].distance;
  const double tie = 1e-12 * (d_min + r);  // round-off of |x - cp| for the same point
  Vec3 pseudo_normal = Vec3::Zero();
  for (const Candidate& c : candidates) {
    if (c.distance > d_min + tie) continue;
    const auto& tri = tris[c.triangle];
    const Vec3 n = (xn[tri[1]] - xn[tri[0]]).cross(xn[tri[2]] - xn[tri[0]]).normalized();
    double w = M_PI;
    if (c.cp.region == ClosestPoint::Region::vertex) {
      const auto l = static_cast<std::size_t>(c.cp.local[0]);
      const Vec3 e1 = xn[tri[(l + 1) % 3]] - xn[tri[l]], e2 = xn[tri[(l + 2) % 3]] - xn[tri[l]];
      w = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
    }
    pseudo_normal += w * n;
  }
  if ((x - candidates[nearest].cp.point).dot(pseudo_normal) > 0.0) {
    std::ostringstream msg;
    msg.precision(9);
    msg << "sphere-membrane contact: particle " << p.global_id[i] << " at (" << x.x() << ", " << x.y() << ", "
        << x.z() << ") m has its centre outside the membrane, " << d_min << " m beyond triangle "
        << candidates[nearest].triangle;
    return msg.str();
  }

  // De-duplication, over the contacts in the strict order `precedes`:
  //  1. an edge or vertex contact is dropped if a triangle containing that feature has a
  //     preceding contact. A triangle containing the feature is never farther than it, so
  //     this keeps one contact per feature key, drops an edge or vertex whenever a face around
  //     it is in contact, and drops the far edges of a flat fan whose own triangles see a
  //     nearer point;
  //  2. any contact is dropped if a preceding one has the same closest point (within
  //     `same_point`). Rule 1 decides by distance, which cannot separate points that are
  //     closer than sqrt(round-off) d ~ 1e-8 d (|x - y|^2 >= d_T^2 + |y - cp_T|^2 for y on
  //     T), such as two triangles that both classify a point on their shared edge as "face".
  // Together a sphere on a flat patch of the mesh has exactly one contact wherever it is.
  const double same_point = 1e-6 * r;
  std::size_t deepest = candidates.size(), deepest_contact = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    bool keep = true;
    for (std::size_t o = 0; o < candidates.size() && keep; ++o) {
      if (o == k || !precedes(candidates, o, k)) continue;
      const bool shadows =
          c.feature.region != ClosestPoint::Region::face && contains(tris[candidates[o].triangle], c.feature);
      keep = !shadows && (candidates[o].cp.point - c.cp.point).norm() > same_point;
    }
    if (!keep) continue;
    if (deepest == candidates.size() || precedes(candidates, k, deepest)) {
      deepest = k;
      deepest_contact = out.size();
    }
    const auto& tri = tris[c.triangle];
    // Normal from the membrane (body A) to the sphere (body B); for a centre on the surface
    // itself, the inward normal of the triangle.
    const Vec3 normal = c.distance > 0.0
                            ? Vec3((x - c.cp.point) / c.distance)
                            : Vec3(-(xn[tri[1]] - xn[tri[0]]).cross(xn[tri[2]] - xn[tri[0]]).normalized());
    out.push_back({i, c.triangle, c.cp.point, c.cp.weights, normal, c.distance, false});
  }
  // With several contacts (the sphere in a concave fold of the membrane) the friction history
  // belongs to the deepest one and the others are frictionless: one shear history per (sphere,
  // membrane) pair, as the history key prescribes.
  if (deepest != candidates.size()) out[deepest_contact].frictional = true;
  return {};
}
}  // namespace

void SphereMembraneContact::find_contacts(const dem::ParticleStore& p, const MembraneSurface& surface) {
  // The narrow phase is independent per particle: each thread takes a contiguous range of
  // particles holding an equal share of the candidate triangles, and the ranges are read back
  // in order, so the contacts come out as a serial sweep would give them.
  const std::size_t total = lists_.triangles.size();
  const int threads = total > kParallelCandidates ? std::max(1, omp_get_max_threads()) : 1;
  found_.resize(static_cast<std::size_t>(threads));
  for (ThreadContacts& f : found_) {
    f.contacts.clear();
    f.penetration.clear();
  }
  const auto sweep = [&](std::size_t t) {
    const auto share = [&](std::size_t k) {
      // The first particle whose candidates begin at or after k/threads of the total.
      const std::size_t target = total * k / static_cast<std::size_t>(threads);
      return static_cast<std::size_t>(std::lower_bound(lists_.start.begin(), lists_.start.end() - 1, target) -
                                      lists_.start.begin());
    };
    const std::size_t begin = t == 0 ? 0 : share(t), end = t + 1 == found_.size() ? p.size() : share(t + 1);
    std::vector<Candidate> candidates;
    ThreadContacts& out = found_[t];
    for (std::size_t i = begin; i < end && out.penetration.empty(); ++i)
      if (lists_.start[i] != lists_.start[i + 1])
        out.penetration = narrow_phase(i, p, surface, lists_.triangles.data() + lists_.start[i],
                                       lists_.triangles.data() + lists_.start[i + 1], candidates, out.contacts);
  };
  if (threads == 1) {
    sweep(0);
  } else {
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (int t = 0; t < threads; ++t) sweep(static_cast<std::size_t>(t));
  }
  // The first particle, in index order, whose centre has crossed the membrane.
  for (const ThreadContacts& f : found_)
    if (!f.penetration.empty()) throw MembranePenetration(f.penetration);
}

void SphereMembraneContact::compute(dem::ParticleStore& p, const MembraneSurface& surface,
                                    double dt, std::vector<Vec3>& nodal_forces) {
  if (!surface.positions || !surface.velocities || !surface.masses || !surface.triangles)
    throw std::invalid_argument(
        "SphereMembraneContact::compute: the surface needs positions, "
        "velocities, masses and triangles");
  const auto& xn = *surface.positions;
  const auto& vn = *surface.velocities;
  const auto& mn = *surface.masses;
  const auto& tris = *surface.triangles;
  const std::size_t nodes = xn.size();
  if (vn.size() != nodes || mn.size() != nodes)
    throw std::invalid_argument(
        "SphereMembraneContact::compute: positions, velocities and masses "
        "of the surface differ in size");
  for (const auto& t : tris)
    if (t[0] >= nodes || t[1] >= nodes || t[2] >= nodes)
      throw std::invalid_argument(
          "SphereMembraneContact::compute: a triangle names a node beyond "
          "the surface's node count");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("SphereMembraneContact::compute: dt must be positive and finite");

  ++step_;
  nodal_forces.assign(nodes, Vec3::Zero());
  nodal_normal_forces_.assign(nodes, 0.0);
  grain_contacts_.clear();
  contact_count_ = 0;
  normal_force_sum_ = strain_energy_ = slip_dissipation_ = 0.0;

  if (!p.empty() && !tris.empty()) {
    if (!lists_hold(p, surface)) build_lists(p, surface);
    find_contacts(p, surface);
    const dem::Coefficients friction_coefficients{settings_.normal_stiffness,
                                                  settings_.shear_stiffness};
    const dem::Coefficients normal_only{settings_.normal_stiffness, 0.0};

    // The forces, serially in particle order (the friction histories live in one map, and the
    // nodal sums then add up in the same order whatever the thread count).
    for (const ThreadContacts& found : found_)
      for (const MembraneContactGeometry& c : found.contacts) {
        const std::size_t i = c.particle;
        const Vec3& x = p.position[i];
        const auto& tri = tris[c.triangle];
        const auto& lambda = c.weights;
        // Velocity of the membrane's material point under the contact, sum lambda_i v_i. A force
        // F there, shared as lambda_i F, accelerates that point by sum lambda_i (lambda_i F/m_i),
        // so the membrane's effective mass at the point is m_w = 1/sum(lambda_i^2/m_i).
        Vec3 v_wall = Vec3::Zero();
        double inv_wall_mass = 0.0;
        for (std::size_t n = 0; n < 3; ++n) {
          v_wall += lambda[n] * vn[tri[n]];
          inv_wall_mass += lambda[n] * lambda[n] / mn[tri[n]];
        }
        const Vec3 arm = c.point - x;
        dem::ContactKinematics kin;
        kin.normal = c.normal;
        kin.overlap = p.radius[i] - c.distance;
        kin.relative_velocity = p.velocity[i] + p.angular_velocity[i].cross(arm) - v_wall;
        kin.mass_eff = 1.0 / (p.inv_inertial_mass[i] + inv_wall_mass);
        kin.friction = c.frictional ? settings_.friction : 0.0;
        Vec3 no_history = Vec3::Zero();
        Vec3* shear_force = &no_history;
        if (c.frictional) {
          History& history = history_[p.global_id[i]];
          history.step = step_;
          shear_force = &history.shear_force;
        }
        const dem::ContactResult res = dem::resolve_contact<dem::LinearSpring>(
            c.frictional ? friction_coefficients : normal_only, kin, dt, settings_.viscous_ratio, *shear_force);

        const Vec3& f = res.force_on_b;
        p.force[i] += f;
        p.torque[i] += arm.cross(f);
        if (settings_.record_contacts) grain_contacts_.push_back({p.global_id[i], arm, f});
        // Force-consistent reactions f_i = -lambda_i F: they sum to -F, and since
        // sum lambda_i x_i = x_c their moment about the contact point vanishes.
        const double fn = std::abs(f.dot(c.normal));
        for (std::size_t n = 0; n < 3; ++n) {
          nodal_forces[tri[n]] -= lambda[n] * f;
          nodal_normal_forces_[tri[n]] += lambda[n] * fn;
        }
        ++contact_count_;
        normal_force_sum_ += fn;
        strain_energy_ += res.strain_energy;
        slip_dissipation_ += res.slip_dissipation;
      }
  }

  // Particles not in contact this step lose their history.
  for (auto it = history_.begin(); it != history_.end();)
    it = it->second.step == step_ ? std::next(it) : history_.erase(it);
}


void SphereMembraneContact::save(dem::StateWriter& out) const {
  out.section("membrane contact");
  out.put_map(history_);
  out.put(step_);
  out.put<std::uint64_t>(contact_count_);
  out.put(normal_force_sum_);
  out.put(strain_energy_);
  out.put(slip_dissipation_);
  out.put(nodal_normal_forces_);
}

void SphereMembraneContact::load(dem::StateReader& in) {
  in.section("membrane contact");
  in.get_map(history_);
  in.get(step_);
  contact_count_ = in.get<std::uint64_t>();
  in.get(normal_force_sum_);
  in.get(strain_energy_);
  in.get(slip_dissipation_);
  in.get(nodal_normal_forces_);
}
}  // namespace demfe::coupling
