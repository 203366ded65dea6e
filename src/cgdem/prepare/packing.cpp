#include "cgdem/prepare/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "cgdem/core/error.hpp"
#include "cgdem/core/rng.hpp"
#include "cgdem/core/vec3.hpp"
#include "cgdem/neighbor/cell_grid.hpp"

namespace cgdem {

std::size_t particles_for(const PackingBox& box, double phi, double polydispersity) {
  const double volume = box.lx * box.ly * box.lz;
  const double bead = std::numbers::pi / 6.0 * (1.0 + 3.0 * polydispersity * polydispersity);
  return static_cast<std::size_t>(std::llround(phi * volume / bead));
}

namespace {

/// Diameters are redrawn beyond this many standard deviations from the mean
/// (symmetric, so the mean stays 1), and never below kMinDiameter.
constexpr double kTruncationSigmas = 5.0;
constexpr double kMinDiameter = 0.1;

/// The packing fraction at which growth starts from the random points. Low
/// enough that the first relaxation is easy, high enough not to waste sweeps.
constexpr double kStartPhi = 0.25;

/// Target edge of the stratification cells (in D), see stratified_positions().
constexpr double kStrataEdge = 2.0;

/// Verlet skin of the pair list (in D).
constexpr double kSkin = 0.3;

/// Growth stops being adaptive below this relative growth step: the target
/// is considered unreachable (the packing has jammed).
constexpr double kMinGrowth = 1e-7;

/// Growth schedule (see grow_packing): first and largest relative growth
/// step of the diameters; overlap to relax to between steps and the most
/// sweeps spent on it; over-relaxation factors of the growth and the final
/// sweeps, and how many final sweeps use the latter. Tuned on the default box
/// (phi 0.35 to 0.62): larger step overlaps or factors gain little, smaller
/// ones cost many more sweeps; Z barely depends on the schedule (0.58: 7.16 to
/// 7.18 over 10x slower growth), but exact projections raise it at low phi.
constexpr double kFirstGrowth = 0.02;
constexpr double kMaxGrowth = 0.05;
constexpr double kStepOverlap = 0.03;
constexpr int kStepSweeps = 30;
constexpr double kGrowthOmega = 1.6;
/// Exact projections (the expanding protocols): each relaxed pair ends touching, as
/// in Jodrey-Tory; the pairs stay clustered, which raises Z at low phi. A
/// growth step that needs more than kExactSweeps sweeps (near jamming, where
/// exact projections converge slowly) goes on over-relaxed.
constexpr double kExactOmega = 1.0;
constexpr int kExactSweeps = 8;
constexpr double kFinalOmega = 1.9;
constexpr long kFinalSorSweeps = 5000;

/// Largest number of sweeps of the growth and of the final relaxation
/// (deterministic limits, so that an unreachable target fails the same way on
/// every machine; the default box needs ~1,000 and ~300 at phi = 0.60).
constexpr long kMaxGrowthSweeps = 100'000;
constexpr long kMaxFinalSweeps = 20'000;
/// inflate_expand: the most sweeps of the relaxation after the inflation
/// before it counts as jammed (phi (1 + x) = 0.608 needs ~130; at 0.613 it
/// does not converge). Beyond, the growth of compress_expand takes over.
constexpr long kInflateSweeps = 400;

/// A candidate pair of the Verlet list: j's image is at r_j + (sx, sy, 0);
/// h = (D_i + D_j)/2 is the contact distance at full size.
struct Pair {
  std::uint32_t i;
  std::uint32_t j;
  double sx;
  double sy;
  double h;
};

/// The growing packing: positions, full-size diameters, the scale s of all
/// diameters, and a Verlet list with its validity bookkeeping.
struct Growth {
  PackingBox box;
  std::vector<Vec3> r;
  std::vector<double> d;  ///< full-size diameters D_i (the bead has s D_i now)
  double d_max = 0.0;
  double s = 0.0;

  std::vector<Pair> pairs;
  std::vector<Vec3> r_built;  ///< positions when the list was built
  double s_built = 0.0;
  long sweeps = 0;
  long builds = 0;

  void wrap(Vec3& p) const {
    const double hx = 0.5 * box.lx;
    const double hy = 0.5 * box.ly;
    p.x -= box.lx * std::floor((p.x + hx) / box.lx);
    p.y -= box.ly * std::floor((p.y + hy) / box.ly);
    if (p.x >= hx) p.x -= box.lx;
    if (p.y >= hy) p.y -= box.ly;
  }

