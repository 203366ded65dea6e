#pragma once
/// \file simulation.hpp
/// The step loop of the compression test: velocity Verlet for translation and
/// rotation, the pair list with a skin, the pair interaction of law/, the
/// loading of boundary/, and the Griffith break events.

#include <array>
#include <cstdint>
#include <vector>

#include "cgdem/boundary/loading.hpp"
#include "cgdem/boundary/platens.hpp"
#include "cgdem/core/params.hpp"
#include "cgdem/law/griffith.hpp"
#include "cgdem/law/pair_interaction.hpp"
#include "cgdem/neighbor/pair_list.hpp"
#include "cgdem/sim/bond_record.hpp"
#include "cgdem/sim/break_event.hpp"
#include "cgdem/sim/pair_kernel.hpp"
#include "cgdem/sim/thread_partition.hpp"
#include "cgdem/sim/timestep.hpp"
#include "cgdem/state/dynamic_state.hpp"
#include "cgdem/state/sample.hpp"

namespace cgdem {

/// What one looks at in a row of series.csv (scaled units).
struct Observables {
  std::uint64_t step = 0;
  double time = 0.0;
  double strain = 0.0;
  double stress = 0.0;  ///< F_wall / (pi R^2), positive in compression
  std::size_t intact_bonds = 0;
  std::size_t broken_bonds = 0;
  double mean_z = 0.0;          ///< intact bonds per particle, 2 n_b / N
  std::size_t contacts = 0;     ///< overlapping pairs
  double kinetic_energy = 0.0;  ///< free particles, translation + rotation
  double elastic_energy = 0.0;  ///< bonds + contacts (+ platens)
};

/// A compression test in progress. The state is explicit and owned here.
class Simulation {
 public:
  Simulation(Sample sample, const Config& config);

  /// Advances one step of dt.
  void step();

  /// Advances n steps; the state after is that of n calls of step(), bit for
  /// bit. Between two steps of one call, the end of one step (torques,
  /// platens, second half kick) and the start of the next (first half kick,
  /// drift) are one pass over the particles instead of two.
  void advance(std::uint64_t n);

  /// Observables of the current state (stress, counts, energies).
  [[nodiscard]] Observables observe() const;

  /// Current compressive stress (scaled).
  [[nodiscard]] double stress() const;

  /// The breaks since the last call, in a fixed order (by pair).
  [[nodiscard]] std::vector<BreakEvent> take_breaks();

  /// A bead moving more than this per step (in D) means the run is unstable.
  static constexpr double kMaxStepDisplacement = 0.05;
  /// How far outside the initial cylinder (in D) an unbonded free bead counts
  /// as having left the sample (escaped_particles).
  static constexpr double kEscapeMargin = 2.0;

  /// Throws SimulationError if a value is not finite or a bead moves more
  /// than kMaxStepDisplacement per step (a blow-up). Beads that the failure
  /// frees and that drift away are not failures: they are kept, and counted
  /// by escaped_particles().
  void check_health() const;

  /// Free beads without an intact bond whose centre lies more than
  /// kEscapeMargin outside the initial cylinder: they have left the sample.
  [[nodiscard]] std::size_t escaped_particles() const;

  [[nodiscard]] const Particles& particles() const noexcept { return p_; }
  [[nodiscard]] Particles& particles() noexcept { return p_; }
  /// The bonds with their current state (s_b, intact). While running, that
  /// state lives in the pair list; these write it back first.
  [[nodiscard]] const Bonds& bonds() const noexcept { return bonds_.read(list_); }
  /// To change the bonds (a checkpoint, a test): the edits take effect at restore()
  /// or the next step(), which rebuilds the pair list. Reading goes through bonds().
  [[nodiscard]] Bonds& edit_bonds() noexcept { return bonds_.edit(list_); }
  [[nodiscard]] const PairList& pairs() const noexcept { return list_; }
  [[nodiscard]] const Cylinder& cylinder() const noexcept { return cylinder_; }
  /// How many times the pair list has been built.
  [[nodiscard]] std::uint64_t pair_list_builds() const noexcept { return list_.builds; }
  /// The breaking rule of the bonds (docs/model.md section 4).
  [[nodiscard]] const Griffith& griffith() const noexcept { return griffith_; }
  [[nodiscard]] const Loading& loading() const noexcept { return loading_; }
  [[nodiscard]] double dt() const noexcept { return dt_; }
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] std::uint64_t step_count() const noexcept { return step_; }
  [[nodiscard]] double strain() const noexcept { return loading_.strain(time_); }
  [[nodiscard]] std::size_t intact_bonds() const noexcept { return intact_; }
  /// The threads a step is split over: run.threads, else OpenMP's
  /// omp_get_max_threads(), at most OMP_THREAD_LIMIT. A smaller team than
  /// this (OMP_DYNAMIC, nesting) still runs every part: the same bits.
  [[nodiscard]] int threads() const;
  /// Fixes the share of the work of each thread (normalised; one per thread)
  /// instead of balancing them by their measured speed. The result does not
  /// depend on the split; tests use this to show it.
  void set_thread_shares(std::vector<double> shares);
  /// Whether the last advance() ran several steps at once
  /// (`run.steps_at_once`, see advance_pipelined).
  [[nodiscard]] bool pipelined() const noexcept { return pipelined_; }
  /// The current share of the work of each thread.
  [[nodiscard]] const std::vector<double>& thread_shares() const noexcept {
    return split_.shares();
  }

