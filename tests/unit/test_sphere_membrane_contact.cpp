// Sphere–membrane contact (DESIGN §5): closest point on a triangle, de-duplication over shared
// edges and vertices, force-consistent nodal reactions, friction history across triangles,
// penetration errors, settings checks, the broad phase at scale and the membrane's share of the
// grain stress.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <omp.h>

#include "coupling/sphere_membrane_contact.h"
#include "dem/breakage.h"
#include "dem/particle_stress.h"
#include "dem/system.h"

using namespace demfe::coupling;
using demfe::dem::ParticleStore;

namespace {

using Region = ClosestPoint::Region;

struct Mesh {
  std::vector<Vec3> x, v;
  std::vector<double> m;
  std::vector<std::array<unsigned, 3>> tri;
  unsigned add(const Vec3& p) {
    x.push_back(p);
    v.push_back(Vec3::Zero());
    m.push_back(1e-3);
    return static_cast<unsigned>(x.size() - 1);
  }
  MembraneSurface surface() const { return {&x, &v, &m, &tri}; }
};

// A rigid placement of the local frame, so that ties between triangles are not exact in the
// global frame (the generic case for a deformed membrane).
struct Frame {
  const char* name = "exact";
  Eigen::Matrix3d q = Eigen::Matrix3d::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 operator()(const Vec3& local) const { return q * local + t; }
  Vec3 dir(const Vec3& local) const { return q * local; }
};

std::vector<Frame> frames() {
  Frame generic;
  generic.name = "generic";
  generic.q =
      (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(-1.3, Vec3::UnitX()))
          .toRotationMatrix();
  generic.t = Vec3(0.03, -0.017, 0.029);
  return {Frame{}, generic};
}

// n triangles around node 0 in the local plane z = 0, outward normal +z (the specimen is z < 0).
Mesh fan(const Frame& f, int n = 6, double radius = 1.0) {
  Mesh mesh;
  mesh.add(f(Vec3::Zero()));
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    mesh.add(f(radius * Vec3(std::cos(a), std::sin(a), 0.0)));
  }
  for (int k = 0; k < n; ++k)
    mesh.tri.push_back({0u, static_cast<unsigned>(1 + k), static_cast<unsigned>(1 + (k + 1) % n)});
  return mesh;
}

// Square [-1, 1]^2 split along its diagonal y = x: two triangles sharing one edge, normal +z.
Mesh two_triangles(const Frame& f) {
  Mesh mesh;
  mesh.add(f(Vec3(-1, -1, 0)));
  mesh.add(f(Vec3(1, -1, 0)));
  mesh.add(f(Vec3(1, 1, 0)));
  mesh.add(f(Vec3(-1, 1, 0)));
  mesh.tri = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

SphereMembraneSettings stiff(double friction = 0.0) {
  SphereMembraneSettings s;
  s.normal_stiffness = 1e5;
  s.friction = friction;
  return s;
}

// Places sphere 0 at x, clears its loads and computes one step.
void place(SphereMembraneContact& c, ParticleStore& p, const Mesh& mesh, const Vec3& x,
           std::vector<Vec3>& nodal, double dt = 1e-6) {
  p.position[0] = x;
  p.force[0].setZero();
  p.torque[0].setZero();
  c.compute(p, mesh.surface(), dt, nodal);
}

}  // namespace

TEST(ClosestPointOnTriangle, EachRegionAgainstHandValues) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Vec3 x, point;
    std::array<double, 3> w;
    Region region;
    std::array<int, 2> local;
  };
  const Case cases[] = {
      {{0.25, 0.25, 1.0}, {0.25, 0.25, 0}, {0.5, 0.25, 0.25}, Region::face, {-1, -1}},
      {{-1.0, -1.0, 0.5}, {0, 0, 0}, {1, 0, 0}, Region::vertex, {0, -1}},
      {{2.0, -0.5, 0.0}, {1, 0, 0}, {0, 1, 0}, Region::vertex, {1, -1}},
      {{-0.2, 3.0, 1.0}, {0, 1, 0}, {0, 0, 1}, Region::vertex, {2, -1}},
      {{0.25, -1.0, 2.0}, {0.25, 0, 0}, {0.75, 0.25, 0}, Region::edge, {0, 1}},
      {{-1.0, 0.75, 0.0}, {0, 0.75, 0}, {0.25, 0, 0.75}, Region::edge, {0, 2}},
      {{1.0, 1.0, -1.0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, Region::edge, {1, 2}},
  };
  for (const Case& k : cases) {
    const ClosestPoint cp = closest_point_on_triangle(k.x, a, b, c);
    // The hand values are dyadic fractions: only the last bit of a few operations may differ.
    EXPECT_LT((cp.point - k.point).norm(), 1e-15) << k.x.transpose();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(cp.weights[i], k.w[i], 1e-15) << k.x.transpose();
    EXPECT_EQ(cp.region, k.region) << k.x.transpose();
    EXPECT_EQ(cp.local, k.local) << k.x.transpose();
  }
}

