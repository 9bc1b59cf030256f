#include "dem/bonds.h"

#include "dem/parallel_loops.h"
#include "dem/state_archive.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <unordered_set>

#include "dem/neighbour_search.h"

namespace demfe::dem {

namespace {

// Normal force after an increment k du of a bond whose stiffness is k in tension (F > 0) and
// beta k in compression: elastic and piecewise linear in the stretch, so the force crosses zero
// where the stretch does, whichever way the step goes. At beta = 1 it is force + k_du exactly
// (force/1 and 1 next are exact in floating point), so equally stiff bonds need no branch.
double bilinear_normal_force(double force, double k_du, double beta) {
  const double stretch = force > 0.0 ? force : force / beta;  // in units of k [N]
  const double next = stretch + k_du;
  return next > 0.0 ? next : beta * next;
}

// Rotates v about the unit axis u by the angle with cosine c and sine s (Rodrigues' formula).
inline Vec3 rotate(const Vec3& v, const Vec3& u, double c, double s) {
  return c * v + s * u.cross(v) + (1.0 - c) * u.dot(v) * u;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

std::string to_string(BondFailure failure) {
  switch (failure) {
    case BondFailure::intact: return "intact";
    case BondFailure::tension: return "tension";
    case BondFailure::shear: return "shear";
    case BondFailure::grain_breakage: return "grain breakage";
  }
  return "?";
}

BondBreakageMode bond_breakage_mode_from_string(const std::string& name) {
  if (name == "delete") return BondBreakageMode::delete_bonds;
  if (name == "durable") return BondBreakageMode::durable;
  if (name == "protect") return BondBreakageMode::protect;
  throw std::invalid_argument("bond breakage mode '" + name + "': expected delete, durable or protect");
}

std::string to_string(BondBreakageMode mode) {
  switch (mode) {
    case BondBreakageMode::delete_bonds: return "delete";
    case BondBreakageMode::durable: return "durable";
    case BondBreakageMode::protect: return "protect";
  }
  return "?";
}

double BondProperties::area() const { return kind == BondKind::parallel ? M_PI * radius * radius : 1.0; }
double BondProperties::bending() const {
  const double r2 = radius * radius;
  return kind == BondKind::parallel ? 0.25 * M_PI * r2 * r2 : 0.0;
}
double BondProperties::polar() const { return 2.0 * bending(); }

void BondRecipe::validate() const {
  const std::string unit_k = kind == BondKind::parallel ? " Pa/m" : " N/m";
  const std::string unit_s = kind == BondKind::parallel ? " Pa" : " N";
  if (!(normal_stiffness > 0.0) || !std::isfinite(normal_stiffness))
    throw std::invalid_argument("bond normal stiffness = " + num(normal_stiffness) + unit_k + ": expected > 0");
  if (!(shear_stiffness >= 0.0) || !std::isfinite(shear_stiffness))
    throw std::invalid_argument("bond shear stiffness = " + num(shear_stiffness) + unit_k + ": expected >= 0");
  if (!(normal_strength > 0.0))
    throw std::invalid_argument("bond normal strength = " + num(normal_strength) + unit_s + ": expected > 0");
  if (!(shear_strength > 0.0))
    throw std::invalid_argument("bond shear strength = " + num(shear_strength) + unit_s + ": expected > 0");
  if (kind == BondKind::parallel && !(diameter > 0.0) && !(radius_multiplier > 0.0))
    throw std::invalid_argument("parallel bond: diameter = " + num(diameter) + " m and radius multiplier = " +
                                num(radius_multiplier) + ": one of them must be > 0");
  distribution.validate();
}

BondProperties BondRecipe::make(double ra, double rb, Rng& rng) const {
  BondProperties b;
  b.kind = kind;
  if (kind == BondKind::parallel) b.radius = diameter > 0.0 ? 0.5 * diameter : radius_multiplier * std::min(ra, rb);
  b.normal_stiffness = normal_stiffness;
  b.shear_stiffness = shear_stiffness;
  b.normal_strength = distribution.sample(normal_strength, rng);
  b.shear_strength = distribution.sample(shear_strength, rng);
  return b;
}

void BondSet::add(const ParticleStore& p, GlobalId a, GlobalId b, const BondProperties& properties) {
  const std::size_t ia = p.index_of(a), ib = p.index_of(b);
  if (a == b || ia == ParticleStore::npos || ib == ParticleStore::npos)
    throw std::invalid_argument("BondSet::add: grains " + std::to_string(a) + " and " + std::to_string(b) +
                                " must be two existing, different particles");
  Bond bond;
  bond.a = a;
  bond.b = b;
  bond.properties = properties;
  bond.ia = static_cast<std::uint32_t>(ia);
  bond.ib = static_cast<std::uint32_t>(ib);
  bond.normal = (p.position[ib] - p.position[ia]).normalized();
  bonds_.push_back(bond);
  force_out_.push_back(Vec3::Zero());
  torque_a_.push_back(Vec3::Zero());
  torque_b_.push_back(Vec3::Zero());
  installed_strengths_.push_back(properties.normal_strength);
}

namespace {
struct Candidate {
  std::uint32_t i, j;
  double gap;
};
std::vector<Candidate> candidates_within(const ParticleStore& p, double gap) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  HierarchicalGrid grid;
  // The grid reports pairs closer than r_i + r_j + skin; a zero gap still needs a margin for
  // grains that touch exactly.
  const double margin = 1e-9 * p.min_radius();
  grid.find_pairs(p, std::max(gap, 0.0) + margin, pairs);
  std::vector<Candidate> out;
  out.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const double g = (p.position[j] - p.position[i]).norm() - p.radius[i] - p.radius[j];
    if (g <= gap + margin) out.push_back({i, j, g});
  }
  return out;
}
}  // namespace

BondInstallReport BondSet::install_within_gap(const ParticleStore& p, double gap, const BondRecipe& recipe, Rng& rng) {
  recipe.validate();
  if (!std::isfinite(gap)) throw std::invalid_argument("bond installation gap must be finite");
  std::unordered_set<std::uint64_t> existing;
  for (const auto& b : bonds_) existing.insert(pair_key(b.a, b.b));
  BondInstallReport rep;
  rep.gap = gap;
  for (const Candidate& c : candidates_within(p, gap)) {
    const GlobalId a = p.global_id[c.i], b = p.global_id[c.j];
    if (existing.count(pair_key(a, b))) continue;
    add(p, a, b, recipe.make(p.radius[c.i], p.radius[c.j], rng));
    ++rep.bonds;
  }
  const auto per = bonds_per_particle(p);
  std::size_t unbonded = 0;
  for (const auto k : per) unbonded += k == 0;
  rep.mean_per_particle = p.empty() ? 0.0 : 2.0 * static_cast<double>(bonds_.size()) / static_cast<double>(p.size());
  rep.unbonded_fraction = p.empty() ? 0.0 : static_cast<double>(unbonded) / static_cast<double>(p.size());
  return rep;
}

double BondSet::gap_for_mean_bonds(const ParticleStore& p, double target, double max_gap) {
  if (!(target > 0.0)) throw std::invalid_argument("target bonds per particle = " + num(target) + ": expected > 0");
  if (p.size() < 2) throw std::invalid_argument("bond installation needs at least two particles");
  const auto cand = candidates_within(p, max_gap);
  std::vector<double> gaps(cand.size());
  for (std::size_t k = 0; k < cand.size(); ++k) gaps[k] = cand[k].gap;
  std::sort(gaps.begin(), gaps.end());
  const auto wanted = static_cast<std::size_t>(std::llround(0.5 * target * static_cast<double>(p.size())));
  if (wanted == 0) return gaps.empty() ? 0.0 : gaps.front();
  if (wanted > gaps.size())
    throw std::invalid_argument("target bonds per particle = " + num(target) + " needs " + std::to_string(wanted) +
                                " bonds but only " + std::to_string(gaps.size()) + " pairs lie within a gap of " +
                                num(max_gap) + " m");
  return gaps[wanted - 1];
}

bool BondSet::grain_indices(const ParticleStore& p, const Bond& b, std::size_t& ia, std::size_t& ib) {
  ia = b.ia < p.size() && p.global_id[b.ia] == b.a ? b.ia : p.index_of(b.a);
  ib = b.ib < p.size() && p.global_id[b.ib] == b.b ? b.ib : p.index_of(b.b);
  return ia != ParticleStore::npos && ib != ParticleStore::npos;
}

std::vector<std::uint32_t> BondSet::bonds_per_particle(const ParticleStore& p) const {
  std::vector<std::uint32_t> n(p.size(), 0);
  for (const auto& b : bonds_) {
    std::size_t ia, ib;
    if (!grain_indices(p, b, ia, ib)) continue;
    ++n[ia];
    ++n[ib];
  }
  return n;
}

std::vector<std::size_t> BondSet::bonds_of(GlobalId id) const {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < bonds_.size(); ++k)
    if (bonds_[k].a == id || bonds_[k].b == id) out.push_back(k);
  return out;
}