  /// Builds the list of pairs closer than s h + skin, with a cell grid
  /// periodic in x and y (minimum image). Positions are wrapped first.
  void build() {
    ++builds;
    for (auto& p : r) wrap(p);
    const double cut_max = s * d_max + kSkin;
    const auto cells_along = [&](double l) {
      return std::max(1, static_cast<int>(std::floor(l / cut_max)));
    };
    const int nx = cells_along(box.lx);
    const int ny = cells_along(box.ly);
    const int nz = cells_along(box.lz);
    const double cx = box.lx / nx;
    const double cy = box.ly / ny;
    const double cz = box.lz / nz;
    const std::size_t n = r.size();
    CellGrid grid(nx, ny, nz, true, true);
    std::vector<std::int32_t> cell_of(n);
    const auto clampi = [](int v, int hi) { return std::min(std::max(v, 0), hi - 1); };
    for (std::size_t i = 0; i < n; ++i) {
      const int ix = clampi(static_cast<int>(std::floor((r[i].x + 0.5 * box.lx) / cx)), nx);
      const int iy = clampi(static_cast<int>(std::floor((r[i].y + 0.5 * box.ly) / cy)), ny);
      const int iz = clampi(static_cast<int>(std::floor(r[i].z / cz)), nz);
      cell_of[i] = grid.index(ix, iy, iz);
    }
    grid.bin(std::move(cell_of));
    pairs.clear();
    const double hx = 0.5 * box.lx;
    const double hy = 0.5 * box.ly;
    for (std::uint32_t i = 0; i < n; ++i) {
      grid.for_each_near(i, [&](std::uint32_t j) {
        if (j <= i) return;
        double ddx = r[i].x - r[j].x;
        double ddy = r[i].y - r[j].y;
        const double ddz = r[i].z - r[j].z;
        double sx = 0.0;
        double sy = 0.0;
        if (ddx > hx)
          sx = box.lx;
        else if (ddx < -hx)
          sx = -box.lx;
        if (ddy > hy)
          sy = box.ly;
        else if (ddy < -hy)
          sy = -box.ly;
        ddx -= sx;
        ddy -= sy;
        const double h = 0.5 * (d[i] + d[j]);
        const double cut = s * h + kSkin;
        if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) {
          // (sx, sy) is subtracted from r_i - r_j: j's image sits at r_j + (sx, sy).
          pairs.push_back({i, j, sx, sy, h});
        }
      });
    }
    r_built = r;
    s_built = s;
  }

  /// Rebuilds the list when a pair missing from it could now overlap:
  /// 2 max|dr| + (s - s_built) D_max must stay below the skin.
  void ensure_list() {
    double max_dr2 = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i)
      max_dr2 = std::max(max_dr2, norm2(r[i] - r_built[i]));
    if (2.0 * std::sqrt(max_dr2) + (s - s_built) * d_max >= kSkin) build();
  }

  /// Keeps every centre at least its radius s D_i / 2 from the walls z = 0, lz.
  void apply_walls() {
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double a = 0.5 * s * d[i];
      if (r[i].z < a) r[i].z = a;
      if (r[i].z > box.lz - a) r[i].z = box.lz - a;
    }
  }

  /// One Gauss-Seidel sweep of pairwise projections: each overlapping pair is
  /// moved apart along its line of centres, each bead by omega/2 of the
  /// overlap; then the wall constraint. The sweep runs forwards or backwards
  /// through the list (alternate to avoid a preferred direction). Returns the
  /// largest overlap met (before its correction).
  double sweep(double omega, bool backwards) {
    ensure_list();
    ++sweeps;
    double max_overlap = 0.0;
    const std::size_t np = pairs.size();
    for (std::size_t k = 0; k < np; ++k) {
      const Pair& p = pairs[backwards ? np - 1 - k : k];
      Vec3& ri = r[p.i];
      Vec3& rj = r[p.j];
      Vec3 dr{ri.x - rj.x - p.sx, ri.y - rj.y - p.sy, ri.z - rj.z};
      const double sigma = s * p.h;
      const double r2 = norm2(dr);
      if (r2 >= sigma * sigma) continue;
      double dist = std::sqrt(r2);
      const double overlap = sigma - dist;
      if (dist < 1e-12) {  // coincident centres: any direction will do, take z
        dr = {0.0, 0.0, 1.0};
        dist = 1.0;
      }
      max_overlap = std::max(max_overlap, overlap);
      const Vec3 move = dr * (0.5 * omega * overlap / dist);
      ri += move;
      rj -= move;
    }
    apply_walls();
    return max_overlap;
  }

  /// The largest overlap between two beads now (nothing moves).
  double max_overlap() {
    ensure_list();
    double m = 0.0;
    for (const Pair& p : pairs) {
      const Vec3 dr{r[p.i].x - r[p.j].x - p.sx, r[p.i].y - r[p.j].y - p.sy, r[p.i].z - r[p.j].z};
      const double sigma = s * p.h;
      const double r2 = norm2(dr);
      if (r2 < sigma * sigma) m = std::max(m, sigma - std::sqrt(r2));
    }
    return m;
  }
};