TEST(ClosestPointOnTriangle, NoSampledPointOfTheTriangleIsCloser) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const auto rnd = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 a = rnd(), b = rnd(), c = rnd(), x = rnd();
    const ClosestPoint cp = closest_point_on_triangle(x, a, b, c);
    const double scale = 10.0;  // coordinates up to 2, squared lengths up to ~50
    const double w_sum = cp.weights[0] + cp.weights[1] + cp.weights[2];
    EXPECT_NEAR(w_sum, 1.0, 1e-14);
    for (double w : cp.weights) EXPECT_GE(w, 0.0);
    // The point is the weighted sum of the vertices up to round-off of a few operations.
    EXPECT_LT((cp.point - (cp.weights[0] * a + cp.weights[1] * b + cp.weights[2] * c)).norm(),
              1e-13 * scale);
    // A 60-by-60 barycentric sampling never beats it (up to round-off).
    const double d = (x - cp.point).norm();
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 s = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        ASSERT_GE((x - s).norm(), d - 1e-12 * scale);
      }
  }
}

// A sphere at constant indentation U slides along many lines across the shared diagonal of two
// triangles and over the centre vertex of a six-triangle fan, in an exact frame (ties between
// triangles are exact) and in a generic rotated frame (ties broken by round-off). Everywhere
// the sphere must have exactly one contact with force k U along the inward normal: never two,
// never none, so the normal force is continuous and never doubles.
TEST(SphereMembraneContact, ConstantIndentationAcrossSharedEdgeAndFanVertexGivesOneContact) {
  const double r = 0.05, U = 1e-3;  // contact patch radius sqrt(2 r U) = 0.01
  const double k = stiff().normal_stiffness;
  for (const Frame& f : frames())
    for (int shape = 0; shape < 2; ++shape) {
      const Mesh mesh = shape == 0 ? two_triangles(f) : fan(f);
      SphereMembraneContact contact(stiff());
      ParticleStore p;
      p.add(Vec3::Zero(), r, 2650.0, 0);
      std::vector<Vec3> nodal;
      const Vec3 inward = f.dir(-Vec3::UnitZ());
      for (const double angle_deg : {0.0, 17.0, 30.0, 45.0, 60.0, 90.0, 135.0})
        for (const double offset : {0.0, 1e-3, 5e-3, 0.01, 0.03}) {
          const double ang = angle_deg * M_PI / 180.0;
          const Vec3 dir(std::cos(ang), std::sin(ang), 0.0),
              perp(-std::sin(ang), std::cos(ang), 0.0);
          for (int s = -200; s <= 200; ++s) {
            const Vec3 local = (s * 1e-3) * dir + offset * perp + Vec3(0, 0, -(r - U));
            place(contact, p, mesh, f(local), nodal);
            SCOPED_TRACE(::testing::Message() << f.name << " frame, shape " << shape << " angle "
                                              << angle_deg << " offset " << offset << " s " << s);
            ASSERT_EQ(contact.contact_count(), 1u);
            // U = r - |x - cp| carries a few ulps of the coordinates (|x| < 0.3 m, ulp 5.6e-17 m),
            // i.e. < 1e-13 U for U = 1e-3 m; 1e-12 leaves margin.
            ASSERT_LT((p.force[0] - k * U * inward).norm(), 1e-12 * k * U);
            ASSERT_NEAR(contact.normal_force_sum(), k * U, 1e-12 * k * U);
            ASSERT_NEAR(contact.strain_energy(), 0.5 * k * U * U, 1e-12 * 0.5 * k * U * U);
          }
        }
    }
}

// A bent fan (the centre raised towards the sphere: a convex vertex as the sphere sees it): the
// contact moves face -> edge -> vertex -> edge -> face, and the force must stay continuous.
TEST(SphereMembraneContact, ForceContinuousOverConvexVertex) {
  const double r = 0.05;
  for (const Frame& f : frames()) {
    Mesh mesh = fan(f);
    mesh.x[0] = f(Vec3(0, 0, -0.01));  // towards the specimen
    SphereMembraneContact contact(stiff());
    ParticleStore p;
    p.add(Vec3::Zero(), r, 2650.0, 0);
    std::vector<Vec3> nodal;
    const double ds = 1e-4;
    for (const double angle_deg : {0.0, 20.0, 30.0}) {
      const double ang = angle_deg * M_PI / 180.0;
      const Vec3 dir(std::cos(ang), std::sin(ang), 0.0);
      Vec3 previous = Vec3::Zero();
      for (int s = -500; s <= 500; ++s) {
        place(contact, p, mesh, f((s * ds) * dir + Vec3(0, 0, -(r - 0.012))), nodal);
        ASSERT_EQ(contact.contact_count(), 1u) << s;
        // |dF/dx| <= k (the overlap changes at most as fast as the centre moves), so between
        // samples ds apart the force changes by at most k ds; a second contact appearing would
        // add at least k times its overlap at once.
        if (s > -500) {
          ASSERT_LE((p.force[0] - previous).norm(), 1.000001 * stiff().normal_stiffness * ds) << s;
        }
        previous = p.force[0];
      }
    }
  }
}

