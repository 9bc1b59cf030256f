#include "coupling/bonded_ball_membrane.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace demfe::coupling {

namespace {
std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

void BondedBallMembraneSettings::validate() const {
  if (!(ball_diameter > 0.0) || !std::isfinite(ball_diameter))
    throw std::invalid_argument("bonded-ball membrane: ball diameter = " + num(ball_diameter) + " m, expected > 0");
  if (!(extension >= 0.0) || !std::isfinite(extension))
    throw std::invalid_argument("bonded-ball membrane: extension = " + num(extension) + ", expected >= 0");
  if (!(bond_stiffness > 0.0) || !std::isfinite(bond_stiffness))
    throw std::invalid_argument("bonded-ball membrane: bond stiffness = " + num(bond_stiffness) +
                                " N/m, expected > 0");
  if (!(bond_shear_stiffness_ratio >= 0.0) || bond_shear_stiffness_ratio > 1.0)
    throw std::invalid_argument("bonded-ball membrane: bond shear stiffness ratio = " +
                                num(bond_shear_stiffness_ratio) + ", expected 0 .. 1");
  if (!(bond_strength > 0.0))
    throw std::invalid_argument("bonded-ball membrane: bond strength = " + num(bond_strength) + " N, expected > 0");
  if (!(hoop_relief_stretch > 0.0))
    throw std::invalid_argument("bonded-ball membrane: hoop relief stretch = " + num(hoop_relief_stretch) +
                                ", expected > 0");
  if (!(compression_stiffness_ratio > 0.0) || compression_stiffness_ratio > 1.0)
    throw std::invalid_argument("bonded-ball membrane: compression stiffness ratio = " +
                                num(compression_stiffness_ratio) + ", expected > 0 and <= 1");
  if (!(hoop_relief_expansion >= 0.0) || hoop_relief_expansion > 0.1)
    throw std::invalid_argument("bonded-ball membrane: hoop relief expansion = " + num(hoop_relief_expansion) +
                                ", expected 0 .. 0.1");
}

BondedBallMembrane::BondedBallMembrane(dem::System& system, std::size_t bottom_wall, std::size_t top_wall,
                                       double specimen_radius, double axis_x, double axis_y,
                                       const BondedBallMembraneSettings& settings)
    : system_(system), bottom_(bottom_wall), top_(top_wall), specimen_radius_(specimen_radius), axis_x_(axis_x),
      axis_y_(axis_y), settings_(settings) {
  settings_.validate();
  system_.boundary_bonds().compression_stiffness_factor = settings_.compression_stiffness_ratio;
  if (!(specimen_radius_ > 0.0))
    throw std::invalid_argument("bonded-ball membrane: specimen radius = " + num(specimen_radius_) +
                                " m, expected > 0");
  const std::size_t planes = system_.walls().planes.size();
  if (bottom_ >= planes || top_ >= planes)
    throw std::invalid_argument("bonded-ball membrane: the system has no platen walls " + std::to_string(bottom_) +
                                " and " + std::to_string(top_));
}

void BondedBallMembrane::build() {
  if (built()) throw std::logic_error("bonded-ball membrane: built twice");
  const double d = settings_.ball_diameter, r = 0.5 * d;
  // n balls touching on a circle: chord d = 2 R_c sin(pi/n); R_c grows with n, so the smallest n
  // with R_c >= R_0 + r.
  per_row_ = static_cast<std::size_t>(std::ceil(M_PI / std::asin(std::min(1.0, d / (2.0 * (specimen_radius_ + r))))));
  if (per_row_ < 6)
    throw std::invalid_argument("bonded-ball membrane: balls of " + num(d) + " m fit only " +
                                std::to_string(per_row_) + " times around a specimen of radius " +
                                num(specimen_radius_) + " m (at least 6 needed)");
  ring_radius_ = d / (2.0 * std::sin(M_PI / static_cast<double>(per_row_)));
  const auto& planes = system_.walls().planes;
  const double zb = planes[bottom_].point.z(), zt = planes[top_].point.z();
  const double h = zt - zb;
  // Rows about d_b sqrt(3)/2 apart, spaced exactly so that the last clamped row at each end
  // touches the platen's face from outside (z_b - r_b, z_t + r_b): no clamped ball reaches into
  // the specimen, where it would hold grains like a ledge of the platen.
  const double span = h + 2.0 * r;
  const long intervals = std::max(2L, std::lround(span / (d * std::sqrt(3.0) / 2.0)));
  const double dz = span / static_cast<double>(intervals);
  const long beyond = std::max(0L, static_cast<long>(std::ceil((0.5 * settings_.extension * h - r) / dz - 1e-9)));
  const std::size_t rows = static_cast<std::size_t>(intervals + 1 + 2 * beyond);
  const double first = zb - r - static_cast<double>(beyond) * dz;
  const std::size_t n = per_row_;
  balls_.reserve(rows * n);
  clamp_.resize(rows);
  dem::ParticleStore& p = system_.particles();
  for (std::size_t k = 0; k < rows; ++k) {
    const double z = first + static_cast<double>(k) * dz;
    const long j = static_cast<long>(k) - beyond;  // 0 and `intervals`: the rows at the faces
    clamp_[k] = j <= 0 ? -1 : (j >= intervals ? 1 : 0);
    const double offset = (k % 2) * M_PI / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double theta = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n) + offset;
      const std::size_t at = system_.add_particle(
          dem::Vec3(axis_x_ + ring_radius_ * std::cos(theta), axis_y_ + ring_radius_ * std::sin(theta), z), r,
          settings_.material);
      p.flags[at] |= dem::ParticleFlags::boundary;
      if (clamp_[k] != 0 && !settings_.end_loops_slide_radially) p.flags[at] |= dem::ParticleFlags::driven;
      balls_.push_back(p.global_id[at]);
    }
  }
  // Contact bonds: in the row to the next ball; to the row above, the two balls nearest in angle.
  dem::BondProperties bond;
  bond.kind = dem::BondKind::contact;
  bond.normal_stiffness = settings_.bond_stiffness;
  bond.shear_stiffness = settings_.bond_shear_stiffness_ratio * settings_.bond_stiffness;
  bond.normal_strength = bond.shear_strength = settings_.bond_strength;
  dem::BondSet& bonds = system_.boundary_bonds();
  auto id = [&](std::size_t row, std::size_t i) { return balls_[row * n + (i % n)]; };
  for (std::size_t k = 0; k < rows; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      bonds.add(p, id(k, i), id(k, i + 1), bond);
      if (k + 1 == rows) continue;
      // Row k+1 is turned by +pi/n (k even) or -pi/n (k odd) relative to row k.
      bonds.add(p, id(k, i), id(k + 1, i), bond);
      bonds.add(p, id(k, i), id(k + 1, k % 2 == 0 ? i + n - 1 : i + 1), bond);
    }
  index_slots();
  system_.particles_changed();
}

