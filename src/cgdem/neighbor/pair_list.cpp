#include "cgdem/neighbor/pair_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgdem/neighbor/cell_grid.hpp"

namespace cgdem {

std::vector<std::uint32_t> bond_offsets(const Bonds& bonds, std::size_t n) {
  std::vector<std::uint32_t> off(n + 1, 0);
  for (const auto& b : bonds) ++off[b.i + 1];
  for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  return off;
}

double max_displacement2(const PairList& list, const Particles& p) {
  double m = 0.0;
  const std::size_t n = p.size();
  const Vec3* x = p.position.data();
  const Vec3* x0 = list.reference.data();
#pragma omp parallel for schedule(static) reduction(max : m)
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, norm2(x[i] - x0[i]));
  return m;
}

namespace {

/// The particles binned into cubic cells of side >= `range`, over the box
/// of the particles clamped to the domain (a particle outside it lands in
/// the nearest boundary cell).
CellGrid bin_particles(const Particles& p, double range, const Vec3& dom_lo, const Vec3& dom_hi) {
  const std::size_t n = p.size();
  Vec3 hi{-1e300, -1e300, -1e300};
  Vec3 lo{1e300, 1e300, 1e300};
  for (const auto& r : p.position) {
    lo = {std::min(lo.x, r.x), std::min(lo.y, r.y), std::min(lo.z, r.z)};
    hi = {std::max(hi.x, r.x), std::max(hi.y, r.y), std::max(hi.z, r.z)};
  }
  lo = {std::max(lo.x, dom_lo.x), std::max(lo.y, dom_lo.y), std::max(lo.z, dom_lo.z)};
  hi = {std::min(hi.x, dom_hi.x), std::min(hi.y, dom_hi.y), std::min(hi.z, dom_hi.z)};
  hi = {std::max(hi.x, lo.x), std::max(hi.y, lo.y), std::max(hi.z, lo.z)};
  // Cells of at least the range; larger where the particles spread so far
  // (an imported outlier, a huge box) that the grid would hold far more
  // cells than particles: the cell count stays bounded by the particles.
  const double max_cells = 4.0 * static_cast<double>(n) + 1e6;
  double size = range;
  const auto count = [&](double a, double b) { return std::floor((b - a) / size) + 1.0; };
  while (!(count(lo.x, hi.x) * count(lo.y, hi.y) * count(lo.z, hi.z) <= max_cells)) size *= 2.0;
  const double inv_size = 1.0 / size;
  auto cells = [&](double a, double b) {
    return std::max(1, static_cast<int>(std::floor((b - a) * inv_size)) + 1);
  };
  CellGrid grid(cells(lo.x, hi.x), cells(lo.y, hi.y), cells(lo.z, hi.z));
  grid.bin(p.position, lo, inv_size);
  return grid;
}

/// Both in the same clamped layer: they move rigidly together, so the pair
/// never changes and never needs evaluating.
bool both_clamped(const Particles& p, std::uint32_t i, std::uint32_t j) {
  return p.family[i] != Family::free && p.family[i] == p.family[j];
}

/// The pairs of the particles [begin, end) as first partner, found by one thread.
struct ListChunk {
  std::vector<std::uint32_t> second;
  std::vector<std::int32_t> bond;
  std::vector<Vec3> s_c;
  std::vector<std::uint32_t> count;  // per i of the chunk
};

/// What the search of one particle's pairs reads.
struct ListSearch {
  const Particles& p;
  const Bonds& bonds;
  std::span<const std::uint32_t> bond_offset;
  const PairListOptions& opt;
  const CellGrid& grid;
  const PairList& old;  // the list being replaced (its s_c carries over)
  bool has_old;
};

/// The pairs (i, j > i) of particle i into `ch`, in ascending j: its
/// neighbours within the skin merged with its intact bonds, each with the
/// contact history of the old list. `cand` is scratch.
void add_pairs_of(std::uint32_t i, const ListSearch& in, std::vector<std::uint32_t>& cand,
                  ListChunk& ch) {
  const Particles& p = in.p;
  const Bonds& bonds = in.bonds;
  const PairListOptions& opt = in.opt;
  cand.clear();
  const Vec3& ri = p.position[i];
  in.grid.for_each_near(i, [&](std::uint32_t j) {
    if (j <= i) return;
    if (opt.skip_clamped_pairs && both_clamped(p, i, j)) return;
    const double reach = 0.5 * (p.diameter[i] + p.diameter[j]) + opt.skin;
    if (norm2(ri - p.position[j]) < reach * reach) cand.push_back(j);
  });
  std::sort(cand.begin(), cand.end());
  // Merge the neighbours with the intact bonds of i (sorted by j), and
  // carry the contact history over from the old list (sorted by j).
  std::uint32_t kb = in.bond_offset[i];
  const std::uint32_t kb_end = in.bond_offset[i + 1];
  std::uint32_t ko = in.has_old ? in.old.offset[i] : 0;
  const std::uint32_t ko_end = in.has_old ? in.old.offset[i + 1] : 0;
  std::size_t kc = 0;
  auto skip_bond = [&](std::uint32_t k) {
    return !bonds[k].intact || (opt.skip_clamped_pairs && both_clamped(p, i, bonds[k].j));
  };
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  while (kb < kb_end && skip_bond(kb)) ++kb;
  std::uint32_t count = 0;
  while (kc < cand.size() || kb < kb_end) {
    const std::uint32_t jc = kc < cand.size() ? cand[kc] : kNone;
    const std::uint32_t jb = kb < kb_end ? bonds[kb].j : kNone;
    const std::uint32_t j = std::min(jc, jb);
    std::int32_t bond_index = -1;
    if (jb == j) {
      bond_index = static_cast<std::int32_t>(kb);
      ++kb;
      while (kb < kb_end && skip_bond(kb)) ++kb;
    }
    if (jc == j) ++kc;
    while (ko < ko_end && in.old.second[ko] < j) ++ko;
    const Vec3 s = (ko < ko_end && in.old.second[ko] == j) ? in.old.s_c(ko) : Vec3{};
    ch.second.push_back(j);
    ch.bond.push_back(bond_index);
    ch.s_c.push_back(s);
    ++count;
  }
  ch.count.push_back(count);
}

/// The chunks concatenated in thread order (the list is the same for any
/// number of threads), with every column filled from where it comes.
PairList assemble(const std::vector<ListChunk>& chunks, const Particles& p, const Bonds& bonds,
                  std::span<const double> bond_threshold) {
  const std::size_t n = p.size();
  PairList next;
  next.offset.assign(n + 1, 0);
  std::size_t total = 0;
  for (const auto& ch : chunks) total += ch.second.size();
  next.first.reserve(total);
  next.second.reserve(total);
  next.bond.reserve(total);
  // Every column starts at zero; then each quantity from where it comes.
  for_each_column([total](auto, std::vector<double>& c) { c.assign(total, 0.0); }, next);
  std::size_t i = 0;
  std::size_t k = 0;
  for (const auto& ch : chunks) {
    for (std::uint32_t c : ch.count) {
      next.offset[i + 1] = next.offset[i] + c;
      for (std::uint32_t q = 0; q < c; ++q) next.first.push_back(static_cast<std::uint32_t>(i));
      ++i;
    }
    next.second.insert(next.second.end(), ch.second.begin(), ch.second.end());
    next.bond.insert(next.bond.end(), ch.bond.begin(), ch.bond.end());
    for (const Vec3& sc : ch.s_c) next.set_s_c(k++, sc);
  }
  for (std::size_t q = 0; q < total; ++q) {
    next.contact_distance[q] = 0.5 * (p.diameter[next.first[q]] + p.diameter[next.second[q]]);
  }
  next.threshold.assign(total, kNoBond);
  for (std::size_t q = 0; q < total; ++q) {
    if (next.bond[q] < 0) continue;
    const auto b = static_cast<std::size_t>(next.bond[q]);
    // Only intact bonds are listed.
    next.threshold[q] = bond_threshold.empty() ? 0.0 : bond_threshold[b];
    next.rest_gap[q] = bonds[b].rest_gap;
    next.sb_x[q] = bonds[b].s_b.x;
    next.sb_y[q] = bonds[b].s_b.y;
    next.sb_z[q] = bonds[b].s_b.z;
  }
  next.reference = p.position;
  return next;
}

}  // namespace