// Reactions f_i = -lambda_i F at a face, an edge and a vertex contact of a generic triangle,
// with friction, viscosity, spin and a moving membrane so that F has shear and damping parts.
TEST(SphereMembraneContact, NodalReactionsBalanceTheContactForceWithZeroMoment) {
  Mesh mesh;
  mesh.add(Vec3(0.1, -0.2, 0.05));
  mesh.add(Vec3(1.2, 0.1, -0.1));
  mesh.add(Vec3(0.3, 0.9, 0.2));
  mesh.tri = {{0, 1, 2}};
  mesh.v = {Vec3(0.1, 0.0, 0.02), Vec3(-0.05, 0.2, 0.0), Vec3(0.0, 0.03, -0.1)};
  mesh.m = {1e-3, 2e-3, 0.5e-3};
  const Vec3 n_out = (mesh.x[1] - mesh.x[0]).cross(mesh.x[2] - mesh.x[0]).normalized();
  const double r = 0.05;
  // Points on the face, on edge (1,2) beyond the triangle, and beyond vertex 0.
  const Vec3 on_surface[] = {
      (mesh.x[0] + mesh.x[1] + mesh.x[2]) / 3.0,
      0.5 * (mesh.x[1] + mesh.x[2]) + 0.01 * ((mesh.x[1] + mesh.x[2]) / 2 - mesh.x[0]),
      mesh.x[0] + 0.01 * (mesh.x[0] - (mesh.x[1] + mesh.x[2]) / 2)};
  const Region expected[] = {Region::face, Region::edge, Region::vertex};
  SphereMembraneSettings s = stiff(0.3);
  s.viscous_ratio = 0.2;
  for (int c = 0; c < 3; ++c) {
    SphereMembraneContact contact(s);
    ParticleStore p;
    p.add(Vec3::Zero(), r, 2650.0, 0);
    p.velocity[0] = Vec3(0.3, -0.2, 0.1);
    p.angular_velocity[0] = Vec3(5.0, 2.0, -3.0);
    std::vector<Vec3> nodal;
    const Vec3 x = on_surface[c] - (r - 2e-3) * n_out;
    for (int step = 0; step < 5; ++step) place(contact, p, mesh, x, nodal, 1e-5);
    ASSERT_EQ(contact.contact_count(), 1u);
    const ClosestPoint cp = closest_point_on_triangle(x, mesh.x[0], mesh.x[1], mesh.x[2]);
    ASSERT_EQ(cp.region, expected[c]);
    const Vec3 F = p.force[0];
    const Vec3 n = (x - cp.point).normalized();
    ASSERT_GT((F - F.dot(n) * n).norm(), 1e-3 * F.norm());  // the force has a shear part
    Vec3 sum = Vec3::Zero(), moment = Vec3::Zero();
    for (int i = 0; i < 3; ++i) {
      sum += nodal[i];
      moment += (mesh.x[i] - cp.point).cross(nodal[i]);
    }
    // Three-term sums of quantities of size |F| (and |F| times the triangle size ~1 m): the
    // round-off is a few ulps of |F|.
    EXPECT_LT((sum + F).norm(), 1e-12 * F.norm());
    EXPECT_LT(moment.norm(), 1e-12 * F.norm());
    EXPECT_LT((p.torque[0] - (cp.point - x).cross(F)).norm(), 1e-12 * F.norm() * r);
    double nodal_normal = 0.0;
    for (double fn : contact.nodal_normal_forces()) nodal_normal += fn;
    EXPECT_NEAR(nodal_normal, contact.normal_force_sum(), 1e-12 * contact.normal_force_sum());
    EXPECT_NEAR(contact.normal_force_sum(), std::abs(F.dot(n)), 1e-12 * F.norm());
  }
}

