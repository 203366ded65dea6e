#include "cgdem/sim/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <utility>

#include "cgdem/core/error.hpp"
#include "cgdem/sim/finish_pass.hpp"
#include "cgdem/sim/pair_kernel.hpp"
#include "cgdem/sim/pair_sums.hpp"
#include "cgdem/sim/particle_order.hpp"

namespace cgdem {

Simulation::Simulation(Sample sample, const Config& c)
    : p_(std::move(sample.particles)), cylinder_(sample.cylinder) {
  const auto& m = c.material;
  loading_.ends = c.loading.ends;
  loading_.velocity = c.loading.velocity;
  loading_.height = cylinder_.height;
  loading_.clamp_depth = c.loading.clamp_depth;
  griffith_ = Griffith{m.surface_energy, m.bond_diameter, m.bond_normal_stiffness,
                       c.bond.modulus_rule, c.bond.modulus};
  dt_ = choose_timestep(c);
  double min_mass = 1e300;
  for (double mass : p_.mass) min_mass = std::min(min_mass, mass);
  if (p_.size() > 0) check_timestep(dt_, c, min_mass);
  check_step_count(dt_, c, cylinder_.height);
  law_.contact =
      ContactLaw{m.glass_normal_stiffness, m.glass_tangential_stiffness, m.friction, m.damping};
  law_.bond = BondLaw{m.bond_normal_stiffness, m.bond_tangential_stiffness, m.damping};
  law_.dt = dt_;
  law_.bond_shear_in_contact = c.bond.shear_in_contact;
  // The printed signs flip both spin terms: u = -(D/2) w in the contact velocity
  // and -(D/2) times the lever in the torque, one sign on the lever arm.
  half_ = m.spin_signs == SpinSigns::printed ? -0.5 : 0.5;
  list_options_.skin = c.run.skin;
  list_options_.skip_clamped_pairs = c.loading.ends == EndRule::clamped;
  {
    // The cell grid covers the sample with a wide margin; a bead that the
    // failure frees and that drifts away (no gravity brings it back) stays in
    // the boundary cells, so memory does not grow with its distance.
    const double margin = 0.5 * std::max(cylinder_.radius, cylinder_.height) + 5.0;
    const double r = cylinder_.radius + margin;
    list_options_.domain_lo = {-r, -r, -margin};
    list_options_.domain_hi = {r, r, cylinder_.height + margin};
  }

  sort_spatially(p_, sample.bonds, c.run.particle_order);
  steps_at_once_ = c.run.steps_at_once;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.position0[i] = p_.position[i];
    p_.velocity[i] = {};
    p_.omega[i] = {};
    p_.force[i] = {};  // compute_forces adds to zero (finish_step zeroes them after)
    p_.torque[i] = {};
  }
  loading_.assign_families(p_);
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.family[i] == Family::top) top_.push_back(static_cast<std::uint32_t>(i));
  }
  bonds_ = BondRecord(std::move(sample.bonds), griffith_, p_.size());
  intact_ = 0;
  for (const Bond& b : bonds_.read(list_)) intact_ += b.intact ? 1 : 0;
  if (loading_.has_platens()) platens_ = Platens(loading_, p_.size());
  threads_ = c.run.threads;
  thread_events_.resize(static_cast<std::size_t>(threads()));
  spin_.resize(p_.size());
  update_spin();
  load_sums();
  rebuild_pairs();
  compute_forces();
  finish_step(kTorques);
  breaks_.clear();  // nothing can break at rest; keep the log clean if it did
}

void Simulation::rebuild_pairs() {
  bonds_.rebuild(list_, p_, list_options_);
}

void Simulation::load_sums() {
  sums_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3& f = p_.force[i];
    const Vec3& t = p_.torque[i];
    sums_[i] = {{f.x, f.y, f.z, t.x, t.y, t.z, 0.0, 0.0}};
  }
}

void Simulation::store_sums() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double* v = sums_[i].v;
    p_.force[i] = {v[0], v[1], v[2]};
    p_.torque[i] = {v[3], v[4], v[5]};
  }
}

void Simulation::update_spin() {
  for (std::size_t i = 0; i < p_.size(); ++i) spin_[i] = (half_ * p_.diameter[i]) * p_.omega[i];
}

void Simulation::step() {
  advance(1);
}

