// Writes seed parts for part_fuzz: the records of two short paper runs (one
// ok, one failed) as a study saves them.   usage: fuzz_part_seed DIR
#include <cstdio>
#include <fstream>

#include "study_file.hpp"
#include "torsim/config.hpp"
#include "torsim/registry.hpp"
#include "torsim/simulation.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_part_seed DIR\n");
    return 2;
  }
  namespace sd = torsim::study_detail;
  const torsim::Registry reg;
  const torsim::RunConfig c = torsim::load_config(
      TORSIM_SOURCE_DIR "/configs/paper.yaml", {{"t_end", "0.01", ""}, {"output.dt", "0.005", ""}},
      reg);
  torsim::Simulation sim = torsim::build_simulation(c, reg);
  const torsim::RunResult ok = torsim::run_simulation(sim);
  torsim::RunResult failed;
  failed.status = torsim::RunStatus::Failed;
  failed.status_message = "seed";
  int n = 0;
  for (const torsim::RunResult* r : {&ok, static_cast<const torsim::RunResult*>(&failed)}) {
    sd::Record rec = sd::make_record(n, *r, sd::metrics(*r),
                                     {{"config_yaml", torsim::to_yaml(c)}, {"run_key", "seed"}});
    // as a study seals it: each variable's finished chunk, not its values
    for (torsim::RunVariable& v : rec.vars) {
      rec.chunks[v.name] = sd::encode_chunk(v, ok.samples.size(), true, 1);
      v.data = {};
    }
    std::ofstream(std::string(argv[1]) + "/seed" + std::to_string(n++) + ".part",
                  std::ios::binary)
        << sd::part_bytes(rec);
  }
  return 0;
}
