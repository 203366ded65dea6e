#include "cgdem/analysis/failure_mode.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cgdem::analysis {

std::string_view failure_mode_name(FailureMode m) {
  switch (m) {
    case FailureMode::shear_band:
      return "shear_band";
    case FailureMode::ductile:
      return "ductile";
    case FailureMode::compaction_band:
      return "compaction_band";
    case FailureMode::undetermined:
      return "undetermined";
  }
  return "undetermined";
}

StressDrops find_stress_drops(std::span<const double> strain, std::span<const double> stress,
                              double h) {
  StressDrops d;
  const std::size_t n = std::min(strain.size(), stress.size());
  if (n == 0 || !(h > 0)) return d;
  bool rising = true;  // looking for a drop from the running maximum
  double top = stress[0], top_strain = strain[0], low = stress[0];
  for (std::size_t k = 1; k < n; ++k) {
    const double s = stress[k];
    if (rising) {
      if (s > top) {
        top = s;
        top_strain = strain[k];
      } else if (s <= top - h) {
        ++d.drops;
        d.strain.push_back(top_strain);
        d.magnitude.push_back(top - s);
        low = s;
        rising = false;
      }
    } else {
      if (s < low) {
        low = s;
        d.magnitude.back() = top - low;
      } else if (s >= low + h) {
        ++d.recovered;
        rising = true;
        top = s;
        top_strain = strain[k];
      }
    }
  }
  return d;
}

namespace {

/// The criteria as they are judged: add() records one and says whether it
/// is available and met.
struct Criteria {
  std::vector<Criterion>& list;
  bool add(std::string mode, std::string name, bool available, bool met, std::string detail) {
    list.push_back(
        {std::move(mode), std::move(name), available, available && met, std::move(detail)});
    return available && met;
  }
};

/// One family of signs: whether it speaks for each mode.
struct Signs {
  bool shear_band = false, compaction_band = false, ductile = false;
};

/// The stress curve: a brittle peak, intermittent drops, a plateau.
Signs stress_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  const bool stress_ok = e.has_stress && e.peak_stress > 0;
  Signs s;
  s.shear_band = c.add(
      "shear_band", "brittle peak", stress_ok && e.past_peak, e.post_peak_drop >= r.brittle_drop,
      fmt::format("post-peak drop {:.3f} (needs >= {:.2f}); peak at strain {:.4f} of {:.4f}",
                  e.post_peak_drop, r.brittle_drop, e.peak_strain, e.strain_end));
  s.compaction_band = c.add(
      "compaction_band", "intermittent stress drops", stress_ok,
      e.recovered_drops >= r.intermittent_drops,
      fmt::format("{} drops of >= {:.0f} % of the peak, {} followed by a recovery (needs >= {})",
                  e.stress_drops, 100 * r.drop_step, e.recovered_drops, r.intermittent_drops));
  const bool flat_end = e.modulus > 0 && e.end_slope < r.plateau_slope * e.modulus;
  s.ductile = c.add(
      "ductile", "plateau", stress_ok && (e.past_peak || flat_end),
      e.post_peak_drop < r.plateau_drop && e.recovered_drops < r.intermittent_drops && flat_end,
      fmt::format("post-peak drop {:.3f} (needs < {:.2f}), {} recovered drops (needs < {}), end "
                  "slope {:.3g} (needs < {:.2f} E = {:.3g})",
                  e.post_peak_drop, r.plateau_drop, e.recovered_drops, r.intermittent_drops,
                  e.end_slope, r.plateau_slope, r.plateau_slope * e.modulus));
  return s;
}

/// The damage correlation: diagonal, horizontal, or weak.
Signs correlation_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  const std::string corr =
      fmt::format("theta_peak {:.1f} deg, strength {:.3f} (correlated from {:.2f})",
                  e.theta_peak_deg, e.correlation_strength, r.min_strength);
  const bool strong = e.correlation_strength >= r.min_strength;
  Signs s;
  s.shear_band = c.add(
      "shear_band", "diagonal damage correlation", e.has_correlation,
      strong && e.theta_peak_deg >= r.diagonal_lo_deg && e.theta_peak_deg <= r.diagonal_hi_deg,
      corr +
          fmt::format(", diagonal range [{:g}, {:g}] deg", r.diagonal_lo_deg, r.diagonal_hi_deg));
  s.compaction_band =
      c.add("compaction_band", "horizontal damage correlation", e.has_correlation,
            strong && e.theta_peak_deg >= r.horizontal_lo_deg,
            corr + fmt::format(", horizontal range [{:g}, 90] deg", r.horizontal_lo_deg));
  s.ductile = c.add("ductile", "weak damage correlation", e.has_correlation, !strong, corr);
  return s;
}

/// The volume and the spread of the damage: dilatant, compactant, diffuse.
Signs volume_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  const std::string dil = fmt::format("median phi_l changes by {:+.4f} (a sign from +-{:.4f})",
                                      e.phi_change, e.phi_threshold);
  Signs s;
  s.shear_band =
      c.add("shear_band", "dilatant", e.has_dilatancy, e.phi_change < -e.phi_threshold, dil);
  s.compaction_band =
      c.add("compaction_band", "compactant", e.has_dilatancy, e.phi_change > e.phi_threshold, dil);
  s.ductile =
      c.add("ductile", "diffuse damage", e.has_entropy, e.entropy_min >= r.diffuse_entropy,
            fmt::format("entropy_min {:.3f} (needs >= {:.2f})", e.entropy_min, r.diffuse_entropy));
  return s;
}

/// The mode with at least two of its three signs and more than the others, if any.
void decide(FailureModeResult& out) {
  const int scores[3] = {out.score_shear_band, out.score_ductile, out.score_compaction_band};
  const FailureMode modes[3] = {FailureMode::shear_band, FailureMode::ductile,
                                FailureMode::compaction_band};
  const int best = *std::max_element(scores, scores + 3);
  const int ties = static_cast<int>(std::count(scores, scores + 3, best));
  const std::string tally =
      fmt::format("signs held: shear_band {}/3, ductile {}/3, compaction_band {}/3", scores[0],
                  scores[1], scores[2]);
  if (best < 2) {
    out.reason = tally + "; no mode has 2 signs";
  } else if (ties > 1) {
    out.reason = tally + "; a tie";
  } else {
    for (int k = 0; k < 3; ++k) {
      if (scores[k] == best) out.mode = modes[k];
    }
    out.reason = tally;
  }
}

}  // namespace

FailureModeResult classify_failure(const FailureEvidence& e, const FailureRule& r) {
  FailureModeResult out;
  Criteria c{out.criteria};
  const Signs stress = stress_signs(e, r, c);
  const Signs correlation = correlation_signs(e, r, c);
  const Signs volume = volume_signs(e, r, c);
  out.score_shear_band =
      int(stress.shear_band) + int(correlation.shear_band) + int(volume.shear_band);
  out.score_compaction_band =
      int(stress.compaction_band) + int(correlation.compaction_band) + int(volume.compaction_band);
  out.score_ductile = int(stress.ductile) + int(correlation.ductile) + int(volume.ductile);
  if (e.n_breaks < r.min_breaks) {
    out.mode = FailureMode::undetermined;
    out.reason = fmt::format("only {} breaks (needs {})", e.n_breaks, r.min_breaks);
    return out;
  }
  decide(out);
  return out;
}

}  // namespace cgdem::analysis
