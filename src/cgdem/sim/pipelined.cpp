// Simulation::advance_pipelined: on one thread, several steps at once, each a
// sweep over the pairs a little behind the one before, with the bits of one
// step after the other.

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "cgdem/core/error.hpp"
#include "cgdem/sim/pair_sums.hpp"
#include "cgdem/sim/simulation.hpp"

namespace cgdem {

// One step of a group of steps run at once.
struct Simulation::PipelineStep {
  std::uint64_t step = 0;  // the step whose forces it sums
  double time = 0.0;
  unsigned what = 0;        // the parts of its finishing pass
  std::uint32_t k = 0;      // its next pair
  std::uint32_t run_i = 0;  // the first particle of its current run of pairs, summed in si
  V8 si{};
  bool started = false;       // si loaded
  bool stored = false;        // its last run stored (all its pairs done)
  std::uint32_t allowed = 0;  // its pairs may reach the runs of the particles below this
  std::uint32_t done = 0;     // particles [0, done) finished
  std::size_t touching = 0;
  double moved2 = 0.0;
  std::vector<std::pair<std::uint32_t, BreakEvent>> events;
};

// What the steps of a group share: the list and the arrays, in place.
struct Simulation::PipelineGroup {
  PairInteraction law;
  PairKernelData data;
  const std::uint32_t* off = nullptr;
  const std::uint32_t* reach = nullptr;
  std::uint32_t k_end = 0;  // the pairs
  std::uint32_t np = 0;     // the particles
  PairSums* sums = nullptr;
  const PairSums* sums_fetch = nullptr;  // the sums to prefetch (null: none)
  Vec3* x = nullptr;
  PairBlock blk;
};

void Simulation::update_reach() {
  if (reach_.build == list_.builds && reach_.of.size() == p_.size()) return;
  const std::size_t n = p_.size();
  reach_.of.resize(n);
  reach_.max_lag = 0;
  std::uint32_t r = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list_.offset[i]; k < list_.offset[i + 1]; ++k)
      r = std::max(r, list_.second[k]);
    r = std::max(r, i);
    reach_.of[i] = r;
    reach_.max_lag = std::max(reach_.max_lag, r - i);
  }
  reach_.build = list_.builds;
}

void Simulation::advance_pipelined(std::uint64_t n, int at_once, double moved2, double rebuild_from,
                                   PhaseTimes* timing) {
  // Up to `at_once` steps at once, on one thread, in place. A step is
  // a sweep over the pairs in their order, each particle finished (torques,
  // kicks, drift) as soon as its sums are complete; the next step's sweep
  // follows behind it. Why this gives the bits of one step after the other:
  //  - the pairs come in ascending order of their first particle i, and j > i;
  //    once a step's sweep has passed the runs of the particles below q,
  //    the sums of those particles are complete, and no pair left in that
  //    step reads them (its particles are all >= q), so they are finished
  //    in place at once;
  //  - the next step evaluates the run of particle i only once the step
  //    before has finished every particle that the runs up to i involve
  //    (reach_.of[i]): it reads the positions and velocities that step wrote,
  //    the pair histories after that step's update, and adds to sums that
  //    that step has finished with (and zeroed);
  //  - so every particle sees, in every step, the additions and operations
  //    of the serial step, in the same order. Which step is ahead, and by
  //    how much, is a matter of time only.
  // The list is checked between groups, not between the steps of a group
  // (pipeline_group); that every step of a group stayed within half the
  // skin is checked after it (end_group).
  const std::uint64_t step0 = step_;
  const auto group_max = static_cast<std::uint64_t>(at_once);
  std::vector<PipelineStep> levels(static_cast<std::size_t>(group_max));
  PipelineGroup g;
  g.law = law_;
  g.np = static_cast<std::uint32_t>(p_.size());
  g.sums = sums_.data();
  g.sums_fetch = gathered_beyond_cache(p_.size()) ? g.sums : nullptr;  // as thread_forces
  g.x = p_.position.data();
  std::size_t last_touching = 0;
  for (std::uint64_t s = 0; s < n;) {
    const std::uint64_t group = pipeline_group(std::min(group_max, n - s), rebuild_from, moved2);
    update_reach();
    g.off = list_.offset.data();
    g.reach = reach_.of.data();
    g.k_end = g.off[g.np];
    g.data = kernel_data(list_, p_.position.data(), p_.velocity.data(), spin_.data());
    const auto nl = static_cast<std::size_t>(group);
    for (std::size_t l = 0; l < nl; ++l) {
      PipelineStep& lv = levels[l];
      lv = PipelineStep{};
      lv.step = step0 + s + l + 1;
      lv.time = static_cast<double>(lv.step) * dt_;
      lv.what = kTorques | kSecondKick | (s + l + 1 < n ? kNextStep : 0);
    }
    for (bool all_done = false; !all_done;) {
      all_done = true;
      for (std::size_t l = 0; l < nl; ++l) {
        if (levels[l].done == g.np) continue;
        all_done = false;
        take_turn(levels[l], l > 0 ? &levels[l - 1] : nullptr, g, timing);
      }
    }
    end_group(levels, nl, rebuild_from);
    last_touching = levels[nl - 1].touching;
    moved2 = levels[nl - 1].moved2;
    s += group;
    if (s < n && moved2 > rebuild_from) {
      bonds_.list_advanced();
      rebuild_pairs();
      moved2 = 0.0;
    }
  }
  thread_step_[((n - 1) & 1)].touching = last_touching;
}