  /// Where each thread's time goes, summed over the steps since timing was
  /// switched on (seconds; a diagnostic of cgdem bench --phases): ghosts
  /// (the cross pairs of earlier threads), its own pairs and sums, the
  /// finishing pass (kicks, drift), and waiting for the other threads at the
  /// barrier that ends the step. Off by default; it only reads the clock.
  struct PhaseTimes {
    double ghosts = 0.0, pairs = 0.0, finish = 0.0, wait = 0.0;
  };
  void time_phases(bool on);
  [[nodiscard]] const std::vector<PhaseTimes>& phase_times() const noexcept {
    return clock_.threads;
  }
  /// Steps and wall seconds of advance() since timing was switched on.
  [[nodiscard]] std::uint64_t timed_steps() const noexcept { return clock_.steps; }
  [[nodiscard]] double timed_seconds() const noexcept { return clock_.seconds; }

  /// Intact bonds of each particle.
  [[nodiscard]] std::vector<int> bonds_per_particle() const;

  /// The state beyond the sample (a checkpoint's content), and its restoring
  /// into a simulation built from the same sample and configuration.
  [[nodiscard]] DynamicState state() const;
  void restore(const DynamicState& state);

 private:
  void rebuild_pairs();
  void update_spin();
  void ensure_partition(int nthreads);  // the split, if the threads or the list changed
  void compute_forces();
  // One thread's pair forces of step `step` on the particle arrays x, v, u
  // (its ghosts, then its own pairs; timed into `timing` unless null).
  // Returns its pairs in contact; its breaks go to thread_events_[tid].
  std::size_t thread_forces(std::size_t tid, const Vec3* x, const Vec3* v, const Vec3* u,
                            std::uint64_t step, double time, PhaseTimes* timing);
  // Thread tid's ghosts (the cross pairs of earlier threads) evaluated and
  // added to their second particles' sums, reading the halo of `parity`.
  void ghost_forces(std::size_t tid, const Vec3* x, const Vec3* v, const Vec3* u,
                    std::size_t parity, const PairSums* sums_fetch, PairBlock& blk);
  // How many steps advance(n) runs at once on nthreads (run.steps_at_once).
  [[nodiscard]] int steps_at_once(std::uint64_t n, int nthreads);
  // advance()'s n steps, one after the other, on nthreads threads.
  void advance_threads(std::uint64_t n, int nthreads, double rebuild_from, bool timed);
  // What one thread does between the steps s and s + 1 of advance_threads,
  // when a step broke bonds, the threads rebalance or the list is due.
  void between_steps(std::uint64_t s, int nthreads, bool merge, bool rebalance_now, bool rebuild,
                     int steps_since_balance);
  // advance()'s n steps on one thread, several at once (see the .cpp).
  void advance_pipelined(std::uint64_t n, int at_once, double moved2, double rebuild_from,
                         PhaseTimes* timing);
  // Its parts (sim/pipelined.cpp): the size of the next group (rebuilding the
  // list first if a particle could move half the skin within it), one turn of
  // one of its steps (`ahead`: the step before, or null), that step's pairs up
  // to k_to, and the checks and breaks after the group.
  struct PipelineStep;
  struct PipelineGroup;
  [[nodiscard]] std::uint64_t pipeline_group(std::uint64_t wanted, double rebuild_from,
                                             double& moved2);
  void take_turn(PipelineStep& step, const PipelineStep* ahead, PipelineGroup& group,
                 PhaseTimes* timing);
  void sweep_level(PipelineStep& step, std::uint32_t k_to, PipelineGroup& group);
  void end_group(const std::vector<PipelineStep>& steps, std::size_t n, double rebuild_from);
  // reach_ for the current list.
  void update_reach();
  // The finishing pass (the parts `what`) of the particles [lo, hi), as
  // thread_finish does it for a thread's range.
  double finish_particles(std::size_t lo, std::size_t hi, unsigned what, Vec3* x, Vec3* v, Vec3* u,
                          std::uint64_t step);
  // One thread's finishing pass (the parts `what`, below) after the forces
  // of step `step`, in place on the arrays x, v, u.
  double thread_finish(std::size_t tid, unsigned what, Vec3* x, Vec3* v, Vec3* u,
                       std::uint64_t step);
  // The passes over the particles around the pair forces, any of them in one
  // loop: kTorques (torques, platens), kSecondKick (second half kick),
  // kNextStep (first half kick and drift of the next step). Returns the
  // largest squared move since the list was built (kNextStep), else 0.
  static constexpr unsigned kTorques = 1;
  static constexpr unsigned kSecondKick = 2;
  static constexpr unsigned kNextStep = 4;
  double finish_step(unsigned what);
  // The break of pair k, its second particle's position read at x[j_at].
  [[nodiscard]] BreakEvent break_event(std::uint32_t k, const Vec3* x, std::uint32_t j_at,
                                       std::uint64_t step, double time) const;
  void merge_breaks(std::size_t nthreads);  // thread_events_ -> breaks_, in pair order