int Simulation::threads() const {
  // OMP_THREAD_LIMIT caps every team whatever is asked: split for what can run.
  const int asked = threads_ > 0 ? threads_ : omp_get_max_threads();
  return std::max(1, std::min(asked, omp_get_thread_limit()));
}

void Simulation::time_phases(bool on) {
  clock_.on = on;
  clock_.threads.assign(static_cast<std::size_t>(threads()), PhaseTimes{});
  clock_.steps = 0;
  clock_.seconds = 0.0;
}

void Simulation::advance(std::uint64_t n) {
  // Velocity Verlet, n steps: the first half kick and drift of the first
  // step here, then per step the pair forces, the torques, the second half
  // kick, and (but for the last) the next step's first half kick and drift
  // in the same pass over the particles (advance_threads, or on one thread
  // several steps at once, advance_pipelined). Any thread count gives the
  // same bits.
  if (n == 0) return;
  const double wall_from = omp_get_wtime();
  if (bonds_.edited()) rebuild_pairs();
  load_sums();                             // the forces of the last step, as they are now
  double moved2 = finish_step(kNextStep);  // the first half kick and drift only
  const double half_skin = 0.5 * list_.skin;
  const double rebuild_from = half_skin * half_skin;
  if (moved2 > rebuild_from) {
    rebuild_pairs();
    moved2 = 0.0;
  }
  const int nthreads = threads();
  const auto nt = static_cast<std::size_t>(nthreads);
  ensure_partition(nthreads);
  const int at_once = steps_at_once(n, nthreads);
  pipelined_ = at_once > 1;
  const bool multi = nthreads > 1;
  if (multi) split_.load(p_.position, p_.velocity, spin_);
  thread_step_.assign(2 * nt, ThreadStep{});
  if (thread_events_.size() < nt) thread_events_.resize(nt);
  if (split_.busy().size() != nt) split_.busy().assign(nt, 0.0);
  const bool timed = clock_.on && clock_.threads.size() == nt;
  const std::uint64_t step0 = step_;
  if (pipelined_) {
    advance_pipelined(n, at_once, moved2, rebuild_from, timed ? clock_.threads.data() : nullptr);
  } else {
    advance_threads(n, nthreads, rebuild_from, timed);
  }
  if (multi) split_.store(p_.position, p_.velocity, spin_);
  step_ = step0 + n;
  time_ = static_cast<double>(step_) * dt_;
  std::size_t touching = 0;
  for (std::size_t t = 0; t < nt; ++t) touching += thread_step_[((n - 1) & 1) * nt + t].touching;
  contacts_ = touching;
  bonds_.list_advanced();
  store_sums();  // the last step's forces and torques, for observers
  if (clock_.on) {
    clock_.steps += n;
    clock_.seconds += omp_get_wtime() - wall_from;
  }
}

int Simulation::steps_at_once(std::uint64_t n, int nthreads) {
  // Several steps at once pay where the particle data no longer fit in cache but the window the
  // steps of a group share does: a step trails the one before by reach_.max_lag particles, the
  // largest index distance between partners (about a slab in the slab order; along a Morton curve,
  // N/2).
  if (nthreads != 1 || n <= 1 || steps_at_once_ == 1 || p_.size() == 0) return 1;
  if (steps_at_once_ != 0) return steps_at_once_;
  if (!gathered_beyond_cache(p_.size())) return 1;
  constexpr double kWindowBytes = 12.0 * (1 << 20);
  update_reach();
  // What a sweep touches per particle: its arrays, about 224 bytes, and its pairs' (84 bytes each).
  const double per_particle =
      224.0 + 84.0 * static_cast<double>(list_.size()) / static_cast<double>(p_.size());
  const bool fits =
      kAutoStepsAtOnce * static_cast<double>(reach_.max_lag) * per_particle <= kWindowBytes;
  return fits ? kAutoStepsAtOnce : 1;
}