void BondSet::resolve_indices(const ParticleStore& p, double time) {
  bool lost = false;
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    Bond& b = bonds_[k];
    std::size_t ia, ib;
    if (grain_indices(p, b, ia, ib)) {
      b.ia = static_cast<std::uint32_t>(ia);
      b.ib = static_cast<std::uint32_t>(ib);
      continue;
    }
    if (!lost) marks_.assign(bonds_.size(), BondFailure::intact);  // only when a bond is lost
    marks_[k] = BondFailure::grain_breakage;
    lost = true;
  }
  if (lost) fail_marked(p, time, marks_);
}

void BondSet::lengthen(std::size_t k, double delta) {
  Bond& b = bonds_.at(k);
  const double k_delta = b.properties.normal_stiffness * b.properties.area() * delta;
  b.normal_force = bilinear_normal_force(b.normal_force, -k_delta, compression_stiffness_factor);
}

void BondSet::fail(std::size_t k, BondFailure failure, const ParticleStore& p, double time) {
  if (k >= bonds_.size()) throw std::out_of_range("BondSet::fail: bond index out of range");
  marks_.assign(bonds_.size(), BondFailure::intact);
  marks_[k] = failure;
  fail_marked(p, time, marks_);
}

void BondSet::reattach(std::size_t k, GlobalId old_id, GlobalId new_id, const ParticleStore& p) {
  if (k >= bonds_.size()) throw std::out_of_range("BondSet::reattach: bond index out of range");
  Bond& b = bonds_[k];
  if (b.a != old_id && b.b != old_id)
    throw std::invalid_argument("BondSet::reattach: bond " + std::to_string(k) + " is not attached to grain " +
                                std::to_string(old_id));
  (b.a == old_id ? b.a : b.b) = new_id;
  Bond fresh;
  fresh.a = b.a;
  fresh.b = b.b;
  fresh.properties = b.properties;
  fresh.ia = static_cast<std::uint32_t>(p.index_of(fresh.a));
  fresh.ib = static_cast<std::uint32_t>(p.index_of(fresh.b));
  if (fresh.ia >= p.size() || fresh.ib >= p.size() || fresh.a == fresh.b)
    throw std::invalid_argument("BondSet::reattach: grain " + std::to_string(new_id) + " does not exist");
  fresh.normal = (p.position[fresh.ib] - p.position[fresh.ia]).normalized();
  b = fresh;
  force_out_[k].setZero();
  torque_a_[k].setZero();
  torque_b_[k].setZero();
}

