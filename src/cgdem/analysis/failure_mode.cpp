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
        d.strain_bottom.push_back(strain[k]);
        d.magnitude.push_back(top - s);
        low = s;
        rising = false;
      }
    } else {
      if (s < low) {
        low = s;
        d.magnitude.back() = top - low;
        d.strain_bottom.back() = strain[k];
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

std::vector<DropEvent> drop_events(const StressDrops& d, std::span<const double> break_strains,
                                   double strain_end, double bin,
                                   std::span<const double> entropy_lo,
                                   std::span<const double> entropy_hi,
                                   std::span<const double> entropy_value) {
  std::vector<double> sorted(break_strains.begin(), break_strains.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> finite;
  for (double v : entropy_value) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  std::sort(finite.begin(), finite.end());
  const double median = finite.empty() ? std::nan("") : finite[finite.size() / 2];
  const double mean_rate = strain_end > 0 ? static_cast<double>(sorted.size()) / strain_end : 0.0;
  std::vector<DropEvent> out;
  for (std::size_t k = 0; k < d.strain.size(); ++k) {
    DropEvent ev;
    ev.strain = d.strain[k];
    ev.strain_bottom = k < d.strain_bottom.size() ? d.strain_bottom[k] : d.strain[k];
    ev.magnitude = d.magnitude[k];
    const double lo = ev.strain, hi = ev.strain_bottom + bin;
    ev.breaks = static_cast<std::size_t>(std::upper_bound(sorted.begin(), sorted.end(), hi) -
                                         std::lower_bound(sorted.begin(), sorted.end(), lo));
    ev.rate_ratio = mean_rate > 0 ? static_cast<double>(ev.breaks) / (hi - lo) / mean_rate : 0.0;
    ev.spike = ev.rate_ratio >= 2.0;
    ev.entropy = std::nan("");
    const double mid = 0.5 * (ev.strain + ev.strain_bottom);
    for (std::size_t w = 0; w < entropy_lo.size() && w < entropy_hi.size(); ++w) {
      if (mid >= entropy_lo[w] && mid < entropy_hi[w]) ev.entropy = entropy_value[w];
    }
    ev.entropy_dip = std::isfinite(ev.entropy) && std::isfinite(median) && ev.entropy < median;
    out.push_back(ev);
  }
  return out;
}

namespace {

/// The criteria as they are judged: add() records one and says whether it
/// is available and met.
struct Criteria {
  std::vector<Criterion>& list;
  bool add(std::string mode, std::string name, bool required, bool available, bool met,
           std::string detail) {
    list.push_back({std::move(mode), std::move(name), required, available, available && met,
                    std::move(detail)});
    return available && met;
  }
};

std::string dilatancy_text(const FailureEvidence& e) {
  return fmt::format("median phi_l changes by {:+.4f} (a sign from +-{:.4f})", e.phi_change,
                     e.phi_threshold);
}

/// Anti-crack: the thin layer and the jump (required), not dilatant (required),
/// intermittent drops and compaction (support).
int compaction_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  int required = 0;
  required += c.add("compaction_band", "thin damaged layer", true, e.has_anticrack, e.thin_layer,
                    e.anticrack_detail);
  required += c.add("compaction_band", "displacement jump across it", true, e.has_anticrack,
                    e.displacement_jump, "see the thin damaged layer");
  required += c.add("compaction_band", "not dilatant", true, e.has_dilatancy,
                    e.phi_change >= -e.phi_threshold, dilatancy_text(e));
  c.add("compaction_band", "intermittent stress drops", false, e.has_stress,
        e.recovered_drops >= r.intermittent_drops,
        fmt::format("{} drops of >= {:.0f} % of the peak, {} recovered (supports from {}); {} "
                    "with a burst of breaks, {} with an entropy dip",
                    e.stress_drops, 100 * r.drop_step, e.recovered_drops, r.intermittent_drops,
                    e.drops_with_spike, e.drops_with_entropy_dip));
  c.add("compaction_band", "compactant", false, e.has_dilatancy, e.phi_change > e.phi_threshold,
        dilatancy_text(e));
  return required;
}

std::string peak_text(const FailureEvidence& e, const FailureRule& r) {
  return fmt::format(
      "peak at strain {:.4f} of {:.4f}; within one peak strain after it the stress falls by "
      "{:.3f} of the peak (brittle from {:.2f}); by the end by {:.3f}",
      e.peak_strain, e.strain_end, e.early_drop, r.brittle_drop, e.post_peak_drop);
}

/// Shear band: a brittle peak (required) and dilatancy or diagonal damage (one required).
int shear_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  const bool stress_ok = e.has_stress && e.peak_stress > 0;
  int required = c.add("shear_band", "brittle peak", true, stress_ok && e.past_peak,
                       e.early_drop >= r.brittle_drop, peak_text(e, r));
  const bool dilatant = c.add("shear_band", "dilatant", false, e.has_dilatancy,
                              e.phi_change < -e.phi_threshold, dilatancy_text(e));
  const bool diagonal =
      c.add("shear_band", "diagonal damage correlation", false, e.has_correlation,
            e.correlation_strength >= r.min_strength && e.theta_peak_deg >= r.diagonal_lo_deg &&
                e.theta_peak_deg <= r.diagonal_hi_deg,
            fmt::format("theta_peak {:.1f} deg, strength {:.3f} (correlated from {:.2f}), "
                        "diagonal range [{:g}, {:g}] deg",
                        e.theta_peak_deg, e.correlation_strength, r.min_strength, r.diagonal_lo_deg,
                        r.diagonal_hi_deg));
  return required + int(dilatant || diagonal);
}

/// Ductile: a yield plateau past the peak (required); compaction and weak correlation support.
int ductile_signs(const FailureEvidence& e, const FailureRule& r, Criteria& c) {
  const bool stress_ok = e.has_stress && e.peak_stress > 0;
  const bool flat_end = e.modulus > 0 && e.end_slope < r.plateau_slope * e.modulus;
  const int required = c.add(
      "ductile", "yield plateau", true, stress_ok && e.past_peak && e.modulus > 0,
      e.early_drop < r.brittle_drop && flat_end,
      peak_text(e, r) + fmt::format("; end slope {:.3g} (flat below {:.2f} E = {:.3g})",
                                    e.end_slope, r.plateau_slope, r.plateau_slope * e.modulus));
  c.add("ductile", "compactant", false, e.has_dilatancy, e.phi_change > e.phi_threshold,
        dilatancy_text(e));
  c.add("ductile", "weak damage correlation", false, e.has_correlation,
        e.correlation_strength < r.min_strength,
        fmt::format("strength {:.3f} (correlated from {:.2f})", e.correlation_strength,
                    r.min_strength));
  return required;
}

}  // namespace

FailureModeResult classify_failure(const FailureEvidence& e, const FailureRule& r) {
  FailureModeResult out;
  Criteria c{out.criteria};
  out.score_compaction_band = compaction_signs(e, r, c);
  out.score_shear_band = shear_signs(e, r, c);
  out.score_ductile = ductile_signs(e, r, c);
  if (e.n_breaks < r.min_breaks) {
    out.reason = fmt::format("only {} breaks (needs {})", e.n_breaks, r.min_breaks);
    return out;
  }
  const auto support = [&](std::string_view mode) {
    std::string s;
    for (const Criterion& k : out.criteria) {
      if (k.mode == mode && !k.required && k.met) s += (s.empty() ? "" : ", ") + k.name;
    }
    return s.empty() ? std::string("none") : s;
  };
  if (out.score_compaction_band == 3) {
    out.mode = FailureMode::compaction_band;
    out.reason =
        "an anti-crack: a thin damaged layer with a displacement jump, not dilatant; "
        "supported by: " +
        support("compaction_band");
  } else if (out.score_shear_band == 2) {
    out.mode = FailureMode::shear_band;
    out.reason = "a brittle peak; with it: " + support("shear_band");
  } else if (out.score_ductile == 1) {
    out.mode = FailureMode::ductile;
    out.reason = "a yield plateau past the peak; supported by: " + support("ductile");
  } else {
    const bool hardening =
        e.has_stress && e.modulus > 0 && e.end_slope >= r.plateau_slope * e.modulus;
    out.reason = hardening ? "the stress still rises at the end and no thin layer localises the "
                             "damage (compaction hardening)"
                 : out.score_shear_band == 1 ? "a brittle peak without dilatancy or diagonal damage"
                                             : "no mode has its required signs";
  }
  return out;
}

}  // namespace cgdem::analysis
