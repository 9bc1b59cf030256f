#include "coupling/fe_membrane_boundary.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "membrane_fe/sleeve.h"

namespace demfe::coupling {

FeMembraneBoundary::FeMembraneBoundary(const membrane_fe::MembraneParameters& membrane,
                                       const SphereMembraneSettings& contact, double radius,
                                       double z_bottom, double z_top)
    : contact_(contact),
      contact_stiffness_(contact.normal_stiffness),
      radius_(radius),
      overlap_(0.5 * membrane.extra_length * (z_top - z_bottom)),
      affine_axial_motion_(membrane.axial_motion == membrane_fe::AxialMotion::affine) {
  membrane_fe::SleeveGeometry g;
  g.radius = radius;
  g.z_bottom = z_bottom - overlap_;
  g.length = z_top - z_bottom + 2.0 * overlap_;
  g.element_size = membrane.element_size;
  dealii::Triangulation<2, 3> tria;
  if (membrane.mesh_file.empty())
    membrane_fe::make_sleeve(tria, g);
  else
    membrane_fe::read_sleeve(tria, membrane.mesh_file, g);
  membrane_ = std::make_unique<membrane_fe::Membrane>(tria, membrane);
  membrane_->clamp_ring(0);
  membrane_->clamp_ring(1);
  masses_ = membrane_->nodal_masses();
  for (const auto& t : membrane_->triangles()) triangles_.push_back({t[0], t[1], t[2]});
  const auto& x0 = membrane_->reference_positions();
  for (unsigned ring = 0; ring < 2; ++ring) {
    // Shoelace formula over the ring polygon (rings are clamped, so the area stays).
    const auto& loop = membrane_->ring_nodes(ring);
    double twice_area = 0.0;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const auto& a = x0[loop[k]];
      const auto& b = x0[loop[(k + 1) % loop.size()]];
      twice_area += a[0] * b[1] - b[0] * a[1];
    }
    ring_area_[ring] = 0.5 * std::abs(twice_area);
  }
  positions_.resize(membrane_->n_nodes());
  velocities_.resize(membrane_->n_nodes());
  // Relief bands one element high: sqrt(2 A) is the edge of the sleeve's right triangles.
  double area = 0.0;
  for (const auto& r : membrane_->triangle_references()) area += r.area;
  relief_band_height_ = std::sqrt(2.0 * area / static_cast<double>(membrane_->triangle_references().size()));
}

unsigned int FeMembraneBoundary::relieve_hoop_tension(std::uint64_t step, double time) {
  const auto& p = membrane_->parameters();
  if (step % p.hoop_relief_interval != 0) return 0;
  unsigned int grown = 0;
  if (p.hoop_relief_tension > 0.0)
    grown = membrane_->relieve_hoop_tension_by_force(p.hoop_relief_tension, p.hoop_relief_increment,
                                                     relief_band_height_, membrane_->pressure(time));
  else if (p.hoop_relief_stretch > 0.0)
    grown = membrane_->relieve_hoop_tension(p.hoop_relief_stretch, p.hoop_relief_increment, relief_band_height_);
  // After the relief, so the correction sees the tension the relief left.
  if (p.pressure_correction == membrane_fe::PressureCorrection::hoop_tension) {
    membrane_->correct_pressure_for_hoop_tension(relief_band_height_);
  } else if (p.pressure_correction == membrane_fe::PressureCorrection::membrane_tension) {
    const auto [z_bottom, z_top] = face_heights();
    membrane_->correct_pressure_for_membrane_tension(relief_band_height_, z_bottom, z_top);
  }
  return grown;
}

double FeMembraneBoundary::max_hoop_growth() const {
  const auto& g = membrane_->hoop_growth();
  return g.empty() ? 1.0 : *std::max_element(g.begin(), g.end());
}

void FeMembraneBoundary::set_cell_pressure(std::function<double(double)> pressure_of_time) {
  membrane_->set_pressure(std::move(pressure_of_time));
}

void FeMembraneBoundary::contact(dem::ParticleStore& particles, double dt) {
  const auto& x = membrane_->positions();
  const auto& v = membrane_->velocities();
  for (unsigned n = 0; n < membrane_->n_nodes(); ++n) {
    positions_[n] = Vec3(x[n][0], x[n][1], x[n][2]);
    velocities_[n] = Vec3(v[n][0], v[n][1], v[n][2]);
  }
  MembraneSurface s;
  s.positions = &positions_;
  s.velocities = &velocities_;
  s.masses = &masses_;
  s.triangles = &triangles_;
  contact_.compute(particles, s, dt, nodal_forces_);
  for (unsigned n = 0; n < membrane_->n_nodes(); ++n) {
    const Vec3& f = nodal_forces_[n];
    if (f.squaredNorm() > 0.0) membrane_->add_external_force(n, dealii::Tensor<1, 3>({f.x(), f.y(), f.z()}));
  }
}