/// Draws one diameter: Gaussian of mean 1 and std `sigma`, redrawn beyond
/// kTruncationSigmas standard deviations or below kMinDiameter.
double draw_diameter(Rng& rng, double sigma) {
  for (;;) {
    const double x = rng.normal();
    if (std::abs(x) > kTruncationSigmas) continue;
    const double dia = 1.0 + sigma * x;
    if (dia >= kMinDiameter) return dia;
  }
}

/// Shuffles the points (Fisher-Yates), so that the creation order (ids)
/// carries no position.
void shuffle(Rng& rng, std::vector<Vec3>& pos) {
  for (std::size_t k = pos.size(); k > 1; --k) {
    const auto pick = static_cast<std::size_t>(rng.uniform() * static_cast<double>(k));
    std::swap(pos[k - 1], pos[std::min(pick, k - 1)]);
  }
}

/// Random starting points, stratified: the box is divided into cells of edge
/// about kStrataEdge; each gets floor(N/M) points and a random choice of
/// N mod M cells one more, uniformly placed inside. The number of beads in
/// any large region fluctuates far less than for independent points, but a
/// cell of m points holds only (m - 1)/m of their close pairs: about a fifth
/// fewer at phi = 0.35 (m ~ 5), which lowers Z there by ~6 %. The points are
/// then shuffled so that the creation order (ids) carries no position.
std::vector<Vec3> stratified_positions(Rng& rng, const PackingBox& box, std::size_t n) {
  const auto cells_along = [](double l) {
    return std::max(1, static_cast<int>(std::lround(l / kStrataEdge)));
  };
  const int nx = cells_along(box.lx);
  const int ny = cells_along(box.ly);
  const int nz = cells_along(box.lz);
  const std::size_t m = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<std::size_t> count(m, n / m);
  // A random subset of n mod m cells by a partial Fisher-Yates shuffle.
  std::vector<std::size_t> order(m);
  for (std::size_t c = 0; c < m; ++c) order[c] = c;
  const std::size_t extra = n % m;
  for (std::size_t k = 0; k < extra; ++k) {
    const auto pick = k + static_cast<std::size_t>(rng.uniform() * static_cast<double>(m - k));
    std::swap(order[k], order[std::min(pick, m - 1)]);
    ++count[order[k]];
  }
  const double cx = box.lx / nx;
  const double cy = box.ly / ny;
  const double cz = box.lz / nz;
  std::vector<Vec3> pos;
  pos.reserve(n);
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const std::size_t c = (static_cast<std::size_t>(iz) * ny + iy) * nx + ix;
        for (std::size_t k = 0; k < count[c]; ++k) {
          pos.push_back({-0.5 * box.lx + cx * (ix + rng.uniform()),
                         -0.5 * box.ly + cy * (iy + rng.uniform()), cz * (iz + rng.uniform())});
        }
      }
    }
  }
  shuffle(rng, pos);
  return pos;
}

