#include "dem/system.h"

#include "dem/parallel_loops.h"
#include "dem/state_archive.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace demfe::dem {

namespace {
inline double sign(double x) { return (x > 0.0) - (x < 0.0); }
}  // namespace

System::System(std::vector<Material> materials, ContactLaw law, KernelSettings settings)
    : materials_(std::move(materials)), law_(law), settings_(settings) {
  if (materials_.empty()) throw std::invalid_argument("System: at least one material is needed");
}

std::size_t System::add_particle(const Vec3& x, double r, int material) {
  if (material < 0 || static_cast<std::size_t>(material) >= materials_.size())
    throw std::invalid_argument("System::add_particle: material " + std::to_string(material) +
                                " does not exist");
  const std::size_t i = particles_.add(x, r, materials_[material].density, material);
  particles_changed();
  return i;
}

void System::remove_particle(std::size_t index) {
  particles_.remove(index);
  particles_changed();
}

void System::set_friction(int material, double mu) {
  if (material < 0 || static_cast<std::size_t>(material) >= materials_.size() || !(mu >= 0.0))
    throw std::invalid_argument("System::set_friction: bad material or friction");
  materials_[static_cast<std::size_t>(material)].friction = mu;
}

void System::set_stiffness(int material, double normal, double shear) {
  if (material < 0 || static_cast<std::size_t>(material) >= materials_.size() || !(normal > 0.0) || !(shear > 0.0))
    throw std::invalid_argument("System::set_stiffness: bad material or stiffness");
  materials_[static_cast<std::size_t>(material)].normal_stiffness = normal;
  materials_[static_cast<std::size_t>(material)].shear_stiffness = shear;
  lists_valid_ = false;  // the contacts' coefficients are prepared at the rebuild
  lists_follow_particle_order_ = false;  // none is carried over
  dt_due_ = true;
}

void System::set_radius(std::size_t index, double r) {
  particles_.set_radius(index, r, materials_[particles_.material[index]].density);
  lists_valid_ = false;
  lists_follow_particle_order_ = false;  // radius-dependent coefficients: none is carried over
  dt_due_ = true;
}

void System::set_time_step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("System::set_time_step: time step must be positive, got " +
                                std::to_string(dt));
  dt_ = dt;
}

Vec3 System::shear_history(GlobalId a, GlobalId b) const {
  const std::uint64_t key = pair_key(a, b);
  for (std::size_t c = 0; c < pairs_.size(); ++c) {
    const auto [gid_i, gid_j] = pair_ids_[c];
    if (pair_key(gid_i, gid_j) == key) return gid_j == b ? pairs_[c].shear_force : Vec3(-pairs_[c].shear_force);
  }
  return Vec3::Zero();
}

void System::release_overlap(GlobalId a, GlobalId b, double overlap, std::uint32_t steps) {
  if (steps == 0 || !(overlap > 0.0)) return;
  releases_[pair_key(a, b)] = OverlapRelease{overlap, steps_ + steps, steps};
  lists_valid_ = false;  // the pair entry picks the release up at the rebuild
}

bool System::overlap_release_running() const {
  return std::any_of(releases_.begin(), releases_.end(), [this](const auto& kv) { return kv.second.end > steps_; });
}

std::vector<System::ActiveRelease> System::active_releases(GlobalId id) const {
  std::vector<ActiveRelease> out;
  for (const auto& [key, r] : releases_) {
    if (r.end <= steps_) continue;
    const auto lo = static_cast<GlobalId>(key >> 32), hi = static_cast<GlobalId>(key & 0xffffffffu);
    if (lo != id && hi != id) continue;
    const auto left = static_cast<std::uint32_t>(r.end - steps_);
    out.push_back({lo == id ? hi : lo, r.overlap * static_cast<double>(left) / r.steps, left});
  }
  return out;
}

// ---------------------------------------------------------------- neighbour lists

void System::update_neighbours() {
  const std::size_t n = particles_.size();
  if (lists_valid_ && !rebuild_due_ && reference_position_.size() == n && skin_margin_.size() == n) {
    // Rebuild when any particle has moved (or grown) by more than its margin a_i: the lists hold
    // every pair with a gap below a_i + a_j, so two particles approaching each other close at
    // most that gap, and no contact is missed. Moved |dx| plus growth g below a_i <=>
    // |dx|^2 < (a_i - g)^2 with a_i - g > 0.
    const bool stale = reduce_indices(
        n, false,
        [&](std::size_t i) {
          const double room = skin_margin_[i] - std::max(0.0, particles_.radius[i] - reference_radius_[i]);
          return !(room > 0.0) || (particles_.position[i] - reference_position_[i]).squaredNorm() >= room * room;
        },
        [](bool a, bool b) { return a || b; });
    if (!stale) return;
  }
  rebuild_lists();
}