void Simulation::advance_threads(std::uint64_t n, int nthreads, double rebuild_from, bool timed) {
  // One parallel region for the n steps. A step is, on each thread: its pair
  // forces (ghosts, then its own pairs), then its finishing pass, in place,
  // then one barrier. With several threads the arrays are the partition's
  // (p_ and spin_ copied in and out), and a thread reads the particles of
  // the others only in their copies in the halo of the step (see
  // thread_partition.hpp). What must be done by one thread (merging the
  // breaks, moving the split, rebuilding the pair list) is done after the
  // barrier, by one thread, only in the steps that need it.
  const auto nt = static_cast<std::size_t>(nthreads);
  const bool multi = nthreads > 1;
  const std::uint64_t step0 = step_;
  constexpr int kBalanceSteps = 100;
  const bool balance = multi && split_.balancing();
#pragma omp parallel num_threads(nthreads)
  {
    // The runtime may give a smaller team than asked (OMP_DYNAMIC, nesting):
    // each thread then takes the slots first, first + team, ... of the split
    // in turn, so that every slot runs and the bits are those of any team.
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto first = static_cast<std::size_t>(omp_get_thread_num());
    Vec3* x = multi ? split_.x() : p_.position.data();
    Vec3* v = multi ? split_.v() : p_.velocity.data();
    Vec3* u = multi ? split_.u() : spin_.data();
    int steps_since_balance = split_.busy_steps();  // the same count on every thread
    std::vector<double> busy(nt, 0.0);              // seconds busy since the last rebalance
    std::vector<double> done_at(nt, 0.0);
    for (std::size_t tid = first; tid < nt; tid += team) busy[tid] = split_.busy()[tid];
    for (std::uint64_t s = 0; s < n; ++s) {
      const std::uint64_t step = step0 + s + 1;
      const double time = static_cast<double>(step) * dt_;
      for (std::size_t tid = first; tid < nt; tid += team) {
        ThreadStep& mine = thread_step_[(s & 1) * nt + tid];
        const double from = omp_get_wtime();
        PhaseTimes* pt = timed ? &clock_.threads[tid] : nullptr;
        mine.touching = thread_forces(tid, x, v, u, step, time, pt);
        mine.breaks = thread_events_[tid].size();
        const double forces_done = omp_get_wtime();
        const unsigned what = kTorques | kSecondKick | (s + 1 < n ? kNextStep : 0);
        mine.moved2 = thread_finish(tid, what, x, v, u, step);
        if (multi) split_.write_halo(tid, step + 1, x, v, u);
        const double done = omp_get_wtime();
        busy[tid] += done - from;
        mine.busy = busy[tid];
        done_at[tid] = done;
        if (pt != nullptr) pt->finish += done - forces_done;
      }
#pragma omp barrier
      if (timed) {
        const double now = omp_get_wtime();
        for (std::size_t tid = first; tid < nt; tid += team)
          clock_.threads[tid].wait += now - done_at[tid];
      }
      // Every thread reads the same values here (this step's slots are
      // written again only two steps on, after the next barrier), so all
      // take the same decisions.
      double moved = 0.0;
      std::size_t breaks = 0;
      for (std::size_t t = 0; t < nt; ++t) {
        const ThreadStep& ts = thread_step_[(s & 1) * nt + t];
        moved = std::max(moved, ts.moved2);
        breaks += ts.breaks;
      }
      const bool rebuild = s + 1 < n && moved > rebuild_from;
      const bool rebalance_now = balance && ++steps_since_balance >= kBalanceSteps;
      if (breaks > 0 || rebuild || rebalance_now) {
#pragma omp single
        between_steps(s, nthreads, breaks > 0, rebalance_now, rebuild, steps_since_balance);
        // (a barrier)
        steps_since_balance = split_.busy_steps();
        for (std::size_t tid = first; tid < nt; tid += team) busy[tid] = split_.busy()[tid];
        if (multi) {  // (the arrays may have moved)
          x = split_.x();
          v = split_.v();
          u = split_.u();
        }
      }
    }
    for (std::size_t tid = first; tid < nt; tid += team) split_.busy()[tid] = busy[tid];
#pragma omp master
    split_.busy_steps() = steps_since_balance;
  }
}

void Simulation::between_steps(std::uint64_t s, int nthreads, bool merge, bool rebalance_now,
                               bool rebuild, int steps_since_balance) {
  const auto nt = static_cast<std::size_t>(nthreads);
  const bool multi = nthreads > 1;
  split_.busy_steps() = steps_since_balance;  // (rebalance and a new split reset it)
  for (std::size_t t = 0; t < nt; ++t) split_.busy()[t] = thread_step_[(s & 1) * nt + t].busy;
  if (merge) merge_breaks(nt);
  if (rebalance_now) split_.rebalance();
  if (rebuild) {
    if (multi) split_.store(p_.position, p_.velocity, spin_);  // the list is built from p_
    bonds_.list_advanced();  // the steps since the last build advanced the list's bonds
    rebuild_pairs();
  }
  const bool new_split = split_.due(nthreads, list_);
  ensure_partition(nthreads);
  if (multi && new_split) split_.refill_halo();  // a new halo
}

