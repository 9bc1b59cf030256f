#include "dem/particle_store.h"

#include "dem/state_archive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace demfe::dem {

std::size_t ParticleStore::add(const Vec3& x, double r, double rho, int mat) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw std::invalid_argument("ParticleStore::add: radius must be positive and finite");
  if (!(rho > 0.0) || !std::isfinite(rho))
    throw std::invalid_argument("ParticleStore::add: density must be positive and finite");
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double I = 0.4 * m * r * r;  // solid sphere
  position.push_back(x);
  velocity.push_back(Vec3::Zero());
  angular_velocity.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(I);
  inv_inertial_mass.push_back(1.0 / m);
  inv_inertial_inertia.push_back(1.0 / I);
  material.push_back(mat);
  const GlobalId id = next_id_++;
  global_id.push_back(id);
  flags.push_back(0);
  if (cumulative_rotation_enabled_) cumulative_rotation.push_back(Vec3::Zero());
  if (breakage_enabled_) {
    strength.push_back(std::numeric_limits<double>::infinity());
    generation.push_back(0);
    origin.push_back(id);
    octahedral_stress.push_back(0.0);
  }
  const std::size_t i = size() - 1;
  index_of_id_[id] = i;
  return i;
}

void ParticleStore::remove(std::size_t i) {
  if (i >= size()) throw std::out_of_range("ParticleStore::remove: index out of range");
  const std::size_t last = size() - 1;
  index_of_id_.erase(global_id[i]);
  if (i != last) {
    position[i] = position[last];
    velocity[i] = velocity[last];
    angular_velocity[i] = angular_velocity[last];
    force[i] = force[last];
    torque[i] = torque[last];
    radius[i] = radius[last];
    mass[i] = mass[last];
    inertia[i] = inertia[last];
    inv_inertial_mass[i] = inv_inertial_mass[last];
    inv_inertial_inertia[i] = inv_inertial_inertia[last];
    material[i] = material[last];
    global_id[i] = global_id[last];
    flags[i] = flags[last];
    if (cumulative_rotation_enabled_) cumulative_rotation[i] = cumulative_rotation[last];
    if (breakage_enabled_) {
      strength[i] = strength[last];
      generation[i] = generation[last];
      origin[i] = origin[last];
      octahedral_stress[i] = octahedral_stress[last];
    }
    index_of_id_[global_id[i]] = i;
  }
  position.pop_back();
  velocity.pop_back();
  angular_velocity.pop_back();
  force.pop_back();
  torque.pop_back();
  radius.pop_back();
  mass.pop_back();
  inertia.pop_back();
  inv_inertial_mass.pop_back();
  inv_inertial_inertia.pop_back();
  material.pop_back();
  global_id.pop_back();
  flags.pop_back();
  if (cumulative_rotation_enabled_) cumulative_rotation.pop_back();
  if (breakage_enabled_) {
    strength.pop_back();
    generation.pop_back();
    origin.pop_back();
    octahedral_stress.pop_back();
  }
}

