#pragma once
/// \file failure_mode.hpp
/// The failure mode of a run (docs/model.md section 7, item 7), decided
/// automatically from three kinds of evidence for each mode:
///
/// | mode            | stress curve                 | damage correlation     | third sign |
/// |-----------------|------------------------------|------------------------|-----------------------|
/// | shear_band      | brittle: post-peak drop      | diagonal: theta_peak   | dilatant: median |
/// |                 | >= 0.30 after a clear peak   | in [25, 65] deg,       | phi_l falls | | | |
/// strength >= 0.15       |                       | | compaction_band | intermittent: >= 3 stress
/// | horizontal: theta_peak | compactant: median    | |                 | drops of >= 5 % sigma_p,
/// each| in [70, 90] deg,       | phi_l rises           | |                 | followed by a
/// recovery       | strength >= 0.15       |                       | | ductile         | plateau:
/// drop < 0.15, fewer  | weak: strength < 0.15  | diffuse damage:       | |                 | than
/// 3 drops, and the curve  |                        | entropy_min >= 0.9    | |                 |
/// flat at the end (slope over  |                        |                       | | | the last
/// quarter < 0.25 E)   |                        |                       |
///
/// Each mode scores the number of its signs that hold. The mode with the
/// highest score wins if that score is at least 2 and no other mode has it;
/// otherwise the mode is `undetermined`. A sign whose evidence is missing
/// (no snapshots, too few breaks, a partial run that has not yet passed its
/// peak) does not hold and is reported as unavailable. With fewer than
/// min_breaks breaks the mode is undetermined outright.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cgdem::analysis {

enum class FailureMode { shear_band, ductile, compaction_band, undetermined };

/// "shear_band", "ductile", "compaction_band", "undetermined".
[[nodiscard]] std::string_view failure_mode_name(FailureMode m);

/// Stress drops found by a hysteresis (zig-zag) scan with step h: a drop is a
/// fall of at least h from the running maximum; it is "recovered" when the
/// stress then rises at least h above the minimum that followed.
struct StressDrops {
  std::size_t drops = 0;
  std::size_t recovered = 0;
  std::vector<double> strain;     ///< strain at the top of each drop
  std::vector<double> magnitude;  ///< its size (max - following min), in the input's unit
};

[[nodiscard]] StressDrops find_stress_drops(std::span<const double> strain,
                                            std::span<const double> stress, double h);

/// The numbers the rule looks at (each with a flag saying whether it exists).
struct FailureEvidence {
  std::size_t n_breaks = 0;
  // stress curve
  bool has_stress = false;
  bool past_peak = false;  ///< the curve goes on after the peak (or the run ended normally)
  double peak_stress = 0.0;
  double peak_strain = 0.0;
  double strain_end = 0.0;
  double post_peak_drop = 0.0;
  double modulus = 0.0;    ///< E (same stress unit as peak_stress)
  double end_slope = 0.0;  ///< secant slope over the last quarter of the curve
  std::size_t stress_drops = 0;
  std::size_t recovered_drops = 0;
  // correlation
  bool has_correlation = false;
  double theta_peak_deg = 0.0;
  double correlation_strength = 0.0;
  // dilatancy
  bool has_dilatancy = false;
  double phi_change = 0.0;  ///< change of the median phi_l over the snapshots
  double phi_threshold = 0.003;
  // entropy
  bool has_entropy = false;
  double entropy_min = 0.0;
};

/// The thresholds of the rule (see the file comment).
struct FailureRule {
  std::size_t min_breaks = 50;
  double brittle_drop = 0.30;
  double plateau_drop = 0.15;
  double plateau_slope = 0.25;  ///< of E
  std::size_t intermittent_drops = 3;
  double drop_step = 0.05;  ///< h / sigma_p
  double diagonal_lo_deg = 25, diagonal_hi_deg = 65;
  double horizontal_lo_deg = 70;
  double min_strength = 0.15;
  double diffuse_entropy = 0.9;
};

/// One sign of one mode.
struct Criterion {
  std::string mode;
  std::string name;
  bool available = false;
  bool met = false;
  std::string detail;  ///< the numbers and the threshold, for the user
};

struct FailureModeResult {
  FailureMode mode = FailureMode::undetermined;
  int score_shear_band = 0;
  int score_ductile = 0;
  int score_compaction_band = 0;
  std::vector<Criterion> criteria;
  std::string reason;
};

[[nodiscard]] FailureModeResult classify_failure(const FailureEvidence& evidence,
                                                 const FailureRule& rule = {});

}  // namespace cgdem::analysis