double Simulation::finish_step(unsigned what) {
  // The finishing pass alone (in place), outside advance's steps.
  const int nthreads = threads();
  ensure_partition(nthreads);
  Vec3* x = p_.position.data();
  Vec3* v = p_.velocity.data();
  Vec3* u = spin_.data();
  double moved2 = 0.0;
  // (A smaller team than asked takes the slots in turn, as in advance_threads.)
#pragma omp parallel num_threads(nthreads) reduction(max : moved2)
  for (int t = omp_get_thread_num(); t < nthreads; t += omp_get_num_threads())
    moved2 = std::max(moved2, thread_finish(static_cast<std::size_t>(t), what, x, v, u, step_));
  if ((what & kNextStep) == 0) store_sums();  // the step's forces and torques, for observers
  return moved2;
}

double Simulation::thread_finish(std::size_t tid, unsigned what, Vec3* x, Vec3* v, Vec3* u,
                                 std::uint64_t step) {
  return finish_particles(split_.begin(tid), split_.end(tid), what, x, v, u, step);
}

double Simulation::finish_particles(std::size_t lo, std::size_t hi, unsigned what, Vec3* x, Vec3* v,
                                    Vec3* u, std::uint64_t step) {
  // Per particle, in this order: the torque from the lever sum and the
  // platens (kTorques), the second half kick (kSecondKick), the first half
  // kick and drift of the next step with the clamped layers following their
  // prescribed motion, and u = (D/2) w, the lever-arm velocity the pair
  // kernel uses (kNextStep). Each thread does the particles whose forces it
  // sums (the same split as the forces), so a particle's data stay in one
  // core's cache. The operations of each particle are those of separate
  // passes, in the same order, in one loop (sim/finish_pass.hpp) with the
  // platens' forces, when there are platens, in a pass before it. `step` is
  // the step whose forces are in the sums.
  const bool torques = (what & kTorques) != 0;
  const bool kick = (what & kSecondKick) != 0;
  const bool next = (what & kNextStep) != 0;
  const double h = 0.5 * dt_;
  const double t1 = static_cast<double>(step + 1) * dt_;  // the next step: t = n dt
  const double lift = loading_.displacement(t1);
  const double v_load = loading_.velocity;
  const auto flat = [](auto* vec3s) {  // Vec3 arrays as flat arrays of doubles
    using D = std::conditional_t<std::is_const_v<std::remove_pointer_t<decltype(vec3s)>>,
                                 const double*, double*>;
    return reinterpret_cast<D>(vec3s);
  };
  FinishArrays arrays{flat(x),
                      flat(v),
                      flat(p_.omega.data()),
                      &sums_.data()->v[0],
                      flat(u),
                      flat(std::as_const(p_.position0).data()),
                      flat(std::as_const(list_.reference).data()),
                      p_.mass.data(),
                      p_.inertia.data(),
                      p_.diameter.data(),
                      p_.family.data(),
                      half_};
  // The platens act on the force before the kicks (a pass of their own:
  // they read only the particle's own position and velocity).
  if (torques && loading_.has_platens()) {
    const double time = static_cast<double>(step) * dt_;
    PairSums* sums = sums_.data();
    for (std::size_t i = lo; i < hi; ++i) {
      double* s = sums[i].v;
      Vec3 f{s[0], s[1], s[2]};
      platens_.add_force(law_.contact, i, x[i], v[i], 0.5 * p_.diameter[i], time, f);
      s[0] = f.x;
      s[1] = f.y;
      s[2] = f.z;
    }
  }
  // Guided beads and printed spin signs take the portable pass (the AVX-512 one
  // knows free and clamped beads and the lever D/2 only).
  const FinishFunction fn =
      finish_function(torques, kick, next, loading_.ends != EndRule::guided && half_ == 0.5);
  return fn(arrays, lo, hi, h, dt_, lift, v_load);
}

void Simulation::ensure_partition(int nthreads) {
  if (split_.due(nthreads, list_)) split_.prepare(nthreads, list_);
}

void Simulation::set_thread_shares(std::vector<double> shares) {
  split_.set_shares(std::move(shares));
}

