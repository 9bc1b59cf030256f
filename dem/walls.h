// Rigid walls (DESIGN §3 "Walls"): infinite planes (platens) and finite cylinders touched from
// the inside. A wall moves with a prescribed velocity that a load program (or a servo
// controller) sets each step; it records the force the particles exert on it.
#pragma once

#include <string>
#include <vector>

#include "dem/material.h"
#include "dem/types.h"

namespace demfe::dem {

struct PlaneWall {
  std::string name;
  Vec3 point = Vec3::Zero();      // a point of the plane [m]
  Vec3 normal = Vec3::UnitZ();    // unit normal pointing towards the particles
  Vec3 velocity = Vec3::Zero();   // translation velocity [m/s]
  int material = 0;
  // Recorded each step:
  Vec3 force = Vec3::Zero();      // force exerted by the particles on the wall [N]
  Vec3 torque = Vec3::Zero();     // torque of those forces about `point` [N m]
  double stiffness = 0.0;         // sum of the tangent normal stiffnesses of its contacts [N/m]
  std::size_t contacts = 0;

  // Signed distance of x from the plane (positive on the particle side).
  double distance(const Vec3& x) const { return (x - point).dot(normal); }
};

// Cylinder with axis parallel to z through (center.x, center.y), touched from inside and active
// for z_min <= z <= z_max (particles outside that range do not see it). The radius may change
// with radial_velocity (servo of a rigid lateral wall).
struct CylinderWall {
  std::string name;
  Vec3 center = Vec3::Zero();   // a point on the axis [m]
  double radius = 0.0;          // [m]
  double z_min = -1e300;        // [m]
  double z_max = 1e300;         // [m]
  double radial_velocity = 0.0; // dR/dt [m/s]
  int material = 0;
  // Recorded each step:
  Vec3 force = Vec3::Zero();      // net force of the particles on the wall [N]
  double radial_force = 0.0;      // sum of outward radial force components [N]
  double stiffness = 0.0;         // sum of the tangent normal stiffnesses of its contacts [N/m]
  std::size_t contacts = 0;

  double height() const { return z_max - z_min; }
};

struct WallSet {
  std::vector<PlaneWall> planes;
  std::vector<CylinderWall> cylinders;
  std::size_t size() const { return planes.size() + cylinders.size(); }
};

// The container of the laboratory procedures: bottom platen at z_bottom (planes[0], normal +z),
// top platen at z_top (planes[1], normal -z) and, when `cylinder_radius` > 0, a cylinder about the
// z axis (cylinders[0]); all of wall material `material`. Replaces any walls in `walls`.
inline void make_cylinder_container(WallSet& walls, double z_bottom, double z_top, double cylinder_radius,
                                    int material) {
  PlaneWall bottom;
  bottom.name = "bottom_platen";
  bottom.point = Vec3(0.0, 0.0, z_bottom);
  bottom.normal = Vec3::UnitZ();
  bottom.material = material;
  PlaneWall top = bottom;
  top.name = "top_platen";
  top.point = Vec3(0.0, 0.0, z_top);
  top.normal = -Vec3::UnitZ();
  walls.planes = {bottom, top};
  walls.cylinders.clear();
  if (cylinder_radius > 0.0) {
    CylinderWall c;
    c.name = "cylinder";
    c.radius = cylinder_radius;
    c.material = material;
    walls.cylinders = {c};
  }
}

}  // namespace demfe::dem