void System::rebuild_lists() {
  ++rebuilds_;
  const std::size_t n = particles_.size();
  skin_ = settings_.skin_fraction * particles_.min_radius();

  const bool sort_now = settings_.spatial_sort_interval > 0 &&
                        (rebuilds_ - 1) % static_cast<std::size_t>(settings_.spatial_sort_interval) == 0;
  // Histories pass to the new lists. While the particle order is unchanged, old and new lists
  // are both sorted by local index and are merged (the common case: a rebuild because grains
  // moved). Otherwise they are kept by global-id key, as the force on the particle with the
  // larger id: a pair's local order (which of the two is j) changes when particles are removed
  // or sorted. Both give every surviving pair its history exactly.
  const bool merge = lists_follow_particle_order_ && !sort_now;
  std::vector<PairContact>& old_pair_list = previous_pairs_;
  std::vector<WallContact>& old_wall_list = previous_wall_contacts_;
  std::unordered_map<std::uint64_t, Vec3> old_pairs, old_walls;
  carried_pairs_.clear();
  carried_walls_.clear();
  if (merge) {
    old_pair_list.swap(pairs_);  // the two lists keep their capacity between rebuilds
    old_wall_list.swap(wall_contacts_);
    previous_pair_floor_.swap(pair_floor_);
    previous_wall_floor_.swap(wall_floor_);
  } else {
    old_pairs.reserve(pairs_.size());
    for (std::size_t c = 0; c < pairs_.size(); ++c) {
      const Vec3& h = pairs_[c].shear_force;
      const auto [gid_i, gid_j] = pair_ids_[c];
      if (h.squaredNorm() > 0.0) old_pairs.emplace(pair_key(gid_i, gid_j), gid_i < gid_j ? h : Vec3(-h));
    }
    for (const auto& c : wall_contacts_)
      if (c.shear_force.squaredNorm() > 0.0)
        old_walls.emplace((static_cast<std::uint64_t>(c.gid) << 16) | c.wall, c.shear_force);
  }

  if (sort_now) sort_particles_spatially();
  if (!merge) {  // the step's sums index the particles in their former order
    contact_step_translational_.clear();
    contact_step_rotational_.clear();
  }
  // Each particle's margin: half the skin, or, for a particle moving fast, the distance it
  // covers in moving_skin_steps steps at its speed, a_i = max(skin/2, |v_i| dt K), at most the
  // mean radius. The lists hold the pairs with a gap below a_i + a_j and are rebuilt when any
  // particle has moved its a_i, so they stay exact for any a_i; with one skin for all, a few
  // fragments thrown from a split grain at metres per second forced a rebuild every second
  // step of an avalanche (apps/scenes/oedometer_silica.prm at 26 MPa: 1.9 steps per rebuild,
  // 58 % of the wall time in the neighbour search).
  {
    const double half_skin = 0.5 * skin_;
    const double steps = settings_.moving_skin_steps;
    skin_margin_.assign(n, half_skin);
    if (steps > 0.0 && dt_ > 0.0 && n > 0) {
      double mean_radius = 0.0;
      for (std::size_t i = 0; i < n; ++i) mean_radius += particles_.radius[i];
      mean_radius /= static_cast<double>(n);
      const double reach = steps * dt_;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = reach * particles_.velocity[i].norm();
        if (a > half_skin) skin_margin_[i] = std::min(a, std::max(half_skin, mean_radius));
      }
    }
  }
  grid_.find_pairs(particles_, skin_margin_, candidate_scratch_);
  // Boundary balls (a bonded-ball membrane) interact with one another through their bonds only.
  const auto& flags = particles_.flags;
  const bool any_boundary = std::any_of(flags.begin(), flags.end(), [](std::uint32_t f) { return f & ParticleFlags::boundary; });
  if (any_boundary)
    candidate_scratch_.erase(std::remove_if(candidate_scratch_.begin(), candidate_scratch_.end(),
                                            [&](const auto& c) {
                                              return (flags[c.first] & flags[c.second] & ParticleFlags::boundary) != 0;
                                            }),
                             candidate_scratch_.end());
  pairs_.resize(candidate_scratch_.size());
  pair_ids_.resize(pairs_.size());
  pair_release_.clear();
  const PairStiffness unknown{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  pair_floor_.assign(pairs_.size(), unknown);
  if (merge) carried_pairs_.assign(pairs_.size(), 0);
  const bool old_pair_floors = merge && previous_pair_floor_.size() == old_pair_list.size();
  std::size_t old_c = 0;
  for (std::size_t c = 0; c < candidate_scratch_.size(); ++c) {
    PairContact& pc = pairs_[c];
    pc.i = candidate_scratch_[c].first;
    pc.j = candidate_scratch_[c].second;
    const GlobalId gid_i = particles_.global_id[pc.i], gid_j = particles_.global_id[pc.j];
    pair_ids_[c] = {gid_i, gid_j};
    if (merge) {
      auto before = [&](const PairContact& o) { return o.i < pc.i || (o.i == pc.i && o.j < pc.j); };
      while (old_c < old_pair_list.size() && before(old_pair_list[old_c])) ++old_c;
      const bool kept = old_c < old_pair_list.size() && old_pair_list[old_c].i == pc.i && old_pair_list[old_c].j == pc.j;
      pc.shear_force = kept ? old_pair_list[old_c].shear_force : Vec3::Zero();
      if (kept) {  // same particles, radii and materials: same coefficients and floor
        pc.coefficients = old_pair_list[old_c].coefficients;
        carried_pairs_[c] = 1;
        if (old_pair_floors) pair_floor_[c] = previous_pair_floor_[old_c];
      }
    } else {
      const auto it = old_pairs.find(pair_key(gid_i, gid_j));
      pc.shear_force = it == old_pairs.end() ? Vec3::Zero() : it->second;
      if (gid_i > gid_j) pc.shear_force = -pc.shear_force;  // on j, the smaller id
    }
    if (!releases_.empty()) {
      const auto rel = releases_.find(pair_key(gid_i, gid_j));
      if (rel != releases_.end() && rel->second.end > steps_) {
        pair_release_.resize(pairs_.size());
        pair_release_[c] = rel->second;
      }
    }
  }
  for (auto it = releases_.begin(); it != releases_.end();)
    it = it->second.end <= steps_ ? releases_.erase(it) : std::next(it);
  pair_force_.assign(pairs_.size(), Vec3::Zero());

  // Wall candidates: every particle within radius + skin of a wall surface. Walls move, so the
  // margin also covers a wall travelling up to skin/2 before the next rebuild is forced.
  wall_contacts_.clear();
  wall_floor_.clear();
  const auto& planes = walls_.planes;
  const auto& cyls = walls_.cylinders;
  std::size_t old_w = 0;  // merge: the old list is sorted by particle, then wall, as the new one
  for (std::size_t i = 0; i < n; ++i) {
    if (flags[i] & ParticleFlags::boundary) continue;  // boundary balls touch no wall
    const Vec3& x = particles_.position[i];
    // The particle may move a_i, a wall skin/2 (move_walls), before the next rebuild.
    const double reach = particles_.radius[i] + (skin_margin_[i] + 0.5 * skin_);
    auto add = [&](std::uint32_t w) {
      WallContact wc;
      wc.particle = static_cast<std::uint32_t>(i);
      wc.wall = w;
      wc.gid = particles_.global_id[i];
      PairStiffness floor = unknown;
      char carried = 0;
      if (merge) {
        auto before = [&](const WallContact& o) { return o.particle < wc.particle || (o.particle == wc.particle && o.wall < w); };
        while (old_w < old_wall_list.size() && before(old_wall_list[old_w])) ++old_w;
        if (old_w < old_wall_list.size() && old_wall_list[old_w].particle == wc.particle && old_wall_list[old_w].wall == w) {
          wc.shear_force = old_wall_list[old_w].shear_force;
          wc.coefficients = old_wall_list[old_w].coefficients;
          carried = 1;
          if (previous_wall_floor_.size() == old_wall_list.size()) floor = previous_wall_floor_[old_w];
        }
        carried_walls_.push_back(carried);
      } else {
        const auto it = old_walls.find((static_cast<std::uint64_t>(wc.gid) << 16) | w);
        if (it != old_walls.end()) wc.shear_force = it->second;
      }
      wall_contacts_.push_back(wc);
      wall_floor_.push_back(floor);
    };
    for (std::size_t w = 0; w < planes.size(); ++w)
      if (planes[w].distance(x) < reach) add(static_cast<std::uint32_t>(w));
    for (std::size_t w = 0; w < cyls.size(); ++w) {
      const auto& cy = cyls[w];
      if (x.z() < cy.z_min - reach || x.z() > cy.z_max + reach) continue;
      const double rho = std::hypot(x.x() - cy.center.x(), x.y() - cy.center.y());
      if (cy.radius - rho < reach) add(static_cast<std::uint32_t>(planes.size() + w));
    }
  }
  std::visit([this](const auto& law) { prepare_coefficients(law, carried_pairs_, carried_walls_); }, law_);
  floors_pending_ = true;
  lists_follow_particle_order_ = true;
  wall_reference_planes_ = planes;
  wall_reference_cylinders_ = cyls;
  reference_position_ = particles_.position;
  reference_radius_ = particles_.radius;
  lists_valid_ = true;
  rebuild_due_ = false;
}