void Simulation::compute_forces() {
  // The pair forces alone, outside advance's steps (the forces at rest).
  const int nthreads = threads();
  ensure_partition(nthreads);
  if (thread_events_.size() < static_cast<std::size_t>(nthreads))
    thread_events_.resize(static_cast<std::size_t>(nthreads));
  const bool multi = nthreads > 1;
  if (multi) split_.load(p_.position, p_.velocity, spin_);  // (thread_forces reads the halo)
  const Vec3* x = multi ? split_.x() : p_.position.data();
  const Vec3* v = multi ? split_.v() : p_.velocity.data();
  const Vec3* u = multi ? split_.u() : spin_.data();
  std::size_t touching = 0;
  // (A smaller team than asked takes the slots in turn, as in advance_threads.)
#pragma omp parallel num_threads(nthreads) reduction(+ : touching)
  for (int t = omp_get_thread_num(); t < nthreads; t += omp_get_num_threads())
    touching += thread_forces(static_cast<std::size_t>(t), x, v, u, step_, time_, nullptr);
  contacts_ = touching;
  bonds_.list_advanced();
  merge_breaks(static_cast<std::size_t>(nthreads));
}

std::size_t Simulation::thread_forces(std::size_t tid, const Vec3* x, const Vec3* v, const Vec3* u,
                                      std::uint64_t step, double time, PhaseTimes* timing) {
  // Every particle sums its pair forces in ascending pair order (the order a
  // serial loop over the pairs gives), whatever the number of threads: the
  // result is bit-identical for 1, 2, ... threads. Returns the number of
  // this thread's pairs in contact; its breaks go to thread_events_[tid].
  const std::size_t nthreads = split_.threads();
  const std::uint32_t* off = list_.offset.data();
  PairSums* sums = sums_.data();
  PairKernelData data = kernel_data(list_, x, v, u);
  // (With several threads, the cross pairs' second particles from the
  // halo of this step.)
  const std::size_t parity = step & 1;
  if (nthreads > 1) data.second = split_.halo_second(parity);
  // The second partners' data are prefetched when the arrays the kernel
  // gathers from (x, v, u and the sums) outgrow the caches. While they fit,
  // the prefetches cost more than they save, on any number of threads (the
  // other threads' particles are read in the halo, a few per cent of the
  // pairs).
  const bool fetch_particles = gathered_beyond_cache(p_.size());
  const PairSums* sums_fetch = fetch_particles ? sums : nullptr;
  const PairInteraction law = law_;
  std::size_t touching = 0;
  auto& events = thread_events_[tid];  // this step's breaks (x is not written during the pairs)
  events.clear();
  const std::uint32_t lo = split_.begin(tid);
  const std::uint32_t hi = split_.end(tid);
  PairBlock blk;
  const double busy_from = timing != nullptr ? omp_get_wtime() : 0.0;
  // 1. Own particles start from the ghosts, the cross pairs of earlier
  //    threads (they come first in pair order).
  ghost_forces(tid, x, v, u, parity, sums_fetch, blk);
  const double ghosts_done = timing != nullptr ? omp_get_wtime() : 0.0;
  // 2. The own pairs in order, a block at a time. The pairs of one first
  //    particle i are consecutive, and every pair in which i is second
  //    comes before them: f[i] is complete up to the start of its run,
  //    which is summed in registers (the same additions in the same order)
  //    and stored once. A cross pair's force goes to i only.
  const std::uint32_t k_end = off[hi];
  std::uint32_t run_i = lo;
  V8 si{};
  if (lo < hi) load8(si, sums[lo]);
  for (std::uint32_t k0 = off[lo]; k0 < k_end; k0 += PairBlock::kSize) {
    const std::uint32_t n_blk = std::min<std::uint32_t>(PairBlock::kSize, k_end - k0);
    touching += sweep_block(law, data, k0, n_blk, k_end, sums_fetch, hi, sums, run_i, si, blk,
                            [&](std::uint32_t k) {
                              events.push_back({k, break_event(k, x, data.second[k], step, time)});
                            });
  }
  if (lo < hi) store8(sums[run_i], si);
  if (timing != nullptr) {
    timing->ghosts += ghosts_done - busy_from;
    timing->pairs += omp_get_wtime() - ghosts_done;
  }
  return touching;
}