namespace {
template <class T>
void permute(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void ParticleStore::reorder(const std::vector<std::size_t>& order) {
  if (order.size() != size()) throw std::invalid_argument("ParticleStore::reorder: order has the wrong length");
  std::vector<char> seen(size(), 0);
  for (const std::size_t i : order) {
    if (i >= size() || seen[i]) throw std::invalid_argument("ParticleStore::reorder: order is not a permutation");
    seen[i] = 1;
  }
  permute(position, order);
  permute(velocity, order);
  permute(angular_velocity, order);
  permute(force, order);
  permute(torque, order);
  permute(radius, order);
  permute(mass, order);
  permute(inertia, order);
  permute(inv_inertial_mass, order);
  permute(inv_inertial_inertia, order);
  permute(material, order);
  permute(global_id, order);
  permute(flags, order);
  if (cumulative_rotation_enabled_) permute(cumulative_rotation, order);
  if (breakage_enabled_) {
    permute(strength, order);
    permute(generation, order);
    permute(origin, order);
    permute(octahedral_stress, order);
  }
  for (std::size_t k = 0; k < size(); ++k) index_of_id_[global_id[k]] = k;
}

std::size_t ParticleStore::index_of(GlobalId id) const {
  const auto it = index_of_id_.find(id);
  return it == index_of_id_.end() ? npos : it->second;
}

void ParticleStore::set_radius(std::size_t i, double r, double rho) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw std::invalid_argument("ParticleStore::set_radius: radius must be positive and finite");
  radius[i] = r;
  mass[i] = rho * 4.0 / 3.0 * M_PI * r * r * r;
  inertia[i] = 0.4 * mass[i] * r * r;
  inv_inertial_mass[i] = 1.0 / mass[i];
  inv_inertial_inertia[i] = 1.0 / inertia[i];
}

void ParticleStore::set_inertia_scale(std::size_t i, double scale) {
  if (!(scale >= 1.0)) throw std::invalid_argument("ParticleStore: inertia scale must be >= 1");
  inv_inertial_mass[i] = 1.0 / (scale * mass[i]);
  inv_inertial_inertia[i] = 1.0 / (scale * inertia[i]);
}

void ParticleStore::enable_cumulative_rotation() {
  if (cumulative_rotation_enabled_) return;
  cumulative_rotation_enabled_ = true;
  cumulative_rotation.assign(size(), Vec3::Zero());
}

void ParticleStore::enable_breakage_arrays() {
  if (breakage_enabled_) return;
  breakage_enabled_ = true;
  strength.assign(size(), std::numeric_limits<double>::infinity());
  generation.assign(size(), 0);
  origin = global_id;
  octahedral_stress.assign(size(), 0.0);
}

double ParticleStore::min_radius() const {
  return empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}

double ParticleStore::max_radius() const {
  return empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}

std::size_t ParticleStore::grain_count() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < size(); ++i) n += is_grain(i);
  return n;
}

double ParticleStore::min_grain_radius() const {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < size(); ++i)
    if (is_grain(i)) r = std::min(r, radius[i]);
  return std::isinf(r) ? 0.0 : r;
}

double ParticleStore::max_grain_radius() const {
  double r = 0.0;
  for (std::size_t i = 0; i < size(); ++i)
    if (is_grain(i)) r = std::max(r, radius[i]);
  return r;
}

void ParticleStore::save(StateWriter& out) const {
  out.section("particles");
  out.put(position);
  out.put(velocity);
  out.put(angular_velocity);
  out.put(force);
  out.put(torque);
  out.put(radius);
  out.put(mass);
  out.put(inertia);
  out.put(inv_inertial_mass);
  out.put(inv_inertial_inertia);
  out.put(material);
  out.put(global_id);
  out.put(flags);
  out.put(cumulative_rotation_enabled_);
  out.put(cumulative_rotation);
  out.put(breakage_enabled_);
  out.put(strength);
  out.put(generation);
  out.put(origin);
  out.put(octahedral_stress);
  out.put(next_id_);
}

void ParticleStore::load(StateReader& in) {
  in.section("particles");
  in.get(position);
  in.get(velocity);
  in.get(angular_velocity);
  in.get(force);
  in.get(torque);
  in.get(radius);
  in.get(mass);
  in.get(inertia);
  in.get(inv_inertial_mass);
  in.get(inv_inertial_inertia);
  in.get(material);
  in.get(global_id);
  in.get(flags);
  in.get(cumulative_rotation_enabled_);
  in.get(cumulative_rotation);
  in.get(breakage_enabled_);
  in.get(strength);
  in.get(generation);
  in.get(origin);
  in.get(octahedral_stress);
  in.get(next_id_);
  const std::size_t n = radius.size();
  const bool consistent =
      position.size() == n && velocity.size() == n && angular_velocity.size() == n && force.size() == n &&
      torque.size() == n && mass.size() == n && inertia.size() == n && inv_inertial_mass.size() == n &&
      inv_inertial_inertia.size() == n && material.size() == n && global_id.size() == n && flags.size() == n &&
      cumulative_rotation.size() == (cumulative_rotation_enabled_ ? n : 0) &&
      strength.size() == (breakage_enabled_ ? n : 0) && generation.size() == strength.size() &&
      origin.size() == strength.size() && octahedral_stress.size() == strength.size();
  if (!consistent) throw StateError("checkpoint particle arrays have different lengths");
  index_of_id_.clear();
  index_of_id_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) index_of_id_[global_id[i]] = i;
}

}  // namespace demfe::dem