namespace {
// Spreads the low 21 bits of v so that there are two zero bits between each (Morton code).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffu;
  v = (v | v << 32) & 0x1f00000000ffffu;
  v = (v | v << 16) & 0x1f0000ff0000ffu;
  v = (v | v << 8) & 0x100f00f00f00f00fu;
  v = (v | v << 4) & 0x10c30c30c30c30c3u;
  v = (v | v << 2) & 0x1249249249249249u;
  return v;
}
}  // namespace

void System::sort_particles_spatially() {
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  if (n < 2) return;
  Vec3 lo = p.position[0], hi = p.position[0];
  for (const Vec3& x : p.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  // Cells of the smallest diameter, coarser only where 2^21 cells per axis would not span the
  // packing; the Z-order of cells is itself hierarchical, so larger particles sort well too.
  const double extent = (hi - lo).maxCoeff();
  const double cell = std::max(2.0 * p.min_radius(), extent / static_cast<double>((1u << 21) - 1));
  std::vector<std::pair<std::uint64_t, std::size_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c = (p.position[i] - lo) / cell;
    keys[i] = {spread_bits(static_cast<std::uint64_t>(c.x())) |
                   spread_bits(static_cast<std::uint64_t>(c.y())) << 1 |
                   spread_bits(static_cast<std::uint64_t>(c.z())) << 2,
               i};
  }
  std::sort(keys.begin(), keys.end());  // ties by index: deterministic
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = keys[k].second;
  particles_.reorder(order);
}

// ---------------------------------------------------------------- forces

template <class Law>
void System::prepare_coefficients(const Law&, const std::vector<char>& carried_pairs,
                                  const std::vector<char>& carried_walls) {
  const ParticleStore& p = particles_;
  for (std::size_t c = 0; c < pairs_.size(); ++c) {
    if (!carried_pairs.empty() && carried_pairs[c]) continue;
    PairContact& pc = pairs_[c];
    const auto mc = Law::pair(materials_[p.material[pc.i]], materials_[p.material[pc.j]]);
    pc.coefficients = Law::prepare(mc, pfc_effective_radius(p.radius[pc.i], p.radius[pc.j]));
  }
  const std::size_t nplanes = walls_.planes.size();
  for (std::size_t c = 0; c < wall_contacts_.size(); ++c) {
    if (!carried_walls.empty() && carried_walls[c]) continue;
    WallContact& wc = wall_contacts_[c];
    const int wm = wc.wall < nplanes ? walls_.planes[wc.wall].material
                                     : walls_.cylinders[wc.wall - nplanes].material;
    const auto mc = Law::wall_pair(materials_[p.material[wc.particle]], materials_[static_cast<std::size_t>(wm)]);
    wc.coefficients = Law::prepare(mc, p.radius[wc.particle]);
  }
}

void System::compute_forces() {
  if (!lists_valid_ || rebuild_due_) rebuild_lists();
  std::visit([this](const auto& law) { compute_forces_impl(law); }, law_);
  if (dt_after_forces_) {
    // Particles changed since the last step (fragments, removals): the step is re-evaluated
    // from the stiffnesses of the contacts just computed, before integration uses it.
    dt_after_forces_ = false;
    update_time_step();
  }
}

// One sphere–sphere contact of the pair list: geometry, then the law (resolve_contact). Returns
// false, with the history cleared, when the pair does not touch. Inlined into both force loops.
template <class Law, bool with_energy>
[[gnu::always_inline]] inline bool System::evaluate_pair(std::size_t c, double dt, double beta,
                                                         PairOutput& out) {
  PairContact& pc = pairs_[c];
  const ParticleStore& p = particles_;
  const std::uint32_t i = pc.i, j = pc.j;
  const Vec3 d = p.position[j] - p.position[i];
  const double ri = p.radius[i], rj = p.radius[j];
  const double dist2 = d.squaredNorm();
  const double touch = ri + rj;
  if (dist2 >= touch * touch || dist2 == 0.0) {
    pc.shear_force.setZero();  // contact open: its history ends
    return false;
  }
  const double dist = std::sqrt(dist2);
  ContactKinematics k;
  k.normal = d / dist;
  k.overlap = touch - dist;
  // Contact point in the middle of the overlap lens.
  const Vec3 xc = p.position[i] + (ri - 0.5 * k.overlap) * k.normal;
  out.overlap = k.overlap;
  k.overlap -= pair_released_part(c);
  out.pressing_overlap = k.overlap;
  if (k.overlap <= 0.0) {  // an overlap being released, not yet pressing
    pc.shear_force.setZero();
    return false;
  }
  const Vec3 arm_i = xc - p.position[i], arm_j = xc - p.position[j];
  k.relative_velocity = (p.velocity[j] + p.angular_velocity[j].cross(arm_j)) -
                        (p.velocity[i] + p.angular_velocity[i].cross(arm_i));
  if (beta > 0.0) {  // the effective mass only enters the dashpots
    const double mi = 1.0 / p.inv_inertial_mass[i], mj = 1.0 / p.inv_inertial_mass[j];
    k.mass_eff = mi * mj / (mi + mj);
  } else {
    k.mass_eff = 0.0;
  }
  k.friction = std::min(materials_[p.material[i]].friction, materials_[p.material[j]].friction);
  const ContactResult r = resolve_contact<Law, with_energy>(pc.coefficients, k, dt, beta, pc.shear_force);
  out.force_on_j = r.force_on_b;
  out.torque_i = arm_i.cross(-r.force_on_b);
  out.torque_j = arm_j.cross(r.force_on_b);
  out.stiffness = {r.tangent_stiffness, r.shear_stiffness};
  out.energy = {r.strain_energy, r.slip_dissipation, r.viscous_dissipation};
  return true;
}

// What pair c gives the critical step's sums (particle_critical_steps), {max(k_t, k_s), k_s}, from
// its geometric overlap and the part of that which presses (less while an overlap is released).
// Hertz takes the stiffness at the full geometric overlap, the most a released contact reaches
// before the next evaluation, raised to the pair's floor; a linear spring counts while it presses.
// `pressing_stiffness` is the law's stiffness at the pressing overlap if the caller has it (the
// force loop), zero otherwise.
template <class Law>
System::PairStiffness System::step_share(std::size_t c, double overlap, double pressing,
                                         PairStiffness pressing_stiffness) const {
  constexpr bool hertz = std::is_same_v<Law, HertzMindlin>;
  const double at = hertz ? overlap : pressing;
  if (!(at > 0.0)) return {};
  PairStiffness k = pressing_stiffness;
  if (!(k.tangent > 0.0) || at != pressing) {
    const NormalResponse r = Law::respond(pairs_[c].coefficients, at);
    k = {r.tangent_stiffness, r.shear_stiffness};
  }
  if constexpr (hertz) {
    k.tangent = std::max(k.tangent, pair_floor_[c].tangent);
    k.shear = std::max(k.shear, pair_floor_[c].shear);
  }
  return {std::max(k.tangent, k.shear), k.shear};
}

