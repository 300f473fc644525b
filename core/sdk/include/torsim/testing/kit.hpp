// The test kit's common machinery: named checks, a report of every finding
// (expected, actual, tolerance, the output and the state), and the seed.
//
// A kit for a kind (model_checks.hpp, integrator_checks.hpp, or one you
// write for a new kind) runs a list of named checks over many states and
// records each violation in a Report instead of stopping at the first one:
//
//   Report rep("torsion model", options);
//   if (rep.wants("passivity", claims.passive, "the model does not claim passivity"))
//     for (const Probe& p : probes) rep.at_least("passivity", "dissipation", 0.0, r.dissipation,
//                                                 tol, [&] { return p.where; });
//   return rep.result();   // a ::testing::AssertionResult
//
// KitOptions::only runs the named checks alone (and runs them even where
// the model's claims would skip them); KitOptions::require runs the named
// checks whatever the claims say, beside the others (hold a model to
// passivity that claims `.passive = false`); on success the kit prints what
// it checked and skipped (KitOptions::print); TORSIM_KIT_SEED in the environment
// replaces the default seed, and every failure prints the seed it used.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace torsim::testing {

/// The default seed: TORSIM_KIT_SEED from the environment, else 1.
inline unsigned kit_seed() {
  const char* s = std::getenv("TORSIM_KIT_SEED");
  return s && *s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 1u;
}

struct KitOptions {
  unsigned seed = kit_seed();     ///< random states and perturbations
  std::vector<std::string> only;  ///< run only these checks (even where claims skip them)
  /// Checks that must run whatever the model claims (e.g. {"passivity",
  /// "energy_balance"}): a model that claims less (`.passive = false`) is
  /// still held to them, so an under-claiming model fails instead of passing.
  std::vector<std::string> require;
  bool print = true;  ///< on success, print what was checked and skipped (stdout)
  int random_states = 400;        ///< random states besides the trajectory and the edges
  int trajectory_stride = 1;      ///< use every n-th record of the recorded trajectory
  double tolerance = 1e-6;        ///< relative tolerance of the balances
  double fd_step = 1e-6;          ///< time step of the finite differences [s]
  double max_spin = 30;           ///< fastest relative spin the kit assumes reachable [rad/s]
  double state_scale = 0.3;       ///< a contact model's state scale where none is known
  double tangential_state_scale = 2e-4;  ///< a tangential model's [m, rad]
  int shown = 3;                  ///< findings printed per check (all are counted)
};

/// One violated invariant at one state.
struct Finding {
  std::string check;   ///< e.g. "passivity"
  std::string output;  ///< e.g. "dissipation", "object_torque[2]"
  std::string relation;  ///< "=", ">=", "finite"
  double expected = 0, actual = 0, tolerance = 0;
  std::string where;  ///< the state (source, time, contact, perturbation, z)
};

class Report {
 public:
  Report(std::string subject, const KitOptions& o) : subject_(std::move(subject)), o_(o) {}

  /// True when `check` is to run: named in `only`, or (with `only` empty)
  /// applicable, else recorded as skipped with `why`.
  bool wants(const std::string& check, bool applicable = true, const std::string& why = "") {
    const bool named =
        std::find(o_.only.begin(), o_.only.end(), check) != o_.only.end();
    const bool required =
        std::find(o_.require.begin(), o_.require.end(), check) != o_.require.end();
    if (!o_.only.empty() && !named && !required) return false;
    if (required && !applicable) required_over_claims_.push_back(check);
    if (!applicable && !named && !required) {
      skipped_.emplace_back(check, why);
      return false;
    }
    if (counts_.find(check) == counts_.end()) {
      order_.push_back(check);
      counts_[check] = 0;
    }
    return true;
  }