void Simulation::ghost_forces(std::size_t tid, const Vec3* x, const Vec3* v, const Vec3* u,
                              std::size_t parity, const PairSums* sums_fetch, PairBlock& blk) {
  // Applied to the second particle only; their breaks and contacts are
  // counted by their owner.
  constexpr std::uint32_t kAll = 0xffffffffU;
  const PairInteraction law = law_;
  PairSums* sums = sums_.data();
  PairSubset& ghost = split_.ghosts(tid);
  PairKernelData ghost_data = ghost.data(x, v, u);
  if (ghost.size() > 0) ghost_data.first = split_.ghost_first(tid, parity);  // in the halo
  // Their first particles belong to another thread, whose core wrote them
  // in the last finishing pass: each is a miss, so they are prefetched too,
  // from the first block on.
  if (ghost.size() > 0)
    prefetch_block(ghost_data, 0, std::min<std::size_t>(PairBlock::kSize, ghost.size()), sums_fetch,
                   true);
  for (std::size_t e0 = 0; e0 < ghost.size(); e0 += PairBlock::kSize) {
    const std::size_t n_blk = std::min<std::size_t>(PairBlock::kSize, ghost.size() - e0);
    if (e0 + n_blk < ghost.size())
      prefetch_block(ghost_data, e0 + n_blk,
                     std::min<std::size_t>(PairBlock::kSize, ghost.size() - e0 - n_blk), sums_fetch,
                     true);
    evaluate_block(law, ghost_data, e0, n_blk, kAll, blk);
    for (std::size_t q = 0; q < n_blk; ++q) {
      V8 pair;
      pair8(pair, blk, q);
      add_to_second(sums[ghost.second[e0 + q]], pair);
    }
  }
}

BreakEvent Simulation::break_event(std::uint32_t k, const Vec3* x, std::uint32_t j_at,
                                   std::uint64_t step, double time) const {
  const std::uint32_t i = list_.first[k];
  const std::uint32_t j = list_.second[k];
  const double* d = p_.diameter.data();
  const Bond& bd = bonds_.constants(static_cast<std::size_t>(list_.bond[k]));
  const Vec3 s_b = list_.s_b(k);
  const double gap = norm(x[i] - x[j_at]) - 0.5 * (d[i] + d[j]);
  const auto e = griffith_.energy(bd.length, gap - bd.rest_gap, norm2(s_b));
  BreakEvent ev;
  ev.step = step;
  ev.time = time;
  ev.strain = loading_.strain(time);
  ev.id_i = p_.id[i];
  ev.id_j = p_.id[j];
  ev.midpoint = 0.5 * (x[i] + x[j_at]);
  ev.rest_gap = bd.rest_gap;
  ev.normal_energy = e.normal;
  ev.tangential_energy = e.tangential;
  return ev;
}

void Simulation::merge_breaks(std::size_t nthreads) {
  // Each thread's breaks are in ascending pair order and the threads own
  // ascending ranges of pairs: in thread order, the events are in pair
  // order, whatever the number of threads (sorted again all the same).
  std::vector<std::pair<std::uint32_t, BreakEvent>> all;
  for (std::size_t t = 0; t < nthreads && t < thread_events_.size(); ++t) {
    all.insert(all.end(), thread_events_[t].begin(), thread_events_[t].end());
    thread_events_[t].clear();
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& e : all) breaks_.push_back(e.second);
  intact_ -= all.size();
}

double Simulation::stress() const {
  if (loading_.has_platens()) return platens_.stress(cylinder_.radius);
  double force = 0.0;
  for (std::uint32_t i : top_) force += p_.force[i].z;
  return force / (std::numbers::pi * cylinder_.radius * cylinder_.radius);
}

std::vector<int> Simulation::bonds_per_particle() const {
  std::vector<int> z(p_.size(), 0);
  for (const auto& b : bonds()) {
    if (b.intact) {
      ++z[b.i];
      ++z[b.j];
    }
  }
  return z;
}

Observables Simulation::observe() const {
  Observables o;
  o.step = step_;
  o.time = time_;
  o.strain = strain();
  o.stress = stress();
  o.intact_bonds = intact_;
  o.broken_bonds = bonds_.size() - intact_;
  o.mean_z = p_.size() ? 2.0 * static_cast<double>(intact_) / static_cast<double>(p_.size()) : 0.0;
  o.contacts = contacts_;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.family[i] == Family::bottom || p_.family[i] == Family::top) continue;
    o.kinetic_energy +=
        0.5 * p_.mass[i] * norm2(p_.velocity[i]) + 0.5 * p_.inertia[i] * norm2(p_.omega[i]);
  }
  for (std::size_t k = 0; k < list_.size(); ++k) {
    const std::uint32_t i = list_.first[k];
    const std::uint32_t j = list_.second[k];
    const double gap =
        norm(p_.position[i] - p_.position[j]) - 0.5 * (p_.diameter[i] + p_.diameter[j]);
    if (gap <= 0.0) o.elastic_energy += law_.contact.energy(gap, list_.s_c(k));
    if (list_.bonded(k)) {
      const Vec3 s_b = list_.s_b(k);
      o.elastic_energy += law_.bond.energy(gap, list_.rest_gap[k], s_b);
    }
  }
  if (loading_.has_platens()) {
    o.elastic_energy =
        platens_.add_energy(o.elastic_energy, law_.contact, p_.position, p_.diameter, time_);
  }
  return o;
}

