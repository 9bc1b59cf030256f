#include "dem/breakage.h"

#include "dem/state_archive.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace demfe::dem {

std::vector<Vec3> fragment_offsets(int fragments, const Vec3& major, const Vec3& minor, double a) {
  switch (fragments) {
    case 2:
      return {a * minor, -a * minor};
    case 3: {
      const double h = 0.5 * std::sqrt(3.0) * a;
      return {a * major, -0.5 * a * major + h * minor, -0.5 * a * major - h * minor};
    }
    case 4: {
      const double s = a / std::sqrt(2.0);
      return {s * (major + minor), s * (major - minor), s * (-major + minor), s * (-major - minor)};
    }
    default:
      throw std::invalid_argument("fragments = " + std::to_string(fragments) + ": expected 2, 3 or 4");
  }
}

double fragment_radius(double parent_radius, int fragments) {
  return parent_radius * std::cbrt(1.0 / static_cast<double>(fragments));
}

std::vector<std::size_t> split_particle(System& system, std::size_t index, const Mat3& directions,
                                        int fragments, std::uint32_t release_steps) {
  ParticleStore& p = system.particles();
  if (index >= p.size()) throw std::out_of_range("split_particle: particle index out of range");
  const double r = p.radius[index];
  const double rf = fragment_radius(r, fragments);
  const std::vector<Vec3> offsets =
      fragment_offsets(fragments, directions.col(0), directions.col(2), r - rf);
  const Vec3 x = p.position[index], v = p.velocity[index], w = p.angular_velocity[index];
  const int material = p.material[index];
  const std::uint32_t flags = p.flags[index];
  const bool breakage = p.has_breakage_arrays();
  const unsigned generation = breakage ? p.generation[index] + 1u : 0u;
  const GlobalId origin = breakage ? p.origin[index] : p.global_id[index];
  const Vec3 rotation = p.has_cumulative_rotation() ? p.cumulative_rotation[index] : Vec3::Zero();
  // A parent still releasing an overlap (it is itself a fresh fragment) passes what is left of
  // it to its fragments: they lie inside it, so their overlaps with that partner are no larger.
  const std::vector<System::ActiveRelease> inherited = system.active_releases(p.global_id[index]);
  system.remove_particle(index);
  std::vector<std::size_t> created;
  created.reserve(offsets.size());
  for (const Vec3& o : offsets) {
    const std::size_t k = system.add_particle(x + o, rf, material);
    p.velocity[k] = v + w.cross(o);
    p.angular_velocity[k] = w;
    p.flags[k] = flags;
    if (breakage) {
      p.generation[k] = static_cast<std::uint16_t>(generation);
      p.origin[k] = origin;
    }
    if (p.has_cumulative_rotation()) p.cumulative_rotation[k] = rotation;
    created.push_back(k);
  }
  for (const auto& rel : inherited) {
    const std::size_t q = p.index_of(rel.partner);
    if (q == ParticleStore::npos) continue;
    for (const std::size_t k : created) {
      const double overlap = rf + p.radius[q] - (p.position[k] - p.position[q]).norm();
      if (overlap > 0.0)
        system.release_overlap(p.global_id[k], rel.partner, std::min(overlap, rel.offset), rel.steps_left);
    }
  }
  if (release_steps > 0)
    for (std::size_t a = 0; a < created.size(); ++a)
      for (std::size_t b = a + 1; b < created.size(); ++b) {
        const double overlap = 2.0 * rf - (p.position[created[a]] - p.position[created[b]]).norm();
        system.release_overlap(p.global_id[created[a]], p.global_id[created[b]], overlap, release_steps);
      }
  return created;
}

void BreakageSettings::validate() const {
  strength.validate();
  if (fragments < 2 || fragments > 4)
    throw std::invalid_argument("fragments = " + std::to_string(fragments) + ": expected 2, 3 or 4");
}

BreakageModel::BreakageModel(const BreakageSettings& settings, std::uint64_t seed)
    : settings_(settings), rng_(seed) {
  settings_.validate();
}

void BreakageModel::assign_strengths(System& system) {
  ParticleStore& p = system.particles();
  p.enable_breakage_arrays();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (std::isinf(p.strength[i]) && p.is_grain(i)) p.strength[i] = settings_.strength.sample(2.0 * p.radius[i], rng_);
}