// The step's sums are gathered in the force loop only when the step is evaluated before the next
// one: after this loop (particles changed), or at the start of the next step (due, or its
// interval reached). Otherwise particle_critical_steps() computes them from the geometry.
bool System::step_sums_due() const {
  return settings_.fixed_time_step == 0.0 &&
         (dt_after_forces_ || dt_due_ ||
          steps_since_dt_ + 1 >= static_cast<std::uint64_t>(settings_.time_step_update_interval));
}

// Sphere–sphere contacts: particle forces and torques, per-contact outputs; returns the summed
// energies of the contacts (zero without energy accounting). With step_sums, also the critical
// step's per-particle sums (contact_step_translational_, contact_step_rotational_); without,
// those are left empty.
//
// The pair list is sorted by its first particle i (< j). It is cut into one chunk per thread at
// particle boundaries, with about equal numbers of pairs: chunk t holds the pairs whose i lies in
// the particle range [first_t, first_t+1). Each contact adds its forces to its particles at once;
// only a j beyond the chunk's range belongs to another chunk, and its share is kept and added
// after all chunks, in chunk and pair order. Every sum thus has a fixed order for a given number
// of threads (bit-identical runs), and on one thread it is simply the pair order. With spatially
// sorted particles the chunks are compact regions and few contacts cross.
template <class Law, bool energy, bool step_sums>
System::PairEnergy System::compute_pair_forces() {
  ParticleStore& p = particles_;
  const double dt = dt_;
  const double beta = settings_.viscous_damping;
  const std::size_t npairs = pairs_.size();
  const std::size_t n = p.size();
  std::size_t chunks = 1;
#ifdef _OPENMP
  if (share_among_threads(npairs)) chunks = static_cast<std::size_t>(omp_get_max_threads());
#endif
  chunk_particle_.assign(chunks + 1, n);
  chunk_pair_.assign(chunks + 1, npairs);
  chunk_particle_[0] = 0;
  chunk_pair_[0] = 0;
  for (std::size_t t = 1; t < chunks; ++t) {
    const std::size_t c = npairs * t / chunks;
    const std::size_t first = std::max<std::size_t>(chunk_particle_[t - 1], c < npairs ? pairs_[c].i : n);
    chunk_particle_[t] = first;
    chunk_pair_[t] = static_cast<std::size_t>(
        std::lower_bound(pairs_.begin(), pairs_.end(), first,
                         [](const PairContact& pc, std::size_t i) { return pc.i < i; }) -
        pairs_.begin());
  }
  if (crossing_.size() < chunks) crossing_.resize(chunks);
  std::vector<PairEnergy> chunk_energy(chunks);
  std::vector<std::size_t> chunk_active(chunks, 0);
  if (std::is_same_v<Law, HertzMindlin> && step_sums && floors_pending_) compute_hertz_stiffness_floors();
  std::vector<double>& step_tran = contact_step_translational_;
  std::vector<double>& step_rot = contact_step_rotational_;
  step_tran.resize(step_sums ? n : 0);
  step_rot.resize(step_sums ? n : 0);

  auto run_chunk = [&](std::size_t t) {
    const std::size_t first = chunk_particle_[t], last = chunk_particle_[t + 1];
    const auto from = static_cast<std::ptrdiff_t>(first), to = static_cast<std::ptrdiff_t>(last);
    std::fill(p.force.begin() + from, p.force.begin() + to, Vec3::Zero());
    std::fill(p.torque.begin() + from, p.torque.begin() + to, Vec3::Zero());
    if constexpr (step_sums) {
      std::fill(step_tran.begin() + from, step_tran.begin() + to, 0.0);
      std::fill(step_rot.begin() + from, step_rot.begin() + to, 0.0);
    }
    std::vector<CrossingShare>& crossing = crossing_[t];
    crossing.clear();
    PairEnergy e;
    std::size_t active = 0;
    for (std::size_t c = chunk_pair_[t]; c < chunk_pair_[t + 1]; ++c) {
      PairContact& pc = pairs_[c];
      PairOutput o;
      const bool touching = evaluate_pair<Law, energy>(c, dt, beta, o);
      // The step's shares (zero for a pair that does not overlap): k_tran for both particles,
      // k_s r^2 for each with its own radius.
      PairStiffness k;
      if constexpr (step_sums) {
        k = step_share<Law>(c, o.overlap, o.pressing_overlap, o.stiffness);
        step_tran[pc.i] += k.tangent;
        step_rot[pc.i] += k.shear * p.radius[pc.i] * p.radius[pc.i];
      }
      if (!touching) {
        pair_force_[c].setZero();
        if (step_sums && k.tangent > 0.0) {  // an overlap being released, not yet pressing
          if (pc.j < last) {
            step_tran[pc.j] += k.tangent;
            step_rot[pc.j] += k.shear * p.radius[pc.j] * p.radius[pc.j];
          } else {
            crossing.push_back({pc.j, Vec3::Zero(), Vec3::Zero(), k.tangent, k.shear * p.radius[pc.j] * p.radius[pc.j]});
          }
        }
        continue;
      }
      ++active;
      p.force[pc.i] -= o.force_on_j;
      p.torque[pc.i] += o.torque_i;
      const double k_rot_j = k.shear * p.radius[pc.j] * p.radius[pc.j];
      if (pc.j < last) {
        p.force[pc.j] += o.force_on_j;
        p.torque[pc.j] += o.torque_j;
        if constexpr (step_sums) {
          step_tran[pc.j] += k.tangent;
          step_rot[pc.j] += k_rot_j;
        }
      } else {
        crossing.push_back({pc.j, o.force_on_j, o.torque_j, k.tangent, k_rot_j});
      }
      pair_force_[c] = o.force_on_j;
      if constexpr (energy) {
        e.strain += o.energy.strain;
        e.slip += o.energy.slip;
        e.viscous += o.energy.viscous;
      }
    }
    chunk_energy[t] = e;
    chunk_active[t] = active;
  };
  if (chunks == 1) {
    run_chunk(0);
  } else {
#pragma omp parallel for schedule(static, 1)
    for (std::size_t t = 0; t < chunks; ++t) run_chunk(t);
  }
  PairEnergy total;
  std::size_t active = 0;
  for (std::size_t t = 0; t < chunks; ++t) {
    for (const CrossingShare& x : crossing_[t]) {
      p.force[x.particle] += x.force;
      p.torque[x.particle] += x.torque;
      if constexpr (step_sums) {
        step_tran[x.particle] += x.step_translational;
        step_rot[x.particle] += x.step_rotational;
      }
    }
    total.strain += chunk_energy[t].strain;
    total.slip += chunk_energy[t].slip;
    total.viscous += chunk_energy[t].viscous;
    active += chunk_active[t];
  }
  active_contacts_ = active;
  return total;
}