// Stick: the sphere moves at constant velocity across the shared edge; its shear force grows by
// k_s |v| dt every step whichever triangle it is on, so the history crossed the edge.
// Slip: with a small friction the shear force stays at mu k U across the edge.
TEST(SphereMembraneContact, FrictionHistorySurvivesTheChangeOfTriangle) {
  const double r = 0.05, U = 1e-3, dt = 1e-5, speed = 0.1;
  for (const Frame& f : frames())
    for (const double mu : {10.0, 0.05}) {
      const Mesh mesh = two_triangles(f);
      const SphereMembraneSettings s = stiff(mu);
      SphereMembraneContact contact(s);
      ParticleStore p;
      p.add(Vec3::Zero(), r, 2650.0, 0);
      const Vec3 dir = Vec3(1, 0, 0);  // crosses the diagonal y = x at local x = 0.1
      p.velocity[0] = f.dir(speed * dir);
      std::vector<Vec3> nodal;
      const Vec3 inward = f.dir(-Vec3::UnitZ());
      const int steps = 200;
      Vec3 local(0.1 - speed * dt * steps / 2, 0.1, -(r - U));
      bool on_first = false, on_second = false;
      for (int j = 1; j <= steps; ++j) {
        place(contact, p, mesh, f(local), nodal, dt);
        (local.x() < local.y() ? on_second : on_first) = true;
        ASSERT_EQ(contact.contact_count(), 1u);
        const Vec3 F = p.force[0];
        const Vec3 fs = F - F.dot(inward) * inward;
        const double ks = s.normal_stiffness;  // shear_stiffness 0 means equal to it
        const double expected = std::min(j * ks * speed * dt, mu * s.normal_stiffness * U);
        // Opposes the motion. The contact normal deviates from the exact plane normal by about
        // ulp(|x|)/d ~ 1e-14 rad in the rotated frame, which moves ~1e-14 |F| between the normal
        // and shear parts of this split; the j increments add only ~j ulps of |F_s|.
        const double tol = 1e-12 * F.norm();
        ASSERT_NEAR(fs.norm(), expected, tol) << "mu " << mu << " step " << j;
        ASSERT_LT((fs + expected * f.dir(dir)).norm(), tol) << "mu " << mu << " step " << j;
        local += speed * dt * dir;
      }
      EXPECT_TRUE(on_first && on_second);
      if (mu < 1.0) {
        EXPECT_GT(contact.slip_dissipation(), 0.0);
      }
    }
}

// Over a fold (convex towards the sphere) the contact plane turns: the history is rotated into
// each new plane, stays tangential, and its magnitude changes by at most one increment per step.
TEST(SphereMembraneContact, FrictionHistoryRotatedOverAFold) {
  // The edge region of the fold is about 2 x 0.02 x 0.05 = 2e-3 wide at this depth; the path of
  // 400 x 2e-5 m goes from one face across it to the other.
  const double r = 0.05, dt = 1e-4, speed = 0.2;
  const int steps = 400;
  Mesh mesh;
  mesh.add(Vec3(0, -1, -0.02));
  mesh.add(Vec3(0, 1, -0.02));
  mesh.add(Vec3(1, 0, 0.0));
  mesh.add(Vec3(-1, 0, 0.0));
  mesh.tri = {{0, 2, 1}, {0, 1, 3}};
  SphereMembraneSettings s = stiff(10.0);
  SphereMembraneContact contact(s);
  ParticleStore p;
  p.add(Vec3::Zero(), r, 2650.0, 0);
  p.velocity[0] = Vec3(-speed, 0, 0);
  std::vector<Vec3> nodal;
  Vec3 x(4e-3, 0.0, -0.02 - r + 2e-3);
  double previous = 0.0;
  std::vector<Region> regions;
  for (int j = 1; j <= steps; ++j) {
    place(contact, p, mesh, x, nodal, dt);
    ASSERT_EQ(contact.contact_count(), 1u);
    const Vec3 F = p.force[0];
    ClosestPoint nearest = closest_point_on_triangle(x, mesh.x[0], mesh.x[2], mesh.x[1]);
    const ClosestPoint other = closest_point_on_triangle(x, mesh.x[0], mesh.x[1], mesh.x[3]);
    if ((x - other.point).norm() < (x - nearest.point).norm()) nearest = other;
    if (regions.empty() || regions.back() != nearest.region) regions.push_back(nearest.region);
    const Vec3 n = (x - nearest.point).normalized();
    const Vec3 fs = F - F.dot(n) * n;
    // Tangential to the current plane and at most one increment k_s |v| dt away in magnitude.
    ASSERT_LT(std::abs(fs.dot(n)), 1e-12 * F.norm());
    ASSERT_LE(std::abs(fs.norm() - previous), s.normal_stiffness * speed * dt * (1 + 1e-9)) << j;
    previous = fs.norm();
    x.x() -= speed * dt;
  }
  EXPECT_EQ(regions, (std::vector<Region>{Region::face, Region::edge, Region::face}));
  EXPECT_GT(previous, 0.9 * steps * s.normal_stiffness * speed * dt);
}

TEST(SphereMembraneContact, HistoryErasedWhenTheSphereLeavesContact) {
  const double r = 0.05, U = 1e-3;
  const Mesh mesh = two_triangles(Frame{});
  SphereMembraneContact contact(stiff(1.0));
  ParticleStore p;
  p.add(Vec3::Zero(), r, 2650.0, 0);
  std::vector<Vec3> nodal;
  p.velocity[0] = Vec3(0.1, 0, 0);
  for (int j = 0; j < 10; ++j) place(contact, p, mesh, Vec3(0.2, 0.1, -(r - U)), nodal);
  ASSERT_GT(std::hypot(p.force[0].x(), p.force[0].y()), 0.0);
  place(contact, p, mesh, Vec3(0.2, 0.1, -2 * r), nodal);
  EXPECT_EQ(contact.contact_count(), 0u);
  EXPECT_EQ(p.force[0], Vec3::Zero());
  p.velocity[0].setZero();
  place(contact, p, mesh, Vec3(0.2, 0.1, -(r - U)), nodal);
  EXPECT_EQ(contact.contact_count(), 1u);
  // A fresh contact at rest: no shear, the force is k U along the normal (round-off of cp only).
  EXPECT_LT(std::hypot(p.force[0].x(), p.force[0].y()), 1e-12 * p.force[0].norm());
}