void FeMembraneBoundary::forces(double time) { membrane_->compute_forces(time); }

std::pair<double, double> FeMembraneBoundary::face_heights() const {
  // Each end ring is clamped `overlap_` beyond its platen's face and moves with it.
  const auto& x = membrane_->positions();
  return {x[membrane_->ring_nodes(0).front()][2] + overlap_, x[membrane_->ring_nodes(1).front()][2] - overlap_};
}

double FeMembraneBoundary::volume() const {
  return membrane_->enclosed_volume() - (ring_area_[0] + ring_area_[1]) * overlap_;
}

void FeMembraneBoundary::advance(double dt) {
  membrane_->advance(dt);
  // The platens are solid: a sleeve node that ends the step inside one (beyond its face, within
  // the specimen radius) is put back on the nearer of its surfaces, the face (moving with the
  // platen) or the side. A slack sleeve overtaken by a fast ring would otherwise enter the
  // platen (test_fe_membrane_boundary.cpp), and the sleeve's overlap lies on the side.
  const auto& x = membrane_->positions();
  const auto& v = membrane_->velocities();
  const auto [z_bottom, z_top] = face_heights();
  const double v_bottom = v[membrane_->ring_nodes(0).front()][2], v_top = v[membrane_->ring_nodes(1).front()][2];
  // Nodes clear of the platens' radius (most of the sleeve) are passed over on their squared
  // radius; the 1e-12 margin leaves the hypot below to decide the nodes within round-off of it.
  const double clear_radius2 = radius_ * radius_ * (1.0 + 1e-12);
  for (unsigned n = 0; n < membrane_->n_nodes(); ++n) {
    if (membrane_->is_constrained(n, 0)) continue;  // a ring node, clamped
    if (x[n][0] * x[n][0] + x[n][1] * x[n][1] > clear_radius2) continue;
    const double depth_side = radius_ - std::hypot(x[n][0], x[n][1]);
    if (depth_side <= 0.0) continue;
    const double depth_top = x[n][2] - z_top, depth_bottom = z_bottom - x[n][2];
    // A node moving axially with the platens' field is never moved along the axis; within the
    // platens' height range it cannot enter them, beyond it it lies along their sides.
    const bool axially_free = !membrane_->is_constrained(n, 2);
    if (depth_top > 0.0) {
      if (axially_free && (overlap_ == 0.0 || depth_top < depth_side))
        membrane_->support_node_at_height(n, z_top, v_top);
      else
        membrane_->support_node_at_radius(n, radius_);
    } else if (depth_bottom > 0.0) {
      if (axially_free && (overlap_ == 0.0 || depth_bottom < depth_side))
        membrane_->support_node_at_height(n, z_bottom, v_bottom);
      else
        membrane_->support_node_at_radius(n, radius_);
    }
  }
}

void FeMembraneBoundary::follow_platens(double bottom_velocity_z, double top_velocity_z) {
  membrane_->set_ring_velocity(0, dealii::Tensor<1, 3>({0.0, 0.0, bottom_velocity_z}));
  membrane_->set_ring_velocity(1, dealii::Tensor<1, 3>({0.0, 0.0, top_velocity_z}));
  if (!axial_motion_prescribed_) return;
  const auto& x = membrane_->positions();
  const double z_bottom = x[membrane_->ring_nodes(0).front()][2] + overlap_;
  const double z_top = x[membrane_->ring_nodes(1).front()][2] - overlap_;
  for (unsigned n = 0; n < membrane_->n_nodes(); ++n) {
    if (membrane_->is_constrained(n, 0)) continue;
    const double s = std::clamp((x[n][2] - z_bottom) / (z_top - z_bottom), 0.0, 1.0);
    membrane_->constrain(n, 2, bottom_velocity_z + s * (top_velocity_z - bottom_velocity_z));
  }
}

void FeMembraneBoundary::begin_shear() {
  if (!affine_axial_motion_ || axial_motion_prescribed_) return;
  axial_motion_prescribed_ = true;
  for (unsigned n = 0; n < membrane_->n_nodes(); ++n)
    if (!membrane_->is_constrained(n, 0)) membrane_->constrain(n, 2, membrane_->velocities()[n][2]);
}

Vec3 FeMembraneBoundary::inverted_triangle_centroid() const {
  const auto& t = membrane_->triangles()[membrane_->first_inverted_triangle()];
  const auto& x = membrane_->positions();
  Vec3 c = Vec3::Zero();
  for (const unsigned n : t) c += Vec3(x[n][0], x[n][1], x[n][2]) / 3.0;
  return c;
}

double FeMembraneBoundary::stable_time_step() const { return membrane_->stable_time_step(); }