/// Independent random starting points, uniform in the box. With a positive
/// `radius`, the points inside the cylinder of that radius about the box's
/// axis are exactly their expected number (the rest uniform outside it), so
/// that the cylinder cut from the packing holds the box's packing fraction;
/// the points are then shuffled so that the creation order (ids) carries no
/// position.
std::vector<Vec3> uniform_positions(Rng& rng, const PackingBox& box, std::size_t n, double radius) {
  const double disc = std::numbers::pi * radius * radius;
  const bool split = radius > 0.0 && disc < box.lx * box.ly;
  const auto inside_count = split ? static_cast<std::size_t>(std::llround(static_cast<double>(n) *
                                                                          disc / (box.lx * box.ly)))
                                  : n;
  std::vector<Vec3> pos(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool inside = k < inside_count;
    Vec3& p = pos[k];
    do {
      p.x = box.lx * (rng.uniform() - 0.5);
      p.y = box.ly * (rng.uniform() - 0.5);
    } while (split && (p.x * p.x + p.y * p.y < radius * radius) != inside);
    p.z = box.lz * rng.uniform();
  }
  if (split) shuffle(rng, pos);
  return pos;
}

/// The packing at the drawn diameters, wrapped into the box (for the
/// expanding protocols a uniform shrink from s_end, which only opens gaps).
Particles finish_growth(Growth& g) {
  Particles out;
  for (std::size_t i = 0; i < g.r.size(); ++i) {
    Vec3 p = g.r[i];
    g.wrap(p);
    out.add(static_cast<std::uint32_t>(i), p, g.d[i]);
  }
  return out;
}

void check_options(const PackingBox& box, const PackingOptions& options) {
  if (!(box.lx > 0.0 && box.ly > 0.0 && box.lz > 0.0)) {
    throw ConfigError("packing: the box sides must be positive");
  }
  if (!(options.phi > 0.0 && options.phi < 0.7)) {
    throw ConfigError(fmt::format("packing: phi = {} must lie in (0, 0.7)", options.phi));
  }
  if (!(options.polydispersity >= 0.0 && options.polydispersity <= 0.3)) {
    throw ConfigError("packing: the polydispersity must lie in [0, 0.3]");
  }
  if (options.protocol != PackingProtocol::grow &&
      !(options.expansion >= 0.0 && options.expansion <= 0.2)) {
    throw ConfigError("packing: the expansion must lie in [0, 0.2]");
  }
  if (!(options.overlap_tolerance > 0.0)) {
    throw ConfigError("packing: the overlap tolerance must be positive");
  }
}

using Clock = std::chrono::steady_clock;

/// One packing in the making: the points and their size, and the schedule
/// that relaxes or grows them (see grow_packing). A fresh Packer starts the
/// sweeps afresh, so that the same points give the same packing whatever was
/// tried on them before.
class Packer {
 public:
  Packer(Growth g, const PackingOptions& options, Clock::time_point t0)
      : g_(std::move(g)),
        options_(options),
        t0_(t0),
        expand_(options.protocol != PackingProtocol::grow),
        s_end_(expand_ ? std::cbrt(1.0 + options.expansion) : 1.0) {
    double volume = 0.0;
    for (double dia : g_.d) volume += std::numbers::pi / 6.0 * dia * dia * dia;
    phi_full_ = volume / (g_.box.lx * g_.box.ly * g_.box.lz);
  }

  /// Puts the beads at the size s (their diameters s D_i) and builds the pair list.
  void resize(double s) {
    g_.s = s;
    g_.build();
  }
  /// The size at which growth step by step starts: phi = kStartPhi.
  [[nodiscard]] double start_size() const {
    return std::min(s_end_, std::cbrt(kStartPhi / phi_full_));
  }
  [[nodiscard]] double end_size() const { return s_end_; }

  /// Relaxation at the current size until the largest overlap is within the
  /// tolerance (checked over all pairs, not only as met during a sweep), in
  /// at most max_sweeps sweeps. Strong over-relaxation converges fastest;
  /// should it ever cycle, plain projection (omega = 1) takes over.
  bool relax(long max_sweeps) {
    const double tol = options_.overlap_tolerance;
    for (long k = 0; k < max_sweeps; ++k) {
      sweep(k < kFinalSorSweeps ? kFinalOmega : 1.0);
      if (max_overlap_ <= tol) {
        max_overlap_ = g_.max_overlap();
        if (max_overlap_ <= tol) return true;
      }
      report(false);
    }
    return false;
  }

  /// One growth step's relaxation: sweeps until the overlaps are below
  /// kStepOverlap (at most kStepSweeps); the expanding protocols start each
  /// with exact projections. Returns the sweeps it took.
  int relax_step() {
    int k = 0;
    do {
      sweep(expand_ && k < kExactSweeps ? kExactOmega : kGrowthOmega);
      ++k;
    } while (max_overlap_ > kStepOverlap && k < kStepSweeps);
    report(false);
    return k;
  }