std::uint64_t Simulation::pipeline_group(std::uint64_t wanted, double rebuild_from,
                                         double& moved2) {
  // A group starts only if no particle can move more than half the skin
  // within it (twice the distance at the fastest speed now, plus 2 % of the
  // half skin), after a rebuild if needed (rebuilding at another step
  // changes no bit: the extra pairs add exact zeros).
  if (wanted <= 1) return wanted;
  const double half_skin = std::sqrt(rebuild_from);
  double v2 = 0.0;
  for (const Vec3& v : p_.velocity) v2 = std::max(v2, norm2(v));
  const double travel = 2.0 * static_cast<double>(wanted) * dt_ * std::sqrt(v2) + 0.02 * half_skin;
  if (std::sqrt(moved2) + travel <= half_skin) return wanted;
  bonds_.list_advanced();
  rebuild_pairs();
  moved2 = 0.0;
  return travel > half_skin ? 1 : wanted;
}

void Simulation::take_turn(PipelineStep& lv, const PipelineStep* ahead, PipelineGroup& g,
                           PhaseTimes* timing) {
  constexpr std::uint32_t kBlock = PairBlock::kSize;
  constexpr std::uint32_t kTurn = 16 * kBlock;  // pairs a step evaluates before the next one's turn
  const double from = timing != nullptr ? omp_get_wtime() : 0.0;
  // How far its pairs may go: all of them for the first step; for a later
  // one, the runs whose particles the step before has finished.
  std::uint32_t k_to = g.k_end;
  if (ahead != nullptr) {
    while (lv.allowed < g.np && g.reach[lv.allowed] < ahead->done) ++lv.allowed;
    k_to = g.off[lv.allowed];
  }
  if (k_to > lv.k + kTurn) k_to = lv.k + kTurn;
  // Whole blocks, but for the end of the list.
  if (k_to != g.k_end) k_to = lv.k + (k_to - lv.k) / kBlock * kBlock;
  if (k_to > lv.k || (k_to == g.k_end && !lv.stored)) sweep_level(lv, k_to, g);
  const double evaluated = timing != nullptr ? omp_get_wtime() : 0.0;
  // The particles whose sums are complete: below the current run, or all.
  std::uint32_t ready = lv.stored ? g.np : lv.run_i;
  if (!lv.started) ready = 0;
  if (ahead != nullptr) ready = std::min(ready, ahead->done);
  if (ready > lv.done) {
    const double moved2 =
        finish_particles(lv.done, ready, lv.what, g.x, p_.velocity.data(), spin_.data(), lv.step);
    lv.moved2 = std::max(lv.moved2, moved2);
    lv.done = ready;
  }
  if (timing != nullptr) {
    const double to = omp_get_wtime();
    timing->pairs += evaluated - from;
    timing->finish += to - evaluated;
  }
}

void Simulation::sweep_level(PipelineStep& lv, std::uint32_t k_to, PipelineGroup& g) {
  // The step's pairs [lv.k, k_to), in blocks, added to the sums in order.
  if (!lv.started) {
    load8(lv.si, g.sums[0]);
    lv.started = true;
  }
  while (lv.k < k_to) {
    const std::uint32_t k0 = lv.k;
    const std::uint32_t n_blk = std::min<std::uint32_t>(PairBlock::kSize, k_to - k0);
    lv.touching += sweep_block(
        g.law, g.data, k0, n_blk, k_to, g.sums_fetch, g.np, g.sums, lv.run_i, lv.si, g.blk,
        [&](std::uint32_t k) {
          lv.events.push_back({k, break_event(k, g.x, list_.second[k], lv.step, lv.time)});
        });
    lv.k = k0 + n_blk;
  }
  if (lv.k == g.k_end && !lv.stored) {
    store8(g.sums[lv.run_i], lv.si);
    lv.stored = true;
  }
}

void Simulation::end_group(const std::vector<PipelineStep>& levels, std::size_t nl,
                           double rebuild_from) {
  for (std::size_t l = 0; l < nl; ++l) {
    const PipelineStep& lv = levels[l];
    if (l + 1 < nl && lv.moved2 > rebuild_from) {
      throw SimulationError(fmt::format(
          "step {}: a particle moved more than half the skin within a group of {} steps run at "
          "once (run.steps_at_once = 1 runs one step after the other)",
          lv.step, nl));
    }
    for (const auto& e : lv.events) breaks_.push_back(e.second);
    intact_ -= lv.events.size();
  }
}

}  // namespace cgdem
