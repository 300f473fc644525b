// A plugin output that is not finite stops the run with the plugin, the
// output, the contact and the time in its status message, for every
// integrator (not "step size fell below dt_min" or "the state became
// non-finite" alone); a run that only met a NaN in a rejected trial step
// goes on unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "support/support.hpp"
#include "torsim/config.hpp"
#include "torsim/registry.hpp"
#include "torsim/simulation.hpp"

namespace torsim {
namespace {

const Registry& faulty_registry() {
  static const Registry r({TORSIM_CRASHING_PLUGIN_DIR});
  return r;
}

RunResult run_with(const std::string& integrator, const std::string& fault) {
  std::vector<Override> o = {
      parse_override("t_end=0.5"),
      parse_override("contact.torsion={plugin: faulty, params: {fault: " + fault + "}}"),
      parse_override("integrator={plugin: " + integrator + "}")};
  const RunConfig c = load_config(test::source_path("configs/paper-ramps.yaml"), o, faulty_registry());
  Simulation sim = build_simulation(c, faulty_registry());
  return run_simulation(sim);
}

class NonFiniteOutput : public ::testing::TestWithParam<const char*> {};

TEST_P(NonFiniteOutput, StopsTheRunNamingThePluginOutputContactAndTime) {
  const RunResult r = run_with(GetParam(), "nan");
  EXPECT_EQ(r.status, RunStatus::Failed) << r.status_message;
  EXPECT_NE(r.status_message.find("torsion plugin 'faulty' returned object_torque = nan at "
                                  "contact "),
            std::string::npos)
      << r.status_message;
  // the time in the message is the run's status time: when the output went bad
  std::ostringstream t;
  t << ", t = " << r.status_time << " s";
  EXPECT_NE(r.status_message.find(t.str()), std::string::npos) << r.status_message;
  EXPECT_GT(r.status_time, 0);
  EXPECT_LT(r.status_time, 0.5);
  // the same plugin without the fault runs to the end
  const RunResult fine = run_with(GetParam(), "none");
  EXPECT_EQ(fine.status, RunStatus::Ok) << fine.status_message;
}

INSTANTIATE_TEST_SUITE_P(EveryIntegrator, NonFiniteOutput,
                         ::testing::Values("euler", "rk4", "dopri5", "rodas", "radau5"));

}  // namespace
}  // namespace torsim