  Particles p_;
  BondRecord bonds_;  // the record; the list holds the working copy while stepping
  Cylinder cylinder_;
  Loading loading_;
  Griffith griffith_;
  PairInteraction law_;
  PairListOptions list_options_;
  PairList list_;
  std::vector<Vec3> spin_;  // (D_i / 2) w_i, set with w_i
  // The force and lever sums while advance() runs (p_.force and p_.torque
  // outside it): one cache line per particle for the ordered sums.
  std::vector<PairSums> sums_;
  void load_sums();   // p_.force, p_.torque -> sums_
  void store_sums();  // sums_ -> p_.force, p_.torque
  // Per thread: the breaks of its pairs in the step, with their pair index.
  std::vector<std::vector<std::pair<std::uint32_t, BreakEvent>>> thread_events_;
  // For the steps at once: of[i] is the highest particle that the pairs of
  // particles 0 .. i involve (at least i), max_lag the largest of[i] - i, for
  // the list of build `build` (update_reach).
  struct Reach {
    std::vector<std::uint32_t> of;
    std::uint32_t max_lag = 0;
    std::uint64_t build = ~std::uint64_t{0};
  };
  Reach reach_;
  // run.steps_at_once: on one thread, advance() runs up to this many steps
  // at once, each a sweep over the particles a little behind the one
  // before; 1: one step after the other; 0: kAutoStepsAtOnce where the
  // particle data outgrow the cache and the particle order keeps every
  // pair's partners near enough in memory for the steps to share it (the
  // slab order, about 2e4 to 2e5 particles), else 1. The same bits in every case.
  int steps_at_once_ = 0;
  static constexpr int kAutoStepsAtOnce = 4;
  bool pipelined_ = false;
  // What each thread hands to the others at the end of a step, two sets
  // (even and odd steps), a cache line each.
  struct alignas(64) ThreadStep {
    double moved2 = 0.0;
    double busy = 0.0;  // seconds busy since the last rebalance
    std::size_t touching = 0;
    std::size_t breaks = 0;
  };
  std::vector<ThreadStep> thread_step_;
  ThreadPartition split_;  // the threads' particles and pairs, and the halo
  // cgdem bench --phases: whether advance() reads the clock, each thread's
  // phases, and the steps and wall seconds they cover.
  struct PhaseClock {
    bool on = false;
    std::vector<PhaseTimes> threads;
    std::uint64_t steps = 0;
    double seconds = 0.0;
  };
  PhaseClock clock_;
  std::vector<BreakEvent> breaks_;
  std::vector<std::uint32_t> top_;  // indices of the top layer
  Platens platens_;                 // loading.ends = "platens" only
  double dt_ = 0.0;
  double half_ = 0.5;  ///< lever arm over diameter (-0.5: printed spin signs, docs/model.md 3)
  double time_ = 0.0;
  std::uint64_t step_ = 0;
  std::size_t intact_ = 0;
  std::size_t contacts_ = 0;
  int threads_ = 0;  // run.threads (0: OpenMP's count)
};

}  // namespace cgdem