void BondSet::fail_marked(const ParticleStore& p, double time, std::vector<BondFailure>& marks) {
  // Failed bonds move to the log in bond order; the others keep their relative order.
  std::size_t keep = 0;
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    if (marks[k] == BondFailure::intact) {
      if (keep != k) {
        bonds_[keep] = bonds_[k];
        force_out_[keep] = force_out_[k];
        torque_a_[keep] = torque_a_[k];
        torque_b_[keep] = torque_b_[k];
      }
      ++keep;
      continue;
    }
    BrokenBond out;
    out.bond = bonds_[k];
    out.failure = marks[k];
    out.time = time;
    const std::size_t ia = p.index_of(bonds_[k].a), ib = p.index_of(bonds_[k].b);  // one may be gone
    if (ia != ParticleStore::npos) out.xa = p.position[ia];
    if (ib != ParticleStore::npos) out.xb = p.position[ib];
    released_energy_ += stored_energy(bonds_[k]);
    broken_.push_back(out);
  }
  bonds_.resize(keep);
  force_out_.resize(keep);
  torque_a_.resize(keep);
  torque_b_.resize(keep);
}

bool BondSet::over_strength(const Bond& b) const {
  return b.sigma_max >= b.properties.normal_strength || b.tau_max >= b.properties.shear_strength;
}

