// The study loader on arbitrary bytes: a study file either loads or is
// refused with a torsim::Error; a study that loads (up to 10⁴ runs, to keep
// the target fast) expands to exactly the run count it declares, with
// distinct indices.
#include <cstdint>

#include "fuzz_util.hpp"
#include "torsim/error.hpp"
#include "torsim/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = torsim::fuzz::put("study.yaml", data, size);
  torsim::StudySpec s;
  try {
    s = torsim::load_study(file);
  } catch (const torsim::Error&) {
    return 0;
  }
  double runs = static_cast<double>(s.repeats);
  if (s.combine == "grid")
    for (const torsim::StudyAxis& a : s.axes) runs *= static_cast<double>(a.values.size());
  else if (s.combine == "zip")
    runs *= static_cast<double>(s.axes.at(0).values.size());
  else
    runs *= static_cast<double>(s.samples);
  if (runs > 1e4) return 0;
  std::vector<torsim::StudyRun> all;
  try {
    all = torsim::expand_study(s);
  } catch (const torsim::Error&) {
    return 0;
  }
  if (static_cast<double>(all.size()) != runs)
    torsim::fuzz::violated("the study declares " + std::to_string(runs) + " runs and expands to " +
                           std::to_string(all.size()));
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].index != static_cast<long>(i))
      torsim::fuzz::violated("run " + std::to_string(i) + " has index " +
                             std::to_string(all[i].index));
  return 0;
}