std::vector<BreakEvent> Simulation::take_breaks() {
  std::vector<BreakEvent> out;
  out.swap(breaks_);
  return out;
}

void Simulation::check_health() const {
  // A blow-up shows as non-finite values or as beads that move a large part
  // of a diameter per step: no stable step does that (glass overlaps stay
  // below 1e-2 D, and a bead freed by the failure drifts at about the loading
  // velocity). Beads that have simply left the sample are not failures.
  const double v_max = kMaxStepDisplacement / dt_;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (!is_finite(p_.position[i]) || !is_finite(p_.velocity[i]) || !is_finite(p_.force[i]) ||
        !is_finite(p_.omega[i])) {
      throw SimulationError(fmt::format(
          "non-finite state of particle {} at step {} (strain {:.5f}): the run blew up; check the "
          "time step (run.dt_fraction, run.timestep) and the stiffnesses",
          p_.id[i], step_, strain()));
    }
    const double v = norm(p_.velocity[i]);
    if (v > v_max) {
      throw SimulationError(fmt::format(
          "particle {} moves {:.3g} D per step at step {} (strain {:.5f}), more than {} D: the run "
          "is unstable; use a smaller time step (run.dt_fraction, run.timestep) or a smaller "
          "loading.velocity",
          p_.id[i], v * dt_, step_, strain(), kMaxStepDisplacement));
    }
  }
}

std::size_t Simulation::escaped_particles() const {
  const double margin = kEscapeMargin;
  const double r_out = cylinder_.radius + margin;
  std::vector<char> bonded(p_.size(), 0);
  for (const auto& b : bonds()) {
    if (b.intact) bonded[b.i] = bonded[b.j] = 1;
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3& r = p_.position[i];
    const bool outside =
        r.x * r.x + r.y * r.y > r_out * r_out || r.z < -margin || r.z > cylinder_.height + margin;
    n += p_.family[i] == Family::free && !bonded[i] && outside ? 1 : 0;
  }
  return n;
}

DynamicState Simulation::state() const {
  DynamicState s;
  s.step = step_;
  s.time = time_;
  s.position = p_.position;
  s.velocity = p_.velocity;
  s.omega = p_.omega;
  s.force = p_.force;
  s.torque = p_.torque;
  for (const Bond& b : bonds()) {
    s.bond_s_b.push_back(b.s_b);
    s.bond_intact.push_back(b.intact ? 1 : 0);
  }
  for (std::size_t k = 0; k < list_.size(); ++k) {
    if (list_.s_c(k) != Vec3{})
      s.contacts.push_back({list_.first[k], list_.second[k], list_.s_c(k)});
  }
  return s;
}

void Simulation::restore(const DynamicState& s) {
  if (s.position.size() != p_.size() || s.bond_s_b.size() != bonds_.size()) {
    throw InputError("the state does not match the sample");
  }
  p_.position = s.position;
  p_.velocity = s.velocity;
  p_.omega = s.omega;
  p_.force = s.force;
  p_.torque = s.torque;
  Bonds& bonds = edit_bonds();
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    bonds[k].s_b = s.bond_s_b[k];
    bonds[k].intact = s.bond_intact[k] != 0;
  }
  step_ = s.step;
  time_ = s.time;
  intact_ = 0;
  for (const auto& b : bonds) intact_ += b.intact ? 1 : 0;
  rebuild_pairs();
  for (const auto& h : s.contacts) {
    for (std::uint32_t k = list_.offset[h.i]; k < list_.offset[h.i + 1]; ++k) {
      if (list_.second[k] == h.j) {
        list_.set_s_c(k, h.s_c);
        break;
      }
    }
  }
  breaks_.clear();
}

}  // namespace cgdem