std::size_t BondSet::compute(ParticleStore& p, double dt, double time) {
  if (bonds_.empty()) return 0;
  resolve_indices(p, time);
  const std::size_t nb = bonds_.size();
  marks_.assign(nb, BondFailure::intact);
  const bool real_time = real_time_checks;
  const double beta = compression_stiffness_factor;
  // Each bond's forces, on its own record (gathered below); 1 when it fails in this step.
  auto update_bond = [&](std::size_t k) -> std::size_t {
    Bond& b = bonds_[k];
    const BondProperties& pr = b.properties;
    const std::uint32_t ia = b.ia, ib = b.ib;
    const Vec3 d = p.position[ib] - p.position[ia];
    const double dist = d.norm();
    const Vec3 n = dist > 0.0 ? Vec3(d / dist) : b.normal;
    const Vec3& wa = p.angular_velocity[ia];
    const Vec3& wb = p.angular_velocity[ib];

    // Carry the state with the bond: rotate it from the old plane into the new one (the
    // rotation taking the old normal to the new), then by the pair's mean spin about the normal.
    const Vec3 axis = b.normal.cross(n);
    const double s = axis.norm(), c = b.normal.dot(n);
    if (s > 0.0) {
      const Vec3 u = axis / s;
      b.shear_force = rotate(b.shear_force, u, c, s);
      b.bending_moment = rotate(b.bending_moment, u, c, s);
    }
    const double spin = 0.5 * (wa + wb).dot(n) * dt;
    if (spin != 0.0) {
      // Spins per step are tiny: the series to third order is exact to round-off below 1e-3 rad.
      const double sp2 = spin * spin;
      const bool small = std::abs(spin) < 1e-3;
      const double cs = small ? 1.0 - 0.5 * sp2 : std::cos(spin);
      const double sn = small ? spin * (1.0 - sp2 / 6.0) : std::sin(spin);
      b.shear_force = rotate(b.shear_force, n, cs, sn);
      b.bending_moment = rotate(b.bending_moment, n, cs, sn);
    }
    // Remove round-off normal parts.
    b.shear_force -= b.shear_force.dot(n) * n;
    b.bending_moment -= b.bending_moment.dot(n) * n;
    b.normal = n;

    // Relative motion at the contact point (middle of the gap or overlap) over the step.
    const double gap = dist - p.radius[ia] - p.radius[ib];
    const Vec3 xc = p.position[ia] + (p.radius[ia] + 0.5 * gap) * n;
    const Vec3 v = (p.velocity[ib] + wb.cross(xc - p.position[ib])) - (p.velocity[ia] + wa.cross(xc - p.position[ia]));
    const double du_n = v.dot(n) * dt;
    const Vec3 du_s = (v - v.dot(n) * n) * dt;
    const Vec3 w = wb - wa;
    const double dth_n = w.dot(n) * dt;
    const Vec3 dth_s = (w - w.dot(n) * n) * dt;

    const double A = pr.area(), I = pr.bending(), J = pr.polar();
    b.normal_force = bilinear_normal_force(b.normal_force, pr.normal_stiffness * A * du_n, beta);
    b.shear_force -= pr.shear_stiffness * A * du_s;
    if (pr.kind == BondKind::parallel) {
      b.twist_moment -= pr.shear_stiffness * J * dth_n;
      b.bending_moment -= pr.normal_stiffness * I * dth_s;
      b.sigma_max = b.normal_force / A + b.bending_moment.norm() * pr.radius / I;
      b.tau_max = b.shear_force.norm() / A + std::abs(b.twist_moment) * pr.radius / J;
    } else {
      b.sigma_max = b.normal_force;
      b.tau_max = b.shear_force.norm();
    }
    if (real_time && over_strength(b)) {
      marks_[k] = b.sigma_max >= pr.normal_strength ? BondFailure::tension : BondFailure::shear;
      force_out_[k].setZero();
      torque_a_[k].setZero();
      torque_b_[k].setZero();
      return 1;
    }
    const Vec3 f = -b.normal_force * n + b.shear_force;  // on b
    const Vec3 moment = b.twist_moment * n + b.bending_moment;
    force_out_[k] = f;
    torque_b_[k] = moment + (xc - p.position[ib]).cross(f);
    torque_a_[k] = -moment + (xc - p.position[ia]).cross(-f);
    return 0;
  };
  const std::size_t failed = reduce_indices(nb, std::size_t{0}, update_bond, std::plus<std::size_t>());
  // Gather in bond order (thread-independent sums).
  for (std::size_t k = 0; k < nb; ++k) {
    if (marks_[k] != BondFailure::intact) continue;
    p.force[bonds_[k].ib] += force_out_[k];
    p.force[bonds_[k].ia] -= force_out_[k];
    p.torque[bonds_[k].ib] += torque_b_[k];
    p.torque[bonds_[k].ia] += torque_a_[k];
  }
  if (failed > 0) fail_marked(p, time, marks_);
  return failed;
}