TEST(SphereMembraneContact, CentreOutsideTheMembraneThrowsNamingTheParticle) {
  const double r = 0.05;
  for (const Frame& f : frames()) {
    const Mesh mesh = fan(f);
    ParticleStore p;
    p.add(f(Vec3(0.3, 0.0, -0.04)), r, 2650.0, 0);
    p.add(f(Vec3(-0.3, 0.2, -0.5)), r, 2650.0, 0);
    p.add(Vec3::Zero(), r, 2650.0, 0);
    std::vector<Vec3> nodal;
    // Just outside a face, exactly above the shared centre vertex, and above a spoke.
    for (const Vec3& outside : {Vec3(0.2, 0.1, 0.01), Vec3(0.0, 0.0, 0.03), Vec3(0.5, 0.0, 1e-4)}) {
      SphereMembraneContact contact(stiff());
      p.position[2] = f(outside);
      try {
        contact.compute(p, mesh.surface(), 1e-6, nodal);
        ADD_FAILURE() << "no MembranePenetration for " << outside.transpose();
      } catch (const MembranePenetration& e) {
        EXPECT_NE(std::string(e.what()).find("particle 2 at ("), std::string::npos) << e.what();
      }
      // The same point on the inner side is an ordinary contact.
      p.position[2] = f(Vec3(outside.x(), outside.y(), -outside.z()));
      EXPECT_NO_THROW(contact.compute(p, mesh.surface(), 1e-6, nodal));
    }
  }
  // Outside a fold that is convex as seen from outside: the closest point is the fold edge.
  Mesh fold;
  fold.add(Vec3(0, -1, 0.1));
  fold.add(Vec3(0, 1, 0.1));
  fold.add(Vec3(1, 0, 0.0));
  fold.add(Vec3(-1, 0, 0.0));
  fold.tri = {{0, 2, 1}, {0, 1, 3}};
  ParticleStore p;
  p.add(Vec3(0, 0, 0.12), r, 2650.0, 0);
  std::vector<Vec3> nodal;
  SphereMembraneContact contact(stiff());
  EXPECT_THROW(contact.compute(p, fold.surface(), 1e-6, nodal), MembranePenetration);
  p.position[0] = Vec3(0, 0, 0.08);
  EXPECT_NO_THROW(contact.compute(p, fold.surface(), 1e-6, nodal));
  EXPECT_GE(contact.contact_count(), 1u);
}