void BreakageModel::set_strength_factor(double factor) {
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("strength factor must be positive and finite");
  strength_factor_ = factor;
}

std::vector<BreakageEvent> BreakageModel::take_events() {
  std::vector<BreakageEvent> out;
  out.swap(events_);
  return out;
}

std::size_t BreakageModel::check(System& system, double time,
                                 const std::vector<BoundaryContact>& boundary_contacts) {
  ParticleStore& p = system.particles();
  if (!p.has_breakage_arrays()) assign_strengths(system);
  particle_stresses(system, stress_, boundary_contacts);
  struct Candidate {
    GlobalId id;
    Mat3 directions;
  };
  std::vector<Candidate> broken;
  BondSet& bonds = system.bonds();
  // Mode `protect`: a grain holding an intact bond cannot break.
  std::vector<std::uint32_t> bonded;
  if (!bonds.empty() && bonds.breakage_mode == BondBreakageMode::protect) bonded = bonds.bonds_per_particle(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    // q from the deviator: q = sqrt(s':s'/3), the octahedral shear stress without an
    // eigen-decomposition; principal directions are needed only for the grains that break.
    const Mat3& s = stress_[i];
    const Mat3 dev = s - (s.trace() / 3.0) * Mat3::Identity();
    const double q = std::sqrt(dev.cwiseProduct(dev).sum() / 3.0);
    if (!std::isfinite(q))
      throw std::runtime_error("breakage check: grain " + std::to_string(p.global_id[i]) +
                               " has a non-finite stress (the run became unstable)");
    p.octahedral_stress[i] = q;
    const double strength = strength_factor_ * p.strength[i];
    if (!(q >= strength) || (!bonded.empty() && bonded[i] > 0)) continue;
    BreakageEvent ev;
    ev.time = time;
    ev.parent = p.global_id[i];
    ev.origin = p.origin[i];
    ev.diameter = 2.0 * p.radius[i];
    ev.q = q;
    ev.strength = strength;
    ev.generation = p.generation[i];
    events_.push_back(ev);
    if (p.generation[i] == 0) {
      ++originals_broken_;
      original_mass_broken_ += p.mass[i];
    }
    broken.push_back({p.global_id[i], principal_stresses(s).directions});
  }
  // All grains over strength break in this round, in store order (reproducible).
  for (const Candidate& c : broken) {
    const std::size_t i = p.index_of(c.id);
    const std::vector<std::size_t> parent_bonds = bonds.bonds_of(c.id);
    const std::vector<std::size_t> fragments =
        split_particle(system, i, c.directions, settings_.fragments, settings_.release_steps);
    for (const std::size_t k : fragments) p.strength[k] = settings_.strength.sample(2.0 * p.radius[k], rng_);
    if (bonds.breakage_mode != BondBreakageMode::durable) continue;
    // Mode `durable`: each bond of the parent goes on to the fragment nearest its partner.
    for (const std::size_t k : parent_bonds) {
      const Bond& b = bonds.bonds()[k];
      const GlobalId partner = b.a == c.id ? b.b : b.a;
      const Vec3& xp = p.position[p.index_of(partner)];
      std::size_t nearest = fragments.front();
      for (const std::size_t f : fragments)
        if ((p.position[f] - xp).squaredNorm() < (p.position[nearest] - xp).squaredNorm()) nearest = f;
      bonds.reattach(k, c.id, p.global_id[nearest], p);
    }
  }
  // Mode `delete`: the bonds of the broken grains fail with them.
  if (!broken.empty() && !bonds.empty()) bonds.resolve_indices(p, time);
  total_ += broken.size();
  return broken.size();
}


void BreakageModel::save(StateWriter& out) const {
  out.section("breakage");
  out.put_rng(rng_);
  out.put(strength_factor_);
  out.put(events_);
  out.put<std::uint64_t>(total_);
  out.put<std::uint64_t>(originals_broken_);
  out.put(original_mass_broken_);
}

void BreakageModel::load(StateReader& in) {
  in.section("breakage");
  in.get_rng(rng_);
  in.get(strength_factor_);
  in.get(events_);
  total_ = in.get<std::uint64_t>();
  originals_broken_ = in.get<std::uint64_t>();
  in.get(original_mass_broken_);
}
}  // namespace demfe::dem