template <class Law>
void System::compute_forces_impl(const Law&) {
  ParticleStore& p = particles_;
  const double dt = dt_;
  const double beta = settings_.viscous_damping;
  const bool energy = settings_.track_energy;
  const bool sums = step_sums_due();
  const PairEnergy pair_energy = energy ? (sums ? compute_pair_forces<Law, true, true>() : compute_pair_forces<Law, true, false>())
                                        : (sums ? compute_pair_forces<Law, false, true>() : compute_pair_forces<Law, false, false>());
  double strain = pair_energy.strain, slip = pair_energy.slip, viscous = pair_energy.viscous;

  // Sphere–wall contacts: wall = body A (infinite mass), particle = body B.
  const std::size_t nplanes = walls_.planes.size();
  const std::size_t nwc = wall_contacts_.size();
  // Each wall contact's force, on its own record (summed into particles and walls below); 1 when
  // the contact is active.
  auto resolve_wall_contact = [&](std::size_t c) -> std::size_t {
    WallContact& wc = wall_contacts_[c];
    const std::uint32_t i = wc.particle;
    const Vec3& x = p.position[i];
    const double r = p.radius[i];
    Vec3 normal, xc, vwall;
    double overlap;
    if (wc.wall < nplanes) {
      const PlaneWall& w = walls_.planes[wc.wall];
      const double dist = w.distance(x);
      overlap = r - dist;
      normal = w.normal;
      xc = x - dist * w.normal;
      vwall = w.velocity;
    } else {
      const CylinderWall& w = walls_.cylinders[wc.wall - nplanes];
      Vec3 radial(x.x() - w.center.x(), x.y() - w.center.y(), 0.0);
      const double rho = radial.norm();
      if (rho == 0.0 || x.z() < w.z_min || x.z() > w.z_max) {
        overlap = -1.0;
      } else {
        radial /= rho;
        overlap = r - (w.radius - rho);
      }
      normal = -radial;
      xc = Vec3(w.center.x(), w.center.y(), x.z()) + w.radius * radial;
      vwall = w.radial_velocity * radial;
    }
    if (!(overlap > 0.0)) {
      wc.shear_force.setZero();
      wc.force_on_particle.setZero();
      wc.torque.setZero();
      wc.arm.setZero();
      wc.tangent_stiffness = wc.shear_stiffness = wc.strain = wc.slip = wc.viscous = 0.0;
      return 0;
    }
    ContactKinematics k;
    k.normal = normal;
    k.overlap = overlap;
    const Vec3 arm = xc - x;
    k.relative_velocity = p.velocity[i] + p.angular_velocity[i].cross(arm) - vwall;
    k.mass_eff = 1.0 / p.inv_inertial_mass[i];
    const int wall_material = wc.wall < nplanes ? walls_.planes[wc.wall].material
                                                : walls_.cylinders[wc.wall - nplanes].material;
    k.friction = std::min(materials_[p.material[i]].friction,
                          materials_[static_cast<std::size_t>(wall_material)].friction);
    const ContactResult res = energy ? resolve_contact<Law, true>(wc.coefficients, k, dt, beta, wc.shear_force)
                                     : resolve_contact<Law, false>(wc.coefficients, k, dt, beta, wc.shear_force);
    wc.force_on_particle = res.force_on_b;
    wc.arm = arm;
    wc.torque = arm.cross(res.force_on_b);
    wc.tangent_stiffness = res.tangent_stiffness;
    wc.shear_stiffness = res.shear_stiffness;
    wc.strain = res.strain_energy;
    wc.slip = res.slip_dissipation;
    wc.viscous = res.viscous_dissipation;
    return 1;
  };
  active_wall_contacts_ = reduce_indices(nwc, std::size_t{0}, resolve_wall_contact, std::plus<std::size_t>());

  // Serial pass (few contacts): particle loads, wall loads.
  for (auto& w : walls_.planes) {
    w.force.setZero();
    w.torque.setZero();
    w.stiffness = 0.0;
    w.contacts = 0;
  }
  for (auto& w : walls_.cylinders) {
    w.force.setZero();
    w.radial_force = 0.0;
    w.stiffness = 0.0;
    w.contacts = 0;
  }
  for (const auto& wc : wall_contacts_) {
    if (wc.force_on_particle.squaredNorm() == 0.0) continue;
    p.force[wc.particle] += wc.force_on_particle;
    p.torque[wc.particle] += wc.torque;
    if (wc.wall < nplanes) {
      auto& w = walls_.planes[wc.wall];
      w.force -= wc.force_on_particle;
      // Torque about the wall's reference point; the contact point is the particle centre
      // projected on the plane.
      const Vec3& x = p.position[wc.particle];
      const Vec3 xc = x - w.distance(x) * w.normal;
      w.torque += (xc - w.point).cross(-wc.force_on_particle);
      w.stiffness += wc.tangent_stiffness;
      ++w.contacts;
    } else {
      auto& w = walls_.cylinders[wc.wall - nplanes];
      w.force -= wc.force_on_particle;
      w.stiffness += wc.tangent_stiffness;
      const Vec3& x = p.position[wc.particle];
      const Vec3 radial = Vec3(x.x() - w.center.x(), x.y() - w.center.y(), 0.0).normalized();
      w.radial_force += -wc.force_on_particle.dot(radial);
      ++w.contacts;
    }
  }

  // Second half of the trapezoidal wall work of the last move (see move_walls).
  double work = 0.0;
  for (std::size_t k = 0; k < pending_plane_moves_.size() && k < walls_.planes.size(); ++k)
    work -= 0.5 * walls_.planes[k].force.dot(pending_plane_moves_[k]);
  for (std::size_t k = 0; k < pending_cylinder_moves_.size() && k < walls_.cylinders.size(); ++k)
    work -= 0.5 * walls_.cylinders[k].radial_force * pending_cylinder_moves_[k];
  energy_.wall_work += work;
  pending_plane_moves_.clear();
  pending_cylinder_moves_.clear();

  if (energy) {
    for (const auto& wc : wall_contacts_) {
      strain += wc.strain;
      slip += wc.slip;
      viscous += wc.viscous;
    }
    energy_.strain = strain;
    energy_.slip_dissipated += slip;
    energy_.viscous_dissipated += viscous;
  }
}

// ---------------------------------------------------------------- integration