TEST(SphereMembraneContact, BadSettingsThrowNamingTheSetting) {
  const auto message = [](const SphereMembraneSettings& s) -> std::string {
    try {
      SphereMembraneContact c(s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  SphereMembraneSettings s = stiff();
  EXPECT_NO_THROW(SphereMembraneContact{s});
  s.normal_stiffness = 0.0;
  EXPECT_NE(message(s).find("normal_stiffness"), std::string::npos);
  s.normal_stiffness = std::nan("");
  EXPECT_NE(message(s).find("normal_stiffness"), std::string::npos);
  s = stiff();
  s.shear_stiffness = -1.0;
  EXPECT_NE(message(s).find("shear_stiffness"), std::string::npos);
  s = stiff();
  s.friction = -0.1;
  EXPECT_NE(message(s).find("friction"), std::string::npos);
  s = stiff();
  s.viscous_ratio = -0.1;
  EXPECT_NE(message(s).find("viscous_ratio"), std::string::npos);

  SphereMembraneContact contact(stiff());
  ParticleStore p;
  std::vector<Vec3> nodal;
  EXPECT_THROW(contact.compute(p, MembraneSurface{}, 1e-6, nodal), std::invalid_argument);
  Mesh mesh = two_triangles(Frame{});
  mesh.m.pop_back();
  EXPECT_THROW(contact.compute(p, mesh.surface(), 1e-6, nodal), std::invalid_argument);
}

// Broad phase at the design scale: 2 x 10^4 triangles, 10^4 spheres of mixed radii resting on
// a flat membrane at random places (each exactly one contact) and 10^4 out of reach.
TEST(SphereMembraneContact, BroadPhaseFindsEveryContactAtScale) {
  Mesh mesh;
  const int n = 100;
  const double h = 0.07;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) mesh.add(Vec3(i * h, j * h, 0.0));
  const auto node = [&](int i, int j) { return static_cast<unsigned>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.tri.push_back({node(i, j), node(i + 1, j), node(i + 1, j + 1)});
      mesh.tri.push_back({node(i, j), node(i + 1, j + 1), node(i, j + 1)});
    }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.1, n * h - 0.1), rad(0.01, 0.03), depth(0.05, 0.3);
  ParticleStore p;
  const double k = stiff().normal_stiffness;
  double expected_sum = 0.0;
  for (int q = 0; q < 10000; ++q) {
    const double r = rad(rng), U = depth(rng) * r;
    p.add(Vec3(pos(rng), pos(rng), -(r - U)), r, 2650.0, 0);
    expected_sum += k * U;
    p.add(Vec3(pos(rng), pos(rng), -0.1), r, 2650.0, 0);
  }
  SphereMembraneContact contact(stiff());
  std::vector<Vec3> nodal;
  const auto t0 = std::chrono::steady_clock::now();
  contact.compute(p, mesh.surface(), 1e-6, nodal);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(contact.contact_count(), 10000u);
  EXPECT_NEAR(contact.normal_force_sum(), expected_sum, 1e-12 * expected_sum);
  Vec3 total = Vec3::Zero();
  for (const Vec3& f : nodal) total += f;
  EXPECT_NEAR(total.z(), expected_sum, 1e-10 * expected_sum);  // reactions push the membrane out
  // Linear work takes ~0.05 s in a release build and ~1 s unoptimised; testing every pair
  // (2 x 10^8 closest points) would take minutes.
  EXPECT_LT(seconds, 5.0);
}

// Curved mesh (a cylinder seen from inside, where the surface is concave): a sphere has a contact
// exactly when some triangle is closer than its radius, as a brute-force search over all
// triangles says.
// A cylinder of radius 0.5 m and height 0.6 m seen from inside (where the surface is concave),
// 48 x 12 quads split into triangles, and 2000 spheres of mixed radii from an overlap of 85 % of r
// to clear of the wall.
namespace {
void cylinder_with_spheres(Mesh& mesh, ParticleStore& p) {
  const int nt = 48, nz = 12;
  const double R = 0.5, H = 0.6;
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i < nt; ++i) {
      const double a = 2 * M_PI * i / nt;
      mesh.add(Vec3(R * std::cos(a), R * std::sin(a), H * j / nz));
    }
  const auto node = [&](int i, int j) { return static_cast<unsigned>(j * nt + (i % nt)); };
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nt; ++i) {
      mesh.tri.push_back({node(i, j), node(i + 1, j), node(i + 1, j + 1)});
      mesh.tri.push_back({node(i, j), node(i + 1, j + 1), node(i, j + 1)});
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), z(0.1, H - 0.1), rad(0.01, 0.04),
      gap(0.15, 1.5);
  for (int q = 0; q < 2000; ++q) {
    const double r = rad(rng), a = ang(rng);
    // From an overlap of 85 % of r to clear of the wall, the centre always inside the inscribed
    // polygon (inner radius R cos(pi/48) = R - 1.07e-3 m > R - 0.15 r).
    const double rho = R - r * gap(rng);
    p.add(Vec3(rho * std::cos(a), rho * std::sin(a), z(rng)), r, 2650.0, 0);
  }
}
}  // namespace

TEST(SphereMembraneContact, BroadPhaseAgreesWithBruteForceOnACylinder) {
  Mesh mesh;
  ParticleStore p;
  cylinder_with_spheres(mesh, p);
  SphereMembraneContact contact(stiff());
  std::vector<Vec3> nodal;
  contact.compute(p, mesh.surface(), 1e-6, nodal);
  std::size_t touching = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double d = 1e30;
    for (const auto& t : mesh.tri)
      d = std::min(
          d,
          (p.position[i] -
           closest_point_on_triangle(p.position[i], mesh.x[t[0]], mesh.x[t[1]], mesh.x[t[2]]).point)
              .norm());
    const bool in_contact = d < p.radius[i];
    touching += in_contact;
    EXPECT_EQ(p.force[i].norm() > 0.0, in_contact) << i;
  }
  EXPECT_GT(touching, 500u);
  EXPECT_GE(contact.contact_count(), touching);
}