std::size_t BondSet::check(const ParticleStore& p, double time) {
  marks_.assign(bonds_.size(), BondFailure::intact);
  std::size_t failed = 0;
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    const Bond& b = bonds_[k];
    if (!over_strength(b)) continue;
    marks_[k] = b.sigma_max >= b.properties.normal_strength ? BondFailure::tension : BondFailure::shear;
    ++failed;
  }
  if (failed > 0) fail_marked(p, time, marks_);
  return failed;
}

double BondSet::stored_energy(const Bond& b) const {
  const BondProperties& pr = b.properties;
  const double A = pr.area(), I = pr.bending(), J = pr.polar();
  const double k_n = b.normal_force < 0.0 ? compression_stiffness_factor * pr.normal_stiffness : pr.normal_stiffness;
  double e = 0.5 * b.normal_force * b.normal_force / (k_n * A);
  if (pr.shear_stiffness > 0.0) e += 0.5 * b.shear_force.squaredNorm() / (pr.shear_stiffness * A);
  if (pr.kind == BondKind::parallel) {
    if (pr.shear_stiffness > 0.0) e += 0.5 * b.twist_moment * b.twist_moment / (pr.shear_stiffness * J);
    e += 0.5 * b.bending_moment.squaredNorm() / (pr.normal_stiffness * I);
  }
  return e;
}

double BondSet::strain_energy() const {
  double e = 0.0;
  for (const auto& b : bonds_) e += stored_energy(b);
  return e;
}

double BondSet::translational_stiffness(const Bond& b) {
  const BondProperties& pr = b.properties;
  return std::max(pr.normal_stiffness, pr.shear_stiffness) * pr.area();
}

double BondSet::rotational_stiffness(const Bond& b, double grain_radius) {
  const BondProperties& pr = b.properties;
  return pr.shear_stiffness * pr.area() * grain_radius * grain_radius +
         std::max(pr.normal_stiffness * pr.bending(), pr.shear_stiffness * pr.polar());
}

Vec3 BondSet::contact_point(const ParticleStore& p, std::size_t k) const {
  const Bond& b = bonds_.at(k);
  std::size_t ia, ib;
  if (!grain_indices(p, b, ia, ib))
    throw std::out_of_range("BondSet::contact_point: a grain of bond " + std::to_string(k) + " no longer exists");
  const Vec3 d = p.position[ib] - p.position[ia];
  const double dist = d.norm();
  const Vec3 n = dist > 0.0 ? Vec3(d / dist) : b.normal;
  return p.position[ia] + (p.radius[ia] + 0.5 * (dist - p.radius[ia] - p.radius[ib])) * n;
}

Vec3 BondSet::force_on_b(std::size_t k) const { return force_out_.at(k); }


void BondSet::save(StateWriter& out) const {
  out.section("bonds");
  out.put(real_time_checks);
  out.put(breakage_mode);
  out.put(compression_stiffness_factor);
  out.put(bonds_);
  out.put(broken_);
  out.put(installed_strengths_);
  out.put(force_out_);
  out.put(torque_a_);
  out.put(torque_b_);
  out.put(released_energy_);
}

void BondSet::load(StateReader& in) {
  in.section("bonds");
  in.get(real_time_checks);
  in.get(breakage_mode);
  in.get(compression_stiffness_factor);
  in.get(bonds_);
  in.get(broken_);
  in.get(installed_strengths_);
  in.get(force_out_);
  in.get(torque_a_);
  in.get(torque_b_);
  in.get(released_energy_);
  marks_.clear();
}
}  // namespace demfe::dem