std::size_t BondedBallMembrane::free_row_count() const {
  return static_cast<std::size_t>(std::count(clamp_.begin(), clamp_.end(), 0));
}

void BondedBallMembrane::index_slots() {
  index_cache_.assign(balls_.size(), dem::ParticleStore::npos);
  slot_of_.clear();
  for (std::size_t k = 0; k < balls_.size(); ++k) slot_of_.emplace(balls_[k], k);
}

std::size_t BondedBallMembrane::index(std::size_t k) const {
  const dem::ParticleStore& p = system_.particles();
  std::size_t& i = index_cache_[k];
  if (i >= p.size() || p.global_id[i] != balls_[k]) {
    i = p.index_of(balls_[k]);
    if (i == dem::ParticleStore::npos)
      throw std::logic_error("bonded-ball membrane: ball " + std::to_string(balls_[k]) + " no longer exists");
  }
  return i;
}

void BondedBallMembrane::set_cell_pressure(std::function<double(double)> pressure_of_time) {
  pressure_of_time_ = std::move(pressure_of_time);
}

void BondedBallMembrane::follow_platens(double bottom_velocity_z, double top_velocity_z) {
  dem::ParticleStore& p = system_.particles();
  const auto& planes = system_.walls().planes;
  const double zb = planes[bottom_].point.z(), zt = planes[top_].point.z();
  for (std::size_t k = 0; k < clamp_.size(); ++k) {
    if (clamp_[k] == 0 && !settings_.affine_axial_motion) continue;
    for (std::size_t i = 0; i < per_row_; ++i) {
      dem::Vec3& v = p.velocity[index(k * per_row_ + i)];
      double v_z = clamp_[k] < 0 ? bottom_velocity_z : top_velocity_z;
      if (clamp_[k] == 0) {
        // The platens' affine field at the ball's height, v_b + (v_t - v_b)(z - z_b)/(z_t - z_b).
        const double s = std::clamp((p.position[index(k * per_row_ + i)].z() - zb) / (zt - zb), 0.0, 1.0);
        v_z = bottom_velocity_z + s * (top_velocity_z - bottom_velocity_z);
      }
      const bool radially_free = clamp_[k] == 0 || settings_.end_loops_slide_radially;
      v = radially_free ? dem::Vec3(v.x(), v.y(), v_z) : dem::Vec3(0.0, 0.0, v_z);
    }
  }
}