double FeMembraneBoundary::contact_time_step() const {
  const double m = *std::min_element(masses_.begin(), masses_.end());
  return std::sqrt(m / contact_stiffness_);
}

double FeMembraneBoundary::measured_radial_stress(double height) const {
  // Outward radial load of the grains on the membrane: the nodal reactions f_i (force of the
  // contacts on node i) projected on the node's radial direction; contact normals on a membrane
  // draped into the voids are not radial, so |F_n| alone would overstate it.
  double radial = 0.0;
  for (std::size_t n = 0; n < nodal_forces_.size(); ++n) {
    const Vec3 r(positions_[n].x(), positions_[n].y(), 0.0);
    const double rho = r.norm();
    if (rho > 0.0) radial += nodal_forces_[n].dot(r) / rho;
  }
  const double r_mean = std::sqrt(volume() / (M_PI * height));
  return radial / (2.0 * M_PI * r_mean * height);
}

void FeMembraneBoundary::write_output(const std::string& directory, double time) {
  if (!output_ || output_directory_ != directory) {
    output_ = std::make_unique<membrane_fe::MembraneOutput>(*membrane_, directory, "membrane");
    output_directory_ = directory;
    output_->set_records(resumed_records_);
  }
  output_->write(time);
}


namespace {
// Tensors as flat doubles (x, y, z per node): deal.II types stay out of the archive format.
template <class T>
std::vector<double> flatten(const std::vector<T>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& t : v)
    for (unsigned c = 0; c < 3; ++c) out.push_back(t[c]);
  return out;
}
template <class T>
std::vector<T> unflatten(const std::vector<double>& d) {
  if (d.size() % 3 != 0) throw dem::StateError("checkpoint membrane vector is not a list of 3-vectors");
  std::vector<T> out(d.size() / 3);
  for (std::size_t n = 0; n < out.size(); ++n)
    for (unsigned c = 0; c < 3; ++c) out[n][c] = d[3 * n + c];
  return out;
}
}  // namespace

void FeMembraneBoundary::save(dem::StateWriter& out) const {
  out.section("fe membrane");
  const membrane_fe::MembraneRunState s = membrane_->state();
  for (const auto* v : {&s.velocities, &s.forces, &s.pressure_forces, &s.external_forces, &s.prescribed_velocities,
                        &s.last_pressure_forces, &s.last_external_forces, &s.last_increment})
    out.put(flatten(*v));
  out.put(flatten(s.positions));
  out.put(s.have_last_step);
  out.put(s.energy);
  out.put(s.min_area_ratio);
  out.put(s.inverted_triangles);
  out.put(s.hoop_growth);
  out.put(s.pressure_corrections);
  out.put(positions_);
  out.put(velocities_);
  out.put(nodal_forces_);
  out.put(axial_motion_prescribed_);
  contact_.save(out);
  const auto records = output_ ? output_->records() : resumed_records_;
  out.put<std::uint64_t>(records.size());
  for (const auto& [t, name] : records) {
    out.put(t);
    out.put(name);
  }
}

void FeMembraneBoundary::load(dem::StateReader& in) {
  in.section("fe membrane");
  membrane_fe::MembraneRunState s;
  for (auto* v : {&s.velocities, &s.forces, &s.pressure_forces, &s.external_forces, &s.prescribed_velocities,
                  &s.last_pressure_forces, &s.last_external_forces, &s.last_increment})
    *v = unflatten<dealii::Tensor<1, 3>>(in.get<std::vector<double>>());
  s.positions = unflatten<dealii::Point<3>>(in.get<std::vector<double>>());
  in.get(s.have_last_step);
  in.get(s.energy);
  in.get(s.min_area_ratio);
  in.get(s.inverted_triangles);
  s.hoop_growth = in.get<std::vector<double>>();
  s.pressure_corrections = in.get<std::vector<double>>();
  try {
    membrane_->set_state(s);
  } catch (const std::invalid_argument& e) {
    throw dem::StateError(std::string("checkpoint membrane does not fit the scene's mesh: ") + e.what());
  }
  in.get(positions_);
  in.get(velocities_);
  in.get(nodal_forces_);
  bool prescribed = false;
  in.get(prescribed);
  if (prescribed) {
    // The constraint flags, with the prescribed velocities the state holds (begin_shear would
    // take the nodes' current velocities instead, which follow_platens has since moved on).
    axial_motion_prescribed_ = true;
    for (unsigned n = 0; n < membrane_->n_nodes(); ++n)
      if (!membrane_->is_constrained(n, 0)) membrane_->constrain(n, 2, s.prescribed_velocities[n][2]);
  }
  contact_.load(in);
  resumed_records_.resize(in.get<std::uint64_t>());
  for (auto& [t, name] : resumed_records_) {
    in.get(t);
    in.get(name);
  }
  output_.reset();
}
}  // namespace demfe::coupling
