// Shared helpers of torsim's tests: loading the shipped configs, building a
// simulation, finite differences.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "torsim/config.hpp"
#include "torsim/registry.hpp"
#include "torsim/simulation.hpp"

namespace torsim::test {

/// The registry of the in-tree plugins (built next to the core library).
const Registry& registry();

/// Path of a file in the source tree, e.g. source_path("configs/paper.yaml").
std::string source_path(const std::string& rel);

/// The reference-quality integrator (configs/paper-reference.yaml's, the
/// configs' default before issue 36): an override for the tests whose
/// tolerances are an integrator's error (no slip at 1e-9, an audit at 1e-10)
/// on a config that runs the fast default (radau5 at rtol 1e-6).
inline const std::string kReferenceIntegrator =
    "integrator={plugin: dopri5, params: {rtol: 1.0e-8, atol: 1.0e-10}}";

/// Loads a shipped config with "key=value" overrides.
RunConfig load(const std::string& rel, const std::vector<std::string>& overrides = {});
Simulation simulation(const std::string& rel, const std::vector<std::string>& overrides = {});

/// The generated section of a doc in the source tree, between
/// "<!-- BEGIN marker -->\n" and "<!-- END marker -->" (a test failure if absent).
std::string generated_section(const std::string& rel_doc, const std::string& marker);

/// EXPECTs that `msg` contains `part`, printing both if not.
void expect_contains(const std::string& msg, const std::string& part);

/// A state near the paper's initial one with every velocity non-zero, so
/// that every term of the dynamics is exercised.
Eigen::VectorXd moving_state(const Simulation& sim, unsigned seed = 1);

}  // namespace torsim::test