BondedBallMembrane::RowShape BondedBallMembrane::row_shape(std::size_t row) const {
  const dem::ParticleStore& p = system_.particles();
  RowShape s;
  double r_mean = 0.0;
  const std::size_t n = per_row_;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = index(row * n + i), b = index(row * n + (i + 1) % n);
    const dem::Vec3& xa = p.position[a];
    const dem::Vec3& xb = p.position[b];
    s.z += xa.z();
    r_mean += p.radius[a];
    s.perimeter += std::hypot(xb.x() - xa.x(), xb.y() - xa.y());
    // Shoelace about the axis: A = 1/2 sum (x_a y_b - x_b y_a).
    s.area += 0.5 * ((xa.x() - axis_x_) * (xb.y() - axis_y_) - (xb.x() - axis_x_) * (xa.y() - axis_y_));
  }
  s.z /= static_cast<double>(n);
  r_mean /= static_cast<double>(n);
  s.inner_area = s.area - s.perimeter * r_mean + M_PI * r_mean * r_mean;
  return s;
}

void BondedBallMembrane::forces() {
  system_.compute_boundary_bond_forces();
  if (settings_.hoop_relief_interval > 0 && system_.step_count() % settings_.hoop_relief_interval == 0)
    relieve_hoop_tension();
  apply_cell_pressure();
  if (settings_.end_loops_slide_radially || settings_.affine_axial_motion) hold_axially();
}

void BondedBallMembrane::apply_cell_pressure() {
  applied_radial_ = applied_vertical_ = 0.0;
  const double sigma3 = pressure_of_time_ ? pressure_of_time_(system_.time()) : 0.0;
  if (sigma3 == 0.0) return;
  dem::ParticleStore& p = system_.particles();
  const std::size_t n = per_row_, rows = clamp_.size();
  shape_.resize(rows);
  std::vector<RowShape>& shape = shape_;
  for (std::size_t k = 0; k < rows; ++k) shape[k] = row_shape(k);
  const auto& planes = system_.walls().planes;
  const double zb = planes[bottom_].point.z(), zt = planes[top_].point.z();
  for (std::size_t k = 1; k + 1 < rows; ++k) {
    if (clamp_[k] != 0) continue;
    // The row's band, halfway to its neighbours, within the platens (the specimen's height).
    const double thickness = std::max(0.0, std::min(zt, 0.5 * (shape[k].z + shape[k + 1].z)) -
                                               std::max(zb, 0.5 * (shape[k - 1].z + shape[k].z)));
    // The row's share of the lateral area: 2 pi R_in t on the circle of its inner area A_in.
    const double f_row = sigma3 * 2.0 * M_PI * std::sqrt(std::max(0.0, shape[k].inner_area) / M_PI) * thickness;
    const double f_z = sigma3 * 0.5 * (shape[k + 1].inner_area - shape[k - 1].inner_area) / static_cast<double>(n);
    // Each ball's share is its projected length |x_{i+1} - x_{i-1}| / 2 of the row's, along
    // z x (x_{i+1} - x_{i-1}), which points towards the axis for the counter-clockwise rows.
    inward_.resize(n);
    double projected = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const dem::Vec3& prev = p.position[index(k * n + (i + n - 1) % n)];
      const dem::Vec3& next = p.position[index(k * n + (i + 1) % n)];
      inward_[i] = dem::Vec3(-(next.y() - prev.y()), next.x() - prev.x(), 0.0);
      projected += inward_[i].norm();
    }
    if (!(projected > 0.0)) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const dem::Vec3 f_h = (f_row / projected) * inward_[i];
      p.force[index(k * n + i)] += f_h + dem::Vec3(0.0, 0.0, f_z);
      applied_radial_ += f_h.norm();
      applied_vertical_ += f_z;
    }
  }
}

void BondedBallMembrane::hold_axially() {
  // No net axial force (gravity included) on the balls whose axial motion is prescribed: the
  // leapfrog keeps the velocity follow_platens() set, while the forces move them radially and
  // around. (The fixed end loops are driven particles, which forces do not move at all.)
  dem::ParticleStore& p = system_.particles();
  const double g_z = system_.settings().gravity.z();
  for (std::size_t k = 0; k < clamp_.size(); ++k) {
    const bool held = clamp_[k] == 0 ? settings_.affine_axial_motion : settings_.end_loops_slide_radially;
    if (!held) continue;
    for (std::size_t i = 0; i < per_row_; ++i) {
      const std::size_t a = index(k * per_row_ + i);
      p.force[a].z() = -p.mass[a] * g_z;
    }
  }
}