void System::integrate() {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double dt = dt_;
  const double alpha = settings_.local_damping;
  const Vec3 g = settings_.gravity;
  const bool rot_track = p.has_cumulative_rotation();
  const bool energy = settings_.track_energy;

  // Leapfrog: v(t+dt/2) = v(t-dt/2) + dt (F + F_d)/m, x(t+dt) = x(t) + dt v(t+dt/2).
  // Local damping (Cundall): F_d,k = -alpha |F_k| sign(v_k), per component, with v at t-dt/2.
  // Returns the particle's work of the damping forces and of gravity over the step (energy
  // accounting only).
  auto advance_particle = [&](std::size_t i) -> Eigen::Vector2d {
    double damp = 0.0, body = 0.0;
    if (p.flags[i] & (ParticleFlags::fixed | ParticleFlags::driven)) {
      if (p.flags[i] & ParticleFlags::fixed) p.velocity[i].setZero();
      p.angular_velocity[i].setZero();
      p.position[i] += dt * p.velocity[i];
      return {damp, body};
    }
    Vec3 f = p.force[i] + p.mass[i] * g;
    Vec3 t = p.torque[i];
    Vec3& v = p.velocity[i];
    Vec3& w = p.angular_velocity[i];
    if (alpha > 0.0) {
      Vec3 fd, td;
      for (int k = 0; k < 3; ++k) {
        fd[k] = -alpha * std::abs(f[k]) * sign(v[k]);
        td[k] = -alpha * std::abs(t[k]) * sign(w[k]);
      }
      const Vec3 v_old = v, w_old = w;
      v += (dt * p.inv_inertial_mass[i]) * (f + fd);
      w += (dt * p.inv_inertial_inertia[i]) * (t + td);
      // Work of the damping forces over the step, with the mid-step velocity (v_old+v_new)/2:
      // exact for the kinetic-energy change of the leapfrog update.
      if (energy) damp -= 0.5 * dt * (fd.dot(v_old + v) + td.dot(w_old + w));
    } else {
      v += (dt * p.inv_inertial_mass[i]) * f;
      w += (dt * p.inv_inertial_inertia[i]) * t;
    }
    p.position[i] += dt * v;
    if (energy) body += p.mass[i] * g.dot(v) * dt;
    if (rot_track) p.cumulative_rotation[i] += dt * w;
    return {damp, body};
  };
  const Eigen::Vector2d work =
      reduce_indices(n, Eigen::Vector2d(0.0, 0.0), advance_particle,
                     [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) -> Eigen::Vector2d { return a + b; });
  time_ += dt;
  ++steps_;
  ++steps_since_dt_;
  if (energy) {
    energy_.damping_dissipated += work[0];
    energy_.body_work += work[1];
    energy_.kinetic = kinetic_energy();
  }
}

void System::move_walls() {
  const double dt = dt_;
  // A wall's displacement over this step is paired with its force at both ends of the step
  // (trapezoidal rule, second order like the leapfrog): the half with the current force is
  // booked now, the half with the force after the move at the next compute_forces().
  pending_plane_moves_.resize(walls_.planes.size());
  pending_cylinder_moves_.resize(walls_.cylinders.size());
  double work = 0.0;
  for (std::size_t k = 0; k < walls_.planes.size(); ++k) {
    auto& w = walls_.planes[k];
    const Vec3 d = dt * w.velocity;
    work -= 0.5 * w.force.dot(d);
    pending_plane_moves_[k] = d;
    w.point += d;
  }
  for (std::size_t k = 0; k < walls_.cylinders.size(); ++k) {
    auto& w = walls_.cylinders[k];
    const double d = dt * w.radial_velocity;
    work -= 0.5 * w.radial_force * d;
    pending_cylinder_moves_[k] = d;
    w.radius += d;
  }
  energy_.wall_work += work;
  // A moving wall can approach particles that were beyond its candidate margin: check the
  // distance travelled since the last rebuild and force one when it exceeds half the skin.
  // The lists still index the same particles and hold the contacts of the last force
  // computation, so the step evaluated before the rebuild uses them (rebuild_due_, not
  // lists_valid_: with the lists taken as stale the step would assume one reference contact per
  // particle, and with density scaling give every grain the inertia of that contact for a step).
  for (std::size_t k = 0; k < walls_.planes.size() && k < wall_reference_planes_.size(); ++k)
    if ((walls_.planes[k].point - wall_reference_planes_[k].point).dot(walls_.planes[k].normal) <
        -0.5 * skin_)
      rebuild_due_ = true;
  for (std::size_t k = 0; k < walls_.cylinders.size() && k < wall_reference_cylinders_.size(); ++k)
    if (wall_reference_cylinders_[k].radius - walls_.cylinders[k].radius > 0.5 * skin_)
      rebuild_due_ = true;
}

void System::update_time_step_if_due() {
  if (!lists_valid_ && dt_due_ && settings_.fixed_time_step == 0.0) {
    // The contact lists are stale (particles were added or removed): evaluate after the next
    // force computation, when the new contacts' stiffnesses are known.
    dt_after_forces_ = true;
    return;
  }
  if (dt_due_ || steps_since_dt_ >= static_cast<std::uint64_t>(settings_.time_step_update_interval))
    update_time_step();
}

std::size_t System::compute_boundary_bond_forces() {
  if (boundary_bonds_.empty() && boundary_bonds_.failed_count() == 0) return 0;
  const std::size_t failed = boundary_bonds_.compute(particles_, dt_, time_);
  if (settings_.track_energy) energy_.strain += boundary_bonds_.strain_energy();
  return failed;
}

std::size_t System::compute_bond_forces() {
  if (bonds_.empty() && bonds_.failed_count() == 0) return 0;
  const std::size_t failed = bonds_.compute(particles_, dt_, time_);
  if (settings_.track_energy) {
    energy_.strain += bonds_.strain_energy();
    energy_.bond_released = bonds_.released_energy();
  }
  return failed;
}

void System::step() {
  update_time_step_if_due();
  update_neighbours();
  compute_forces();
  compute_bond_forces();
  integrate();
  move_walls();
}

// ---------------------------------------------------------------- time step

namespace {
// Hertz stiffness grows like sqrt(U): a contact that has only just closed (or a particle in free
// flight about to hit something) would allow a step far too long for the overlap it reaches a
// few steps later. Its tangent stiffness is therefore taken at least at the reference overlap
// U_ref = reference_overlap * R~ (k_n = 1.5 c sqrt(U), c of the PFC law), with the material of
// the particle on both sides.
NormalResponse hertz_floor(const Material& m, double r_eff, double reference_overlap) {
  const auto c = HertzMindlin::prepare(HertzMindlin::pair(m, m), r_eff);
  return HertzMindlin::respond(c, reference_overlap * r_eff);
}
}  // namespace

