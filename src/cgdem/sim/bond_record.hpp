#pragma once
/// \file bond_record.hpp
/// The bonds of a simulation, and who holds their state when. The record
/// (Bonds, in the engine's particle numbering, sorted by (i, j)) persists;
/// while the simulation steps, the pair list holds the working copy of each
/// listed bond's s_b and state, and the record is brought up to date from it
/// only when it is read, or before the list is rebuilt from it.

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "cgdem/law/griffith.hpp"
#include "cgdem/neighbor/pair_list.hpp"
#include "cgdem/state/bonds.hpp"

namespace cgdem {

class BondRecord {
 public:
  BondRecord() = default;
  /// The bonds of `n_particles` particles, each with its Griffith threshold.
  BondRecord(Bonds bonds, const Griffith& griffith, std::size_t n_particles)
      : bonds_(std::move(bonds)), threshold_(bonds_.size()) {
    for (std::size_t b = 0; b < bonds_.size(); ++b)
      threshold_[b] = griffith.threshold(bonds_[b].length);
    offset_ = bond_offsets(bonds_, n_particles);
  }

  /// The record, up to date with `list`.
  [[nodiscard]] const Bonds& read(const PairList& list) const noexcept {
    sync(list);
    return bonds_;
  }
  /// The record to edit (a checkpoint restored); the list takes the edits
  /// when it is next built from it (`edited()` until then).
  [[nodiscard]] Bonds& edit(const PairList& list) noexcept {
    sync(list);
    edited_ = true;
    return bonds_;
  }
  [[nodiscard]] bool edited() const noexcept { return edited_; }
  /// Steps have advanced the list's copy since the record was last brought up to date.
  void list_advanced() noexcept { stale_ = true; }

  /// `list` rebuilt from the record (brought up to date from the list it replaces first).
  void rebuild(PairList& list, const Particles& particles, const PairListOptions& options) {
    sync(list);
    build_pair_list(list, particles, bonds_, offset_, options, threshold_);
    edited_ = false;
  }

  [[nodiscard]] std::size_t size() const noexcept { return bonds_.size(); }
  /// Bond b's constants (its length and rest gap), which the list never changes.
  [[nodiscard]] const Bond& constants(std::size_t b) const noexcept { return bonds_[b]; }

 private:
  void sync(const PairList& list) const noexcept {
    if (!stale_) return;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::int32_t b = list.bond[k];
      if (b < 0) continue;
      Bond& bd = bonds_[static_cast<std::size_t>(b)];
      bd.s_b = list.s_b(k);
      bd.intact = list.bonded(k);
    }
    stale_ = false;
  }

  mutable Bonds bonds_;
  mutable bool stale_ = false;         // the list is newer than the record
  bool edited_ = false;                // the record is newer than the list
  std::vector<std::uint32_t> offset_;  // bonds of particle i as first: [offset_[i], offset_[i + 1])
  std::vector<double> threshold_;      // 2 G l / E_p per bond
};

}  // namespace cgdem