void BondedBallMembrane::relieve_hoop_tension() {
  if (settings_.hoop_relief_expansion == 0.0) return;
  dem::ParticleStore& p = system_.particles();
  dem::BondSet& bonds = system_.boundary_bonds();
  const std::size_t n = per_row_, rows = clamp_.size();
  // A row's stretch is the mean elastic stretch F_n / k_n of its in-row bonds: the hoop tension
  // the ring actually carries, which squeezes the specimen. (The bond forces are integrated
  // from the motion, so they need not follow the gaps between the balls.)
  std::vector<double> stretch(rows, 0.0);
  for (const dem::Bond& b : bonds.bonds()) {
    const std::size_t ka = slot_of_.at(b.a) / n, kb = slot_of_.at(b.b) / n;
    if (ka == kb) stretch[ka] += b.normal_force / (b.properties.normal_stiffness * b.properties.area());
  }
  std::vector<double> growth(balls_.size(), 0.0);
  bool any = false;
  for (std::size_t k = 0; k < rows; ++k) {
    if (clamp_[k] != 0) continue;
    double r_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) r_sum += p.radius[index(k * n + i)];
    if (stretch[k] <= settings_.hoop_relief_stretch * r_sum) continue;  // both summed over the n bonds
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = index(k * n + i);
      growth[k * n + i] = settings_.hoop_relief_expansion * p.radius[a];
      system_.set_radius(a, p.radius[a] + growth[k * n + i]);
    }
    any = true;
    ++reliefs_;
  }
  if (!any) return;
  const auto& all = bonds.bonds();
  for (std::size_t b = 0; b < all.size(); ++b) {
    const double grow = growth[slot_of_.at(all[b].a)] + growth[slot_of_.at(all[b].b)];
    if (grow > 0.0) bonds.lengthen(b, grow);
  }
}

double BondedBallMembrane::volume() const {
  if (!built()) {
    const auto& planes = system_.walls().planes;
    return M_PI * specimen_radius_ * specimen_radius_ * (planes[top_].point.z() - planes[bottom_].point.z());
  }
  const auto& planes = system_.walls().planes;
  const double zb = planes[bottom_].point.z(), zt = planes[top_].point.z();
  double v = 0.0;
  RowShape lower = row_shape(0);
  for (std::size_t k = 1; k < clamp_.size(); ++k) {
    const RowShape upper = row_shape(k);
    // A_in linear in z between the rows, integrated over the part of [z_k-1, z_k] between the platens.
    const double a = std::max(lower.z, zb), b = std::min(upper.z, zt);
    if (b > a && upper.z > lower.z) {
      auto at = [&](double z) {
        return lower.inner_area + (upper.inner_area - lower.inner_area) * (z - lower.z) / (upper.z - lower.z);
      };
      v += 0.5 * (b - a) * (at(a) + at(b));
    }
    lower = upper;
  }
  return v;
}

double BondedBallMembrane::measured_radial_stress(double height) const {
  if (!built() || !(height > 0.0)) return 0.0;
  const dem::ParticleStore& p = system_.particles();
  const auto& pairs = system_.pair_list();
  double radial = 0.0;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const std::uint32_t i = pairs[c].i, j = pairs[c].j;
    const bool ball_i = !p.is_grain(i), ball_j = !p.is_grain(j);
    if (ball_i == ball_j) continue;
    const dem::Vec3& f = system_.pair_force(c);  // on j
    const dem::Vec3 on_ball = ball_j ? f : dem::Vec3(-f);
    const dem::Vec3& x = p.position[ball_j ? j : i];
    const double rx = x.x() - axis_x_, ry = x.y() - axis_y_, rho = std::hypot(rx, ry);
    if (rho > 0.0) radial += (on_ball.x() * rx + on_ball.y() * ry) / rho;
  }
  const double r = std::sqrt(volume() / (M_PI * height));
  return radial / (2.0 * M_PI * r * height);
}

std::size_t BondedBallMembrane::contact_count() const {
  const dem::ParticleStore& p = system_.particles();
  const auto& pairs = system_.pair_list();
  std::size_t count = 0;
  for (std::size_t c = 0; c < pairs.size(); ++c)
    count += p.is_grain(pairs[c].i) != p.is_grain(pairs[c].j) && system_.pair_force(c).squaredNorm() > 0.0;
  return count;
}

void BondedBallMembrane::save(dem::StateWriter& out) const {
  out.section("bonded-ball membrane");
  out.put<std::uint64_t>(per_row_);
  out.put(ring_radius_);
  out.put(balls_);
  out.put(clamp_);
  out.put(reliefs_);
}

void BondedBallMembrane::load(dem::StateReader& in) {
  in.section("bonded-ball membrane");
  per_row_ = in.get<std::uint64_t>();
  in.get(ring_radius_);
  in.get(balls_);
  in.get(clamp_);
  in.get(reliefs_);
  index_slots();
}

}  // namespace demfe::coupling
