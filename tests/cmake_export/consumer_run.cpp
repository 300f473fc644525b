// Drives an installed torsim from C++: load a config, run it, report.
#include <cstdio>
#include <torsim/config.hpp>
#include <torsim/registry.hpp>
#include <torsim/simulation.hpp>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: consumer_run CONFIG [key=value ...]\n");
    return 2;
  }
  std::vector<torsim::Override> o;
  for (int i = 2; i < argc; ++i) o.push_back(torsim::parse_override(argv[i]));
  const torsim::Registry reg;
  torsim::Simulation sim = torsim::build_simulation(torsim::load_config(argv[1], o, reg), reg);
  const torsim::RunResult r = torsim::run_simulation(sim);
  std::printf("status %s, f_1 = %.4f N, |Av| max %.2e\n", torsim::to_string(r.status),
              r.samples.back().normal_force[0], r.max_constraint_residual);
  return r.status == torsim::RunStatus::Ok ? 0 : 1;
}
