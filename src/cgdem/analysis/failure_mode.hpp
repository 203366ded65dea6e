#pragma once
/// \file failure_mode.hpp
/// The failure mode of a run (docs/model.md section 7, item 7), by the
/// publication's definitions. Each mode has signs that it requires and signs
/// that support it; the evidence for every sign is printed.
///
///   compaction_band (anti-crack): requires a thin layer of z_0 where the
///       bonds break far more than elsewhere and a jump of the residual
///       vertical displacement across it (anticrack.hpp), and a sample that
///       does not dilate; supported by intermittent stress drops and by
///       overall compaction.
///   shear_band: requires a brittle peak (the stress falls by brittle_drop
///       of the peak within one peak strain after it) and either dilatancy or
///       damage correlated along diagonal planes.
///   ductile: requires a yield plateau: the run goes on past the peak, the
///       stress falls by less than brittle_drop within one peak strain after
///       it, and the end of the curve is flat (slope below plateau_slope E);
///       supported by compaction and by weak damage correlation.
///
/// The modes are tried in that order; the first whose required signs all
/// hold is the mode. A curve that still hardens at the end with no layer is
/// `undetermined`, and so is a brittle peak without a band's signs. A sign
/// whose evidence is missing does not hold and is reported as unavailable.
/// With fewer than min_breaks breaks the mode is undetermined outright.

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
  std::vector<double> strain;         ///< strain at the top of each drop
  std::vector<double> strain_bottom;  ///< strain of the minimum that follows it
  std::vector<double> magnitude;      ///< its size (max - following min), in the input's unit
};

[[nodiscard]] StressDrops find_stress_drops(std::span<const double> strain,
                                            std::span<const double> stress, double h);

/// A stress drop with the breaks and the configuration entropy around it.
struct DropEvent {
  double strain = 0.0, strain_bottom = 0.0, magnitude = 0.0;
  std::size_t breaks = 0;    ///< breaks from the top of the drop to one bin past its bottom
  double rate_ratio = 0.0;   ///< their rate over the run's mean rate of breaks
  double entropy = 0.0;      ///< S of the entropy window holding the drop (NaN: none)
  bool spike = false;        ///< rate_ratio >= 2
  bool entropy_dip = false;  ///< entropy below the median of the windows
};

/// The drops of `d` with their bursts. `break_strains` any order; `bin` the
/// strain step of the activity; `entropy_strain_lo/hi/value` the windows of
/// the configuration entropy (NaN values are skipped).
[[nodiscard]] std::vector<DropEvent> drop_events(const StressDrops& d,
                                                 std::span<const double> break_strains,
                                                 double strain_end, double bin,
                                                 std::span<const double> entropy_strain_lo,
                                                 std::span<const double> entropy_strain_hi,
                                                 std::span<const double> entropy_value);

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
  double early_drop = 0.0;  ///< fall within one peak strain after the peak, over the peak
  double modulus = 0.0;     ///< E (same stress unit as peak_stress)
  double end_slope = 0.0;   ///< secant slope over the last quarter of the curve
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
  // the anti-crack detector (anticrack.hpp)
  bool has_anticrack = false;  ///< the detector ran (enough breaks, snapshots)
  bool thin_layer = false;
  bool displacement_jump = false;
  std::string anticrack_detail;
  // drops that come with a burst of breaks
  std::size_t drops_with_spike = 0;
  std::size_t drops_with_entropy_dip = 0;
};

/// The thresholds of the rule (see the file comment).
struct FailureRule {
  std::size_t min_breaks = 50;
  double brittle_drop = 0.30;   ///< of the peak, within one peak strain after it
  double plateau_slope = 0.25;  ///< of E
  std::size_t intermittent_drops = 3;
  double drop_step = 0.05;  ///< h / sigma_p
  double diagonal_lo_deg = 25, diagonal_hi_deg = 65;
  double horizontal_lo_deg = 70;
  double min_strength = 0.15;
};

/// One sign of one mode.
struct Criterion {
  std::string mode;
  std::string name;
  bool required = false;  ///< the mode needs it (else it supports the call)
  bool available = false;
  bool met = false;
  std::string detail;  ///< the numbers and the threshold, for the user
};

struct FailureModeResult {
  FailureMode mode = FailureMode::undetermined;
  // The required signs that hold: of 3 (compaction_band), 2 (shear_band), 1 (ductile).
  int score_shear_band = 0;
  int score_ductile = 0;
  int score_compaction_band = 0;
  std::vector<Criterion> criteria;
  std::string reason;
};

[[nodiscard]] FailureModeResult classify_failure(const FailureEvidence& evidence,
                                                 const FailureRule& rule = {});

}  // namespace cgdem::analysis