// The candidate triangles kept over a skin change nothing: over 300 steps in which the spheres
// travel round the axis (arcs of 15 to 30 smallest radii, over the polygon's edges and vertices,
// so contacts open and close) and sink inward a little, while the membrane nodes vibrate, the
// contact with a skin gives forces, torques and nodal reactions bit-identical to one that
// searches afresh every step, building its lists a few times. The skin (8 r_min) is larger than
// the r_max reach that the lists also carry, so lists kept too long would miss contacts.
TEST(SphereMembraneContact, SkinKeepsCandidatesWithoutChangingTheForces) {
  Mesh mesh;
  ParticleStore p;
  cylinder_with_spheres(mesh, p);
  ParticleStore q = p;
  SphereMembraneSettings fresh = stiff(0.3), kept = stiff(0.3);
  kept.skin_fraction = 8.0;
  SphereMembraneContact every_step(fresh), with_skin(kept);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int steps = 300;
  const double dt = 1e-4, r_min = p.min_radius();
  std::uniform_real_distribution<double> arc(15.0, 30.0), sink(0.0, 0.5);
  const std::vector<Vec3> start = p.position;
  std::vector<double> turn(p.size()), inward(p.size());  // per step [rad], [m]
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double rho = std::hypot(start[i].x(), start[i].y());
    turn[i] = (u(rng) < 0.0 ? -1.0 : 1.0) * arc(rng) * r_min / rho / steps;
    inward[i] = sink(rng) * r_min / steps;
  }
  const std::vector<Vec3> x0 = mesh.x;
  std::vector<Vec3> nodal_a, nodal_b;
  std::size_t min_contacts = p.size(), max_contacts = 0;
  for (int k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rho = std::hypot(start[i].x(), start[i].y()) - (k + 1) * inward[i];
      const double angle = std::atan2(start[i].y(), start[i].x()) + (k + 1) * turn[i];
      p.position[i] = Vec3(rho * std::cos(angle), rho * std::sin(angle), start[i].z());
      q.position[i] = p.position[i];
      p.force[i].setZero();
      p.torque[i].setZero();
      q.force[i].setZero();
      q.torque[i].setZero();
    }
    for (std::size_t n = 0; n < mesh.x.size(); ++n) {
      const Vec3 radial(x0[n].x(), x0[n].y(), 0.0);
      mesh.x[n] = x0[n] + 0.002 * r_min * std::sin(0.1 * k + n) * radial.normalized();
      mesh.v[n] = 0.0002 * r_min / dt * std::cos(0.1 * k + n) * radial.normalized();
    }
    every_step.compute(p, mesh.surface(), dt, nodal_a);
    with_skin.compute(q, mesh.surface(), dt, nodal_b);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(p.force[i], q.force[i]) << "particle " << i << " at step " << k;
      ASSERT_EQ(p.torque[i], q.torque[i]) << "particle " << i << " at step " << k;
    }
    for (std::size_t n = 0; n < nodal_a.size(); ++n) ASSERT_EQ(nodal_a[n], nodal_b[n]) << "node " << n;
    min_contacts = std::min(min_contacts, with_skin.contact_count());
    max_contacts = std::max(max_contacts, with_skin.contact_count());
  }
  EXPECT_EQ(every_step.broad_phase_builds(), static_cast<std::uint64_t>(steps));
  EXPECT_LT(with_skin.broad_phase_builds(), static_cast<std::uint64_t>(steps / 10));
  EXPECT_GT(with_skin.broad_phase_builds(), 1u);  // the travel did outgrow the skin
  EXPECT_LT(min_contacts + 50, max_contacts);      // contacts did open and close
  std::printf("[ measured ] list builds with the skin: %llu of %d steps; contacts %zu..%zu\n",
              static_cast<unsigned long long>(with_skin.broad_phase_builds()), steps, min_contacts, max_contacts);
}

// Above 2048 candidate triangles the narrow phase runs on all threads, each on a contiguous range
// of particles, and the forces are applied serially in particle order: over 40 steps of sliding
// frictional contact the forces, torques and nodal reactions on two threads must be those of one
// thread bit for bit, and a sphere outside the membrane must be reported by the same (lowest)
// particle index.
TEST(SphereMembraneContact, TwoThreadsGiveTheForcesOfOne) {
  Mesh mesh;
  ParticleStore p;
  cylinder_with_spheres(mesh, p);
  ParticleStore q = p;
  SphereMembraneSettings s = stiff(0.3);
  s.skin_fraction = 8.0;  // long candidate lists: well above the threshold of the parallel sweep
  SphereMembraneContact one(s), two(s);
  std::vector<Vec3> nodal_one, nodal_two;
  const int threads_before = omp_get_max_threads();
  for (int k = 0; k < 40; ++k) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rho = std::hypot(p.position[i].x(), p.position[i].y());
      const double angle = std::atan2(p.position[i].y(), p.position[i].x()) + 2e-3 * (i % 2 ? 1.0 : -1.0);
      p.position[i] = q.position[i] = Vec3(rho * std::cos(angle), rho * std::sin(angle), p.position[i].z());
      p.force[i].setZero();
      p.torque[i].setZero();
      q.force[i].setZero();
      q.torque[i].setZero();
    }
    omp_set_num_threads(1);
    one.compute(p, mesh.surface(), 1e-4, nodal_one);
    omp_set_num_threads(2);
    two.compute(q, mesh.surface(), 1e-4, nodal_two);
    omp_set_num_threads(threads_before);
    ASSERT_GT(two.candidate_count(), 2048u);
    ASSERT_EQ(one.contact_count(), two.contact_count());
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(p.force[i], q.force[i]) << "particle " << i << " at step " << k;
      ASSERT_EQ(p.torque[i], q.torque[i]) << "particle " << i << " at step " << k;
    }
    for (std::size_t n = 0; n < nodal_one.size(); ++n) ASSERT_EQ(nodal_one[n], nodal_two[n]) << "node " << n;
    ASSERT_EQ(one.strain_energy(), two.strain_energy());
  }
  EXPECT_GT(two.contact_count(), 500u);
  // Two centres pushed just past the wall, one early and one late in the particle order (so in
  // the ranges of different threads): the error names the first.
  const std::size_t early = 10, late = p.size() - 10;
  for (const std::size_t i : {early, late}) {
    const Vec3 x = q.position[i];
    const double rho = std::hypot(x.x(), x.y());
    q.position[i] = Vec3(x.x(), x.y(), 0.0) * ((0.5 + 0.2 * q.radius[i]) / rho) + Vec3(0.0, 0.0, x.z());
  }
  omp_set_num_threads(2);
  try {
    two.compute(q, mesh.surface(), 1e-4, nodal_two);
    ADD_FAILURE() << "no MembranePenetration";
  } catch (const MembranePenetration& e) {
    EXPECT_NE(std::string(e.what()).find("particle " + std::to_string(q.global_id[early]) + " "), std::string::npos)
        << e.what();
  }
  omp_set_num_threads(threads_before);
}