  /// |actual − expected| ≤ tolerance.
  template <class Where>
  bool near(const std::string& check, const std::string& output, double expected, double actual,
            double tolerance, Where&& where) {
    ++counts_[check];
    if (std::abs(actual - expected) <= tolerance) return true;
    add(check, output, "=", expected, actual, tolerance, where);
    return false;
  }
  /// actual ≥ bound − tolerance.
  template <class Where>
  bool at_least(const std::string& check, const std::string& output, double bound, double actual,
                double tolerance, Where&& where) {
    ++counts_[check];
    if (actual >= bound - tolerance) return true;
    add(check, output, ">=", bound, actual, tolerance, where);
    return false;
  }
  /// actual is finite (and, for a NaN-prefilled output, written).
  template <class Where>
  bool finite(const std::string& check, const std::string& output, double actual, Where&& where) {
    ++counts_[check];
    if (std::isfinite(actual)) return true;
    add(check, output, "finite", 0, actual, 0, where);
    return false;
  }
  /// A condition that is not a number (e.g. "reported every output time").
  template <class Where>
  bool holds(const std::string& check, const std::string& output, bool ok, double expected,
             double actual, Where&& where) {
    ++counts_[check];
    if (ok) return true;
    add(check, output, "=", expected, actual, 0, where);
    return false;
  }

  const std::vector<Finding>& findings() const { return findings_; }
  /// Findings of one check.
  int failures(const std::string& check) const {
    const auto it = failed_.find(check);
    return it == failed_.end() ? 0 : it->second;
  }
  /// States a check was evaluated at.
  int evaluated(const std::string& check) const {
    const auto it = counts_.find(check);
    return it == counts_.end() ? 0 : it->second;
  }
  bool ran(const std::string& check) const { return counts_.count(check) > 0; }
  unsigned seed() const { return o_.seed; }

  ::testing::AssertionResult result() const {
    if (findings_.empty()) {
      if (o_.print) std::printf("[ kit      ] %s: passed;%s\n", subject_.c_str(), summary().c_str() + 1);
      return ::testing::AssertionSuccess() << summary();
    }
    std::ostringstream m;
    m.precision(6);
    int failed_checks = 0;
    for (const std::string& c : order_) failed_checks += failures(c) > 0;
    m << subject_ << ": " << failed_checks << " of " << order_.size()
      << " checks failed (seed " << o_.seed << "; rerun with TORSIM_KIT_SEED=" << o_.seed
      << ", one check alone with KitOptions::only)\n";
    for (const std::string& c : order_) {
      if (failures(c) == 0) continue;
      m << "  " << c << ": " << failures(c) << " of " << evaluated(c) << " states\n";
      int shown = 0;
      for (const Finding& f : findings_) {
        if (f.check != c || shown++ >= o_.shown) continue;
        m << "    " << f.output;
        if (f.relation == "finite")
          m << " = " << f.actual << ", expected finite";
        else
          m << " = " << f.actual << ", expected " << (f.relation == "=" ? "" : ">= ") << f.expected
            << " (tolerance " << f.tolerance << ")";
        m << "\n      at " << f.where << "\n";
      }
    }
    m << summary();
    return ::testing::AssertionFailure() << m.str();
  }

 private:
  template <class Where>
  void add(const std::string& check, const std::string& output, const char* relation,
           double expected, double actual, double tolerance, Where& where) {
    // The state is described only for the findings that are printed.
    const bool shown = ++failed_[check] <= std::max(o_.shown, 1);
    findings_.push_back(Finding{check, output, relation, expected, actual, tolerance,
                                shown ? std::string(where()) : std::string()});
  }
  std::string summary() const {
    std::ostringstream m;
    m << "  checks run:";
    for (const std::string& c : order_) m << " " << c << " (" << evaluated(c) << ")";
    if (!skipped_.empty()) {
      m << "; skipped:";
      for (const auto& [c, why] : skipped_) m << " " << c << " (" << why << ")";
    }
    if (!required_over_claims_.empty()) {
      m << "; required though not claimed (KitOptions::require):";
      for (const std::string& c : required_over_claims_) m << " " << c;
    }
    return m.str();
  }

  std::string subject_;
  KitOptions o_;
  std::vector<std::string> order_;
  std::map<std::string, int> counts_, failed_;
  std::vector<std::pair<std::string, std::string>> skipped_;
  std::vector<std::string> required_over_claims_;
  std::vector<Finding> findings_;
};

}  // namespace torsim::testing