void System::compute_hertz_stiffness_floors() const {
  const ParticleStore& p = particles_;
  const double u_ref = settings_.reference_overlap;
  auto floor = [&](std::size_t i, double r_eff) {
    const NormalResponse f = hertz_floor(materials_[p.material[i]], r_eff, u_ref);
    return PairStiffness{f.tangent_stiffness, f.shear_stiffness};
  };
  const PairStiffness unknown{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  pair_floor_.resize(pairs_.size(), unknown);
  for (std::size_t c = 0; c < pairs_.size(); ++c)
    if (std::isnan(pair_floor_[c].tangent))
      pair_floor_[c] = floor(pairs_[c].i, pfc_effective_radius(p.radius[pairs_[c].i], p.radius[pairs_[c].j]));
  wall_floor_.resize(wall_contacts_.size(), unknown);
  for (std::size_t c = 0; c < wall_contacts_.size(); ++c)
    if (std::isnan(wall_floor_[c].tangent))
      wall_floor_[c] = floor(wall_contacts_[c].particle, p.radius[wall_contacts_[c].particle]);
  floors_pending_ = false;
}

// The step's sums from the pairs' current geometry, when the last force loop did not gather
// them (step_sums_due): the same shares, in pair order.
template <class Law>
void System::sum_step_shares(const Law&, std::vector<double>& k_tran, std::vector<double>& k_rot) const {
  const ParticleStore& p = particles_;
  for (std::size_t c = 0; c < pairs_.size(); ++c) {
    const PairContact& pc = pairs_[c];
    const double touch = p.radius[pc.i] + p.radius[pc.j];
    const double dist2 = (p.position[pc.j] - p.position[pc.i]).squaredNorm();
    if (dist2 >= touch * touch || dist2 == 0.0) continue;
    const double overlap = touch - std::sqrt(dist2);
    const PairStiffness k = step_share<Law>(c, overlap, overlap - pair_released_part(c), {});
    k_tran[pc.i] += k.tangent;
    k_tran[pc.j] += k.tangent;
    k_rot[pc.i] += k.shear * p.radius[pc.i] * p.radius[pc.i];
    k_rot[pc.j] += k.shear * p.radius[pc.j] * p.radius[pc.j];
  }
}

std::vector<double> System::particle_critical_steps() const {
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const bool hertz = std::holds_alternative<HertzMindlin>(law_);
  if (hertz && lists_valid_ && floors_pending_) compute_hertz_stiffness_floors();
  // The sphere–sphere contacts' sums come from the last force loop. Stale lists (particles
  // changed since) hold indices that may no longer exist: then every particle gets the
  // reference contact below.
  const bool sums = lists_valid_ && contact_step_translational_.size() == n;
  std::vector<double> k_tran = sums ? contact_step_translational_ : std::vector<double>(n, 0.0);
  std::vector<double> k_rot = sums ? contact_step_rotational_ : std::vector<double>(n, 0.0);
  if (lists_valid_ && !sums)
    std::visit([&](const auto& law) { sum_step_shares(law, k_tran, k_rot); }, law_);
  auto add = [&](std::size_t i, double kt, double ks) {
    k_tran[i] += std::max(kt, ks);
    k_rot[i] += ks * p.radius[i] * p.radius[i];
  };
  for (std::size_t c = 0; c < wall_contacts_.size() && lists_valid_; ++c) {
    const WallContact& wc = wall_contacts_[c];
    if (wc.tangent_stiffness == 0.0) continue;
    double kt = wc.tangent_stiffness, ks = wc.shear_stiffness;
    if (hertz) {
      kt = std::max(kt, wall_floor_[c].tangent);
      ks = std::max(ks, wall_floor_[c].shear);
    }
    add(wc.particle, kt, ks);
  }
  // Bonds add their stiffness to both grains (Potyondy & Cundall 2004 include the parallel
  // bonds in the PFC step estimate the same way), on top of the contacts or the reference one.
  std::vector<double> bond_tran, bond_rot;
  for (const BondSet* set : {&bonds_, &boundary_bonds_}) {
    if (set->empty()) continue;
    bond_tran.resize(n, 0.0);
    bond_rot.resize(n, 0.0);
    for (const Bond& b : set->bonds()) {
      std::size_t ia, ib;
      if (!BondSet::grain_indices(p, b, ia, ib)) continue;
      const double kt = BondSet::translational_stiffness(b);
      bond_tran[ia] += kt;
      bond_tran[ib] += kt;
      bond_rot[ia] += BondSet::rotational_stiffness(b, p.radius[ia]);
      bond_rot[ib] += BondSet::rotational_stiffness(b, p.radius[ib]);
    }
  }
  // A particle without contacts gets one reference contact with an identical partner (linear:
  // the series stiffness; Hertz: at the reference overlap), so that its first impact is safe.
  // Each particle's step is independent of the others': the loop runs on all threads.
  std::vector<double> dt(n);
  for_each_index(n, [&](std::size_t i) {
    double kt = k_tran[i], kr = k_rot[i];
    if (kt == 0.0) {
      const Material& m = materials_[p.material[i]];
      double kn, ks;
      if (hertz) {
        const NormalResponse f = hertz_floor(m, p.radius[i], settings_.reference_overlap);
        kn = f.tangent_stiffness;
        ks = f.shear_stiffness;
      } else {
        const auto pc = LinearSpring::pair(m, m);
        kn = pc.kn;
        ks = pc.ks;
      }
      kt = std::max(kn, ks);
      kr = ks * p.radius[i] * p.radius[i];
    }
    if (!bond_tran.empty()) {
      kt += bond_tran[i];
      kr += bond_rot[i];
    }
    // Inertial masses: with density scaling these include the scale already applied.
    dt[i] = std::min(std::sqrt(1.0 / (p.inv_inertial_mass[i] * kt)),
                     std::sqrt(1.0 / (p.inv_inertial_inertia[i] * kr)));
  });
  return dt;
}

double System::pfc_critical_time_step() const {
  const std::vector<double> dt = particle_critical_steps();
  return dt.empty() ? 0.0 : *std::min_element(dt.begin(), dt.end());
}

double System::rayleigh_time_step() const {
  if (!std::holds_alternative<HertzMindlin>(law_)) return 0.0;
  const ParticleStore& p = particles_;
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Material& m = materials_[p.material[i]];
    // Density seen by the dynamics includes density scaling: rho_inertial = rho m_in/m.
    const double rho = m.density / (p.inv_inertial_mass[i] * p.mass[i]);
    dt = std::min(dt, M_PI * p.radius[i] * std::sqrt(rho / m.shear_modulus) /
                          (0.1631 * m.poisson_ratio + 0.8766));
  }
  return std::isfinite(dt) ? dt : 0.0;
}

namespace {
// Every particle's inertial mass and inertia back to its real ones (inertia scale 1).
void restore_real_inertia(ParticleStore& p) {
  for_each_index(p.size(), [&](std::size_t i) { p.set_inertia_scale(i, 1.0); });
}
}  // namespace

void System::update_time_step() {
  steps_since_dt_ = 0;
  dt_due_ = false;
  if (settings_.fixed_time_step > 0.0) {
    dt_ = settings_.fixed_time_step;
    return;
  }
  ParticleStore& p = particles_;
  if (settings_.density_scaling_step > 0.0) {
    // Density scaling: each particle's inertial mass and inertia are raised by the factor
    // s_i = max(1, (dt_target / (safety dt_i))^2) computed with its physical mass, so that
    // safety * sqrt(s_i) * dt_i >= dt_target for every particle and the target step is stable.
    // The target never exceeds max_time_step: what bounds it there (a membrane and its contact)
    // has no inertia of the grains to scale.
    const double target = settings_.max_time_step > 0.0
                              ? std::min(settings_.density_scaling_step, settings_.max_time_step)
                              : settings_.density_scaling_step;
    // Per particle, on all threads (the maximum is exact in any order). The scale is at least 1
    // for any ratio, NaN included, so set_inertia_scale does not throw inside the loops.
    restore_real_inertia(p);
    const std::size_t n = p.size();
    const std::vector<double> dti = particle_critical_steps();
    max_inertia_scale_ = reduce_indices(
        n, 1.0,
        [&](std::size_t i) {
          const double ratio = target / (settings_.time_step_safety * dti[i]);
          const double scale = std::max(1.0, ratio * ratio);
          p.set_inertia_scale(i, scale);
          return scale;
        },
        [](double a, double b) { return std::max(a, b); });
    dt_ = target;
    return;
  }
  if (max_inertia_scale_ > 1.0) {
    // Density scaling was switched off (a run resumed without it): the real masses come back
    // before the critical step is estimated from them. Never-scaled runs skip this pass.
    restore_real_inertia(p);
    max_inertia_scale_ = 1.0;
  }
  const double est = pfc_critical_time_step();
  if (est > 0.0 && std::isfinite(est)) dt_ = settings_.time_step_safety * est;
  if (settings_.max_time_step > 0.0) dt_ = std::min(dt_, settings_.max_time_step);
}