// A grain pressed by the membrane onto a platen is loaded diametrically: with the membrane's
// contact in its stress it has the closed-form q = (sqrt(2)/3) s1, s1 = (a_w + a_m) F / V
// (arms a = r - overlap), twice what the platen's force alone gives; a strength between the
// two breaks it only when the membrane's force counts.
TEST(SphereMembraneContact, MembraneForceEntersTheGrainStress) {
  using namespace demfe::dem;
  const double r = 1e-3, delta_wall = 1e-6;
  Material grain;
  Material wall = grain;
  wall.name = "wall";
  KernelSettings ks;
  ks.local_damping = 0.0;
  System sys({grain, wall}, LinearSpring{}, ks);
  sys.add_particle(Vec3(0, 0, r - delta_wall), r, 0);
  PlaneWall platen;
  platen.normal = Vec3::UnitZ();
  platen.material = 1;
  sys.walls().planes.push_back(platen);
  sys.set_time_step(1e-9);
  sys.compute_forces();
  const double F = sys.walls().planes[0].force.norm();
  ASSERT_GT(F, 0.0);

  // The membrane above the grain, outward normal +z, overlapping it so that its spring pushes
  // down with the platen's force F.
  SphereMembraneSettings settings = stiff();
  settings.record_contacts = true;
  SphereMembraneContact contact(settings);
  const double delta_membrane = F / settings.normal_stiffness;
  Frame above;
  above.t = Vec3(0, 0, 2 * r - delta_wall - delta_membrane);
  const Mesh mesh = fan(above, 6, 3 * r);
  std::vector<Vec3> nodal;
  contact.compute(sys.particles(), mesh.surface(), 1e-9, nodal);
  ASSERT_EQ(contact.grain_contacts().size(), 1u);
  const BoundaryContact& bc = contact.grain_contacts()[0];
  EXPECT_EQ(bc.particle, sys.particles().global_id[0]);
  // The spring is linear: k delta = F up to rounding of the positions (1e-9 of F).
  EXPECT_NEAR(bc.force.z(), -F, 1e-9 * F);
  EXPECT_NEAR(bc.arm.z(), r - delta_membrane, 1e-12 * r);

  std::vector<Mat3> with, without;
  particle_stresses(sys, with, contact.grain_contacts());
  particle_stresses(sys, without);
  const double volume = 4.0 / 3.0 * M_PI * r * r * r;
  const double s1 = ((r - delta_wall) + (r - delta_membrane)) * F / volume;
  const double q_with = octahedral_shear_stress(principal_stresses(with[0]).values);
  const double q_without = octahedral_shear_stress(principal_stresses(without[0]).values);
  // Rounding of the forces and positions only (1e-9).
  EXPECT_NEAR(q_with, std::sqrt(2.0) / 3.0 * s1, 1e-9 * q_with);
  EXPECT_NEAR(with[0](2, 2), s1, 1e-9 * s1);
  // The platen alone: half the load, s_zz = a_w F / V.
  EXPECT_NEAR(without[0](2, 2), (r - delta_wall) * F / volume, 1e-9 * s1);

  // A contact naming a grain that is not there is refused.
  std::vector<BoundaryContact> stale = {BoundaryContact{12345, Vec3::UnitZ(), Vec3::UnitZ()}};
  EXPECT_THROW(particle_stresses(sys, with, stale), std::invalid_argument);

  BreakageSettings bs;
  bs.strength.distribution.kind = StrengthDistributionKind::single;
  BreakageModel model(bs, 3);
  model.assign_strengths(sys);
  sys.particles().strength[0] = 0.5 * (q_with + q_without);
  EXPECT_EQ(model.check(sys, 0.0), 0u);
  EXPECT_EQ(model.check(sys, 0.0, contact.grain_contacts()), 1u);
}

// Without record_contacts the contact keeps no list (scenes without breakage pay nothing).
TEST(SphereMembraneContact, ContactsAreRecordedOnlyWhenAsked) {
  const Mesh mesh = fan(Frame{}, 6, 3e-3);
  ParticleStore p;
  p.add(Vec3(0, 0, -0.9e-3), 1e-3, 2650.0, 0);
  SphereMembraneContact contact(stiff());
  std::vector<Vec3> nodal;
  contact.compute(p, mesh.surface(), 1e-9, nodal);
  EXPECT_EQ(contact.contact_count(), 1u);
  EXPECT_TRUE(contact.grain_contacts().empty());
}
