#include "support/support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

namespace torsim::test {

const Registry& registry() {
  static const Registry reg;
  return reg;
}

std::string source_path(const std::string& rel) {
  return std::string(TORSIM_SOURCE_DIR) + "/" + rel;
}

RunConfig load(const std::string& rel, const std::vector<std::string>& overrides) {
  std::vector<Override> o;
  for (const std::string& s : overrides) o.push_back(parse_override(s));
  return load_config(source_path(rel), o, registry());
}

Simulation simulation(const std::string& rel, const std::vector<std::string>& overrides) {
  return build_simulation(load(rel, overrides), registry());
}

Eigen::VectorXd moving_state(const Simulation& sim, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd y = sim.y0;
  for (int i = 0; i < 6; ++i) y(StateLayout::q + i) += 0.003 * u(gen);
  for (int i = 0; i < 3; ++i) y(StateLayout::x + i) += 0.0003 * u(gen);
  Eigen::Vector4d q(1, 0.05 * u(gen), 0.05 * u(gen), 0.05 * u(gen));
  y.segment<4>(StateLayout::quat) = q.normalized();
  for (int i = 0; i < 12; ++i) y(StateLayout::v + i) = 0.3 * u(gen);
  const StateLayout& L = sim.hand->layout();
  for (int i = StateLayout::base; i < L.dissipated; ++i) y(i) = 0.01 * u(gen);
  return y;
}

std::string generated_section(const std::string& rel_doc, const std::string& marker) {
  std::ifstream in(source_path(rel_doc));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string begin = "<!-- BEGIN " + marker + " -->\n", end = "<!-- END " + marker + " -->";
  const auto a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) {
    ADD_FAILURE() << rel_doc << " has no generated section " << marker;
    return "";
  }
  return text.substr(a + begin.size(), b - a - begin.size());
}

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "message: " << msg << "\nlacks: " << part;
}

}  // namespace torsim::test