void build_pair_list(PairList& list, const Particles& p, const Bonds& bonds,
                     std::span<const std::uint32_t> bond_offset, const PairListOptions& opt,
                     std::span<const double> bond_threshold) {
  const std::size_t n = p.size();
  double dmax = 0.0;
  for (double d : p.diameter) dmax = std::max(dmax, d);
  const CellGrid grid = bin_particles(p, dmax + opt.skin, opt.domain_lo, opt.domain_hi);
  const ListSearch search{p, bonds, bond_offset, opt, grid, list, list.offset.size() == n + 1};
  const int nthreads = omp_get_max_threads();
  std::vector<ListChunk> chunks(static_cast<std::size_t>(nthreads));
#pragma omp parallel num_threads(nthreads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    ListChunk& ch = chunks[t];
    std::vector<std::uint32_t> cand;
    for (std::size_t i = n * t / nt; i < n * (t + 1) / nt; ++i)
      add_pairs_of(static_cast<std::uint32_t>(i), search, cand, ch);
  }
  PairList next = assemble(chunks, p, bonds, bond_threshold);
  next.skin = opt.skin;
  next.builds = list.builds + 1;
  list = std::move(next);
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const Particles& p,
                                                                       const Bonds& bonds,
                                                                       const PairListOptions& opt) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      if (opt.skip_clamped_pairs && both_clamped(p, i, j)) continue;
      const double reach = 0.5 * (p.diameter[i] + p.diameter[j]) + opt.skin;
      if (norm2(p.position[i] - p.position[j]) < reach * reach) out.emplace_back(i, j);
    }
  }
  for (const auto& b : bonds) {
    if (b.intact && !(opt.skip_clamped_pairs && both_clamped(p, b.i, b.j)))
      out.emplace_back(b.i, b.j);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace cgdem
