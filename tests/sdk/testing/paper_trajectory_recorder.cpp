#include "paper_trajectory_recorder.hpp"

#include <cstdio>
#include <stdexcept>

#include "support/support.hpp"

namespace torsim::test {

std::vector<ContactRow> record_paper_contacts(int stride) {
  Simulation sim = simulation("configs/paper-reference.yaml");
  const RunResult r = run_simulation(sim);
  if (r.status != RunStatus::Ok) throw std::runtime_error("paper run failed: " + r.status_message);
  const StateLayout& L = sim.hand->layout();
  std::vector<ContactRow> rows;
  Eigen::VectorXd y = sim.y0;
  for (std::size_t k = 0; k < r.samples.size(); k += static_cast<std::size_t>(stride)) {
    const Sample& s = r.samples[k];
    // The mechanical state; the model states do not enter what a contact model sees.
    for (int i = 0; i < 2; ++i) {
      y.segment<3>(L.q + 3 * i) = s.q[i];
      y.segment<3>(L.qd + 3 * i) = s.qd[i];
    }
    y.segment<3>(L.x) = s.x;
    y.segment<4>(L.quat) = s.quat;
    y.segment<3>(L.xd) = s.xd;
    y.segment<3>(L.w) = s.w;
    std::array<ContactState, 2> c;
    sim.hand->contact_states(s.setpoint, y, c);
    for (int i = 0; i < 2; ++i) {
      const Vec3 q0 = sim.y0.segment<3>(L.q + 3 * i);
      ContactRow row{r.time[k], double(i), c[i].penetration, c[i].penetration_rate,
                     c[i].penetration0, c[i].normal_force, s.quat(0), s.quat(1), s.quat(2),
                     s.quat(3), c[i].omega_object.x(), c[i].omega_object.y(),
                     c[i].omega_object.z(), s.q[i].x(), s.q[i].y(), s.q[i].z(), c[i].qdot.x(),
                     c[i].qdot.y(), c[i].qdot.z(), q0.x(), q0.y(), q0.z()};
      rows.push_back(row);
    }
  }
  return rows;
}

std::string format_contact_table(const std::vector<ContactRow>& rows, int stride) {
  std::string out =
      "// Generated from configs/paper.yaml by tests/sdk/testing/record_paper_trajectory (target\n"
      "// kit-trajectory): do not edit. Both contacts every " + std::to_string(stride) +
      " output samples; the columns of\n// torsim::testing::ContactRecord (contact_motion.hpp).\n"
      "inline constexpr int kPaperTrajectoryRows = " + std::to_string(rows.size()) + ";\n"
      "inline constexpr double kPaperTrajectory[][22] = {\n";
  char buf[64];
  for (const ContactRow& r : rows) {
    out += "    {";
    for (std::size_t j = 0; j < r.size(); ++j) {
      std::snprintf(buf, sizeof buf, "%s%.9g", j ? ", " : "", r[j]);
      out += buf;
    }
    out += "},\n";
  }
  out += "};\n";
  return out;
}

}  // namespace torsim::test