// ---------------------------------------------------------------- measurements

double System::kinetic_energy() const {
  const ParticleStore& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * (p.velocity[i].squaredNorm() / p.inv_inertial_mass[i] +
                p.angular_velocity[i].squaredNorm() / p.inv_inertial_inertia[i]);
  return e;
}

double System::unbalanced_force_ratio() const {
  const ParticleStore& p = particles_;
  double unbalanced = 0.0, contact = 0.0;
  // Held particles (fixed, or driven like the membrane's clamped end loops) carry reactions, not
  // unbalanced forces.
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(p.flags[i] & (ParticleFlags::fixed | ParticleFlags::driven)))
      unbalanced += (p.force[i] + p.mass[i] * settings_.gravity).norm();
  for (const auto& f : pair_force_) contact += f.norm();
  for (const auto& wc : wall_contacts_) contact += wc.force_on_particle.norm();
  return contact > 0.0 ? unbalanced / contact : 0.0;
}


// ---------------------------------------------------------------- checkpoint

namespace {
void put_walls(StateWriter& out, const std::vector<PlaneWall>& planes, const std::vector<CylinderWall>& cylinders) {
  out.put<std::uint64_t>(planes.size());
  for (const auto& w : planes) {
    out.put(w.name);
    out.put(w.point);
    out.put(w.normal);
    out.put(w.velocity);
    out.put(w.material);
    out.put(w.force);
    out.put(w.torque);
    out.put(w.stiffness);
    out.put<std::uint64_t>(w.contacts);
  }
  out.put<std::uint64_t>(cylinders.size());
  for (const auto& w : cylinders) {
    out.put(w.name);
    out.put(w.center);
    out.put(w.radius);
    out.put(w.z_min);
    out.put(w.z_max);
    out.put(w.radial_velocity);
    out.put(w.material);
    out.put(w.force);
    out.put(w.radial_force);
    out.put(w.stiffness);
    out.put<std::uint64_t>(w.contacts);
  }
}

void get_walls(StateReader& in, std::vector<PlaneWall>& planes, std::vector<CylinderWall>& cylinders) {
  planes.resize(in.get<std::uint64_t>());
  for (auto& w : planes) {
    in.get(w.name);
    in.get(w.point);
    in.get(w.normal);
    in.get(w.velocity);
    in.get(w.material);
    in.get(w.force);
    in.get(w.torque);
    in.get(w.stiffness);
    w.contacts = in.get<std::uint64_t>();
  }
  cylinders.resize(in.get<std::uint64_t>());
  for (auto& w : cylinders) {
    in.get(w.name);
    in.get(w.center);
    in.get(w.radius);
    in.get(w.z_min);
    in.get(w.z_max);
    in.get(w.radial_velocity);
    in.get(w.material);
    in.get(w.force);
    in.get(w.radial_force);
    in.get(w.stiffness);
    w.contacts = in.get<std::uint64_t>();
  }
}
}  // namespace

void System::save(StateWriter& out) const {
  out.section("system");
  out.put<std::uint64_t>(materials_.size());
  for (const auto& m : materials_) out.put(m.friction);
  out.put(settings_);
  particles_.save(out);
  out.section("walls");
  put_walls(out, walls_.planes, walls_.cylinders);
  put_walls(out, wall_reference_planes_, wall_reference_cylinders_);
  out.section("contacts");
  out.put_map(releases_);
  out.put(pairs_);
  out.put(pair_ids_);
  out.put(pair_release_);
  out.put(pair_force_);
  out.put(contact_step_translational_);
  out.put(contact_step_rotational_);
  out.put(wall_contacts_);
  out.put(reference_position_);
  out.put(reference_radius_);
  out.put(skin_margin_);
  out.put(lists_valid_);
  out.put(rebuild_due_);
  out.put(dt_due_);
  out.put(dt_after_forces_);
  out.put(skin_);
  out.section("clock");
  out.put(dt_);
  out.put(time_);
  out.put(steps_);
  out.put(steps_since_dt_);
  out.put<std::uint64_t>(active_contacts_);
  out.put<std::uint64_t>(active_wall_contacts_);
  out.put<std::uint64_t>(rebuilds_);
  out.put(max_inertia_scale_);
  out.put(pending_plane_moves_);
  out.put(pending_cylinder_moves_);
  out.put(energy_);
  bonds_.save(out);
  boundary_bonds_.save(out);
}

void System::load(StateReader& in) {
  in.section("system");
  if (in.get<std::uint64_t>() != materials_.size())
    throw StateError("checkpoint has a different number of materials than the scene");
  for (auto& m : materials_) in.get(m.friction);
  in.get(settings_);
  particles_.load(in);
  in.section("walls");
  get_walls(in, walls_.planes, walls_.cylinders);
  get_walls(in, wall_reference_planes_, wall_reference_cylinders_);
  in.section("contacts");
  in.get_map(releases_);
  in.get(pairs_);
  in.get(pair_ids_);
  in.get(pair_release_);
  in.get(pair_force_);
  in.get(contact_step_translational_);
  in.get(contact_step_rotational_);
  pair_floor_.clear();  // recomputed at the next evaluation of the step
  wall_floor_.clear();
  floors_pending_ = true;
  lists_follow_particle_order_ = false;
  in.get(wall_contacts_);
  in.get(reference_position_);
  in.get(reference_radius_);
  in.get(skin_margin_);
  in.get(lists_valid_);
  in.get(rebuild_due_);
  in.get(dt_due_);
  in.get(dt_after_forces_);
  in.get(skin_);
  in.section("clock");
  in.get(dt_);
  in.get(time_);
  in.get(steps_);
  in.get(steps_since_dt_);
  active_contacts_ = in.get<std::uint64_t>();
  active_wall_contacts_ = in.get<std::uint64_t>();
  rebuilds_ = in.get<std::uint64_t>();
  in.get(max_inertia_scale_);
  in.get(pending_plane_moves_);
  in.get(pending_cylinder_moves_);
  in.get(energy_);
  bonds_.load(in);
  boundary_bonds_.load(in);
  const std::size_t n = particles_.size();
  for (const auto& c : pairs_)
    if (c.i >= n || c.j >= n) throw StateError("checkpoint contact list refers to a particle that does not exist");
  for (const auto& c : wall_contacts_)
    if (c.particle >= n || c.wall >= walls_.size())
      throw StateError("checkpoint wall contact refers to a particle or wall that does not exist");
  if (pair_force_.size() != pairs_.size()) throw StateError("checkpoint contact outputs do not match the contacts");
  for (const auto* sums : {&contact_step_translational_, &contact_step_rotational_})
    if (!sums->empty() && sums->size() != n) throw StateError("checkpoint step stiffnesses do not match the particles");
}
}  // namespace demfe::dem