  /// Growth step by step to end_size(), then the final relaxation. The step
  /// adapts: it grows while a sweep or two suffice and shrinks when
  /// relaxation takes many, which slows the growth down as the packing nears
  /// the target (or jamming). Jammed beyond the drawn size, the expansion
  /// starts from there: relaxed at s = 1, the drawn diameters fit.
  void grow() {
    double growth = kFirstGrowth;
    for (;;) {
      const int k = relax_step();
      if (g_.s >= s_end_) break;
      if (k <= 2)
        growth = std::min(growth * 1.5, kMaxGrowth);
      else if (k >= kStepSweeps)
        growth *= 0.5;
      else if (k > 8)
        growth *= 0.8;
      if (g_.sweeps > kMaxGrowthSweeps || growth < kMinGrowth) {
        if (!(expand_ && g_.s > 1.0)) give_up();
        g_.s = 1.0;
        break;
      }
      g_.s = std::min(s_end_, g_.s * (1.0 + growth));
    }
    if (!relax(kMaxFinalSweeps + 1)) {
      if (!(expand_ && g_.s > 1.0)) give_up();
      g_.s = 1.0;
      if (!relax(kMaxFinalSweeps + 1)) give_up();
    }
  }

  /// The packing at the drawn size.
  Particles finish() {
    g_.s = 1.0;
    if (options_.progress) max_overlap_ = g_.max_overlap();  // only reported
    report(true);
    return finish_growth(g_);
  }

 private:
  void sweep(double omega) {
    max_overlap_ = g_.sweep(omega, backwards_);
    backwards_ = !backwards_;
  }
  [[nodiscard]] double phi_at(double s) const { return phi_full_ * s * s * s; }
  void report(bool force) {
    if (!options_.progress) return;
    const double t = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (!force && t - last_report_ < 0.5) return;
    last_report_ = t;
    options_.progress({phi_at(g_.s), max_overlap_, t});
  }
  [[noreturn]] void give_up() const {
    throw SimulationError(fmt::format(
        "packing: cannot reach phi = {:.4f}: stuck at {:.4f} with overlaps of {:.2e} D after {} "
        "sweeps (the packing has jammed; try a lower phi{})",
        phi_at(s_end_), phi_at(g_.s), max_overlap_, g_.sweeps,
        expand_ ? " or a smaller sample.expansion" : ""));
  }

  Growth g_;
  const PackingOptions& options_;
  Clock::time_point t0_;
  bool expand_;
  double s_end_;
  double phi_full_ = 0.0;
  bool backwards_ = false;
  double max_overlap_ = 0.0;
  double last_report_ = 0.0;
};

}  // namespace

Particles grow_packing(const PackingBox& box, const PackingOptions& options) {
  const auto t0 = Clock::now();
  check_options(box, options);
  const std::size_t n = particles_for(box, options.phi, options.polydispersity);
  if (n == 0) throw ConfigError("packing: the box holds no bead at this phi");
  if (n >= (std::size_t{1} << 31)) throw ConfigError("packing: too many beads");

  Rng rng(options.seed);
  Growth g;
  g.box = box;
  g.d.resize(n);
  for (auto& dia : g.d) dia = draw_diameter(rng, options.polydispersity);
  g.d_max = *std::max_element(g.d.begin(), g.d.end());
  if (box.lz < 1.5 * g.d_max || box.lx < 3.0 * g.d_max || box.ly < 3.0 * g.d_max) {
    throw ConfigError("packing: the box must be at least 3 D wide and 1.5 D high");
  }
  g.r = options.seeding == Seeding::uniform
            ? uniform_positions(rng, box, n, options.cylinder_radius)
            : stratified_positions(rng, box, n);

  // inflate_expand: the points inflated at once to the end size and relaxed
  // there. Should that jam, the same points are grown step by step instead,
  // as by compress_expand.
  if (options.protocol == PackingProtocol::inflate_expand) {
    Packer inflated(g, options, t0);
    inflated.resize(inflated.end_size());
    inflated.relax_step();
    if (inflated.relax(kInflateSweeps)) return inflated.finish();
  }
  Packer grown(std::move(g), options, t0);
  grown.resize(grown.start_size());
  grown.grow();
  return grown.finish();
}

}  // namespace cgdem
