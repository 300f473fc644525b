// Study specs: grid, zip and sampled expansion, seeds, key-path overrides,
// strict validation; a study's configs, loaded in parallel, fail as in turn.
#include "torsim/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "support/support.hpp"
#include "study_file.hpp"
#include "torsim/error.hpp"

namespace torsim {
namespace {

StudySpec spec_of(const std::string& yaml) {
  // One file per test: ctest runs the cases of this binary in parallel processes.
  const std::string file = ::testing::TempDir() + "/study_test_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                           ".yaml";
  std::ofstream(file) << "base: " << test::source_path("configs/paper-reference.yaml") << "\n" << yaml;
  return load_study(file);
}

std::string error_of(const std::string& yaml) {
  try {
    spec_of(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

TEST(StudySpec, GridIsEveryCombinationLastAxisFastest) {
  const StudySpec s = spec_of(
      "axes:\n  - {key: contact.torsion.params.k_omega, values: [10, 100]}\n"
      "  - {key: controller.params.kp_theta, linspace: [5, 15, 3]}\n");
  const auto runs = expand_study(s);
  ASSERT_EQ(runs.size(), 6u);
  EXPECT_EQ(runs[0].values, (std::vector<std::string>{"10", "5"}));
  EXPECT_EQ(runs[1].values, (std::vector<std::string>{"10", "10"}));
  EXPECT_EQ(runs[5].values, (std::vector<std::string>{"100", "15"}));
  // The overrides set exactly the key paths, then the seed.
  EXPECT_EQ(runs[4].overrides[0].path, "contact.torsion.params.k_omega");
  EXPECT_EQ(runs[4].overrides[1].path, "controller.params.kp_theta");
  EXPECT_EQ(runs[4].overrides[2].path, "seed");
  const RunConfig c = load_config(s.base, runs[4].overrides, test::registry());
  EXPECT_DOUBLE_EQ(c.torsion.params.real("k_omega"), 100);
  EXPECT_DOUBLE_EQ(c.controller.params.real("kp_theta"), 10);
  EXPECT_EQ(c.seed, runs[4].seed);
}

TEST(StudySpec, LogspaceAndZip) {
  const auto runs =
      expand_study(spec_of("axes:\n  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 3]}\n"
                           "  - {key: task.grasp_force, values: [0.4, 0.5, 0.6]}\ncombine: zip\n"));
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_DOUBLE_EQ(std::stod(runs[0].values[0]), 10);
  EXPECT_DOUBLE_EQ(std::stod(runs[2].values[0]), 1000);
  EXPECT_EQ(runs[2].values[1], "0.6");
  EXPECT_NE(
      error_of("axes:\n  - {key: a, values: [1, 2]}\n  - {key: b, values: [1]}\ncombine: zip\n")
          .find("equal length"),
      std::string::npos);
}

TEST(StudySpec, LatinHypercubePutsOneSampleInEveryStratum) {
  const auto runs = expand_study(
      spec_of("axes:\n  - {key: task.grasp_force, range: [0.3, 0.7]}\n"
              "  - {key: contact.torsion.params.k_omega, range: [1, 1000], log: true}\n"
              "combine: sample\nsamples: 20\nsampling: latin-hypercube\nseed: 7\n"));
  ASSERT_EQ(runs.size(), 20u);
  std::set<int> strata_f, strata_k;
  for (const StudyRun& r : runs) {
    const double f = std::stod(r.values[0]), k = std::stod(r.values[1]);
    EXPECT_GE(f, 0.3);
    EXPECT_LT(f, 0.7);
    strata_f.insert(static_cast<int>((f - 0.3) / 0.4 * 20));
    strata_k.insert(static_cast<int>(std::log10(k) / 3 * 20));
  }
  EXPECT_EQ(strata_f.size(), 20u);
  EXPECT_EQ(strata_k.size(), 20u);
  // The same seed gives the same points; another seed others.
  const auto again = expand_study(
      spec_of("axes:\n  - {key: task.grasp_force, range: [0.3, 0.7]}\n"
              "  - {key: contact.torsion.params.k_omega, range: [1, 1000], log: true}\n"
              "combine: sample\nsamples: 20\nsampling: latin-hypercube\nseed: 7\n"));
  EXPECT_EQ(again[3].values, runs[3].values);
}

TEST(StudySpec, UniformSamplingStaysInRange) {
  const auto runs = expand_study(spec_of(
      "axes:\n  - {key: task.grasp_force, range: [0.3, 0.7]}\ncombine: sample\nsamples: 50\n"
      "sampling: uniform\n"));
  for (const StudyRun& r : runs) {
    EXPECT_GE(std::stod(r.values[0]), 0.3);
    EXPECT_LE(std::stod(r.values[0]), 0.7);
  }
}

TEST(StudySpec, RepeatsGetDistinctDeterministicSeeds) {
  const auto runs = expand_study(
      spec_of("axes:\n  - {key: task.grasp_force, values: [0.5, 0.6]}\nrepeats: 3\nseed: 11\n"));
  ASSERT_EQ(runs.size(), 6u);
  std::set<std::uint64_t> seeds;
  for (const StudyRun& r : runs) {
    seeds.insert(r.seed);
    EXPECT_EQ(r.seed, derive_seed(11, r.index));
    EXPECT_EQ(r.point, r.index / 3);
  }
  EXPECT_EQ(seeds.size(), 6u);
  EXPECT_NE(derive_seed(11, 0), derive_seed(12, 0));
}

TEST(StudySpec, ARealValuedIntegerKeyIsAnErrorNamingTheKeyAndLine) {
  // Not truncated: `samples: 2.7` used to run 2.
  const std::string axes = "axes:\n  - {key: a, range: [0, 1]}\ncombine: sample\n";
  for (const std::string key : {"samples", "repeats", "seed"}) {
    const std::string m = error_of(axes + key + ": 2.7\n");
    EXPECT_NE(m.find(".yaml:5:"), std::string::npos) << m;
    EXPECT_NE(m.find(": " + key + ": expected an integer, got '2.7'"), std::string::npos) << m;
  }
  EXPECT_NE(error_of(axes + "samples: 4\nrepeats: 1e7\n").find("out of range"), std::string::npos);
}

TEST(StudySpec, OneAxisPerKeyAndAStudyIsAMapping) {
  // Two axes on one key: the later would silently win over the earlier.
  const std::string m = error_of("axes:\n  - {key: t_end, values: [1]}\n  - {key: t_end, values: [2]}\n");
  test::expect_contains(m, ":4:11: axes.1: key: t_end is swept by an earlier axis too");
  // An axis inside another's block is meaningful (a plugin and its parameter): kept.
  const StudySpec ok = spec_of("axes:\n  - {key: contact.torsion, values: [{plugin: paper}]}\n"
                               "  - {key: contact.torsion.params.k_omega, values: [2]}\n");
  EXPECT_EQ(ok.axes.size(), 2u);
  // An empty file or a list is said to be so, not blamed on --set.
  const std::string file = ::testing::TempDir() + "/study_test_empty.yaml";
  for (const auto& [text, expected] : {std::pair{"", "the study file is empty"},
                                       std::pair{"- a\n", "a study file is a YAML mapping, not a list"}}) {
    std::ofstream(file) << text;
    try {
      load_study(file);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      test::expect_contains(e.what(), file + ": " + expected);
      EXPECT_EQ(std::string(e.what()).find("--set"), std::string::npos) << e.what();
    }
  }
}

TEST(StudySpec, StrictValidation) {
  EXPECT_NE(
      error_of("axes:\n  - {key: a, values: [1]}\ncombin: grid\n").find("combin: unknown key"),
      std::string::npos);
  EXPECT_NE(
      error_of("axes:\n  - {key: a, values: [1], linspace: [0, 1, 2]}\n").find("exactly one of"),
      std::string::npos);
  EXPECT_NE(error_of("axes:\n  - {key: a, linspace: [0, 1, 2.5]}\n").find("whole count"),
            std::string::npos);
  // A count beyond any integer type is refused as a number, not converted (found by study_fuzz
  // under UBSan: 3.3e95 cast to long).
  const std::pair<const char*, const char*> counts[] = {
      {"3.3e95", "count 3.3e+95 is more than a study may run (1000000)"},
      {"2e6", "count 2000000 is more than a study may run (1000000)"},
      {".inf", "expected a number, got '.inf'"},
      {"-1e30", "whole count"},
      {".nan", "expected a number, got '.nan'"}};
  for (const auto& [count, expected] : counts) {
    const std::string m =
        error_of(std::string("axes:\n  - {key: a, linspace: [0, 1, ") + count + "]}\n");
    EXPECT_NE(m.find(expected), std::string::npos) << count << ": " << m;
  }
  EXPECT_NE(error_of("axes:\n  - {key: a, logspace: [0, 400, 2]}\n").find("value 1 is not a finite"),
            std::string::npos);
  EXPECT_NE(error_of("axes:\n  - {key: a, linspace: [-1e308, 1e308, 3]}\n").find("value 0 is not a finite"),
            std::string::npos);
  EXPECT_NE(error_of("combine: sample\nsamples: 2\naxes:\n  - {key: a, range: [-1e308, 1e308]}\n")
                .find("high − low is beyond a finite number"),
            std::string::npos);
  EXPECT_NE(error_of("axes:\n  - {key: a, logspace: [0, 1, 3.3e95]}\n").find("count 3.3e+95 is more"),
            std::string::npos);
  EXPECT_NE(error_of("axes:\n  - {key: a, range: [0, 1]}\n").find("needs combine: sample"),
            std::string::npos);
  EXPECT_NE(error_of("axes: []\n").find("expected a list of axes"), std::string::npos);
  // An axis naming a key the config does not have fails before anything runs.
  const StudySpec s = spec_of("axes:\n  - {key: controller.params.kp_zeta, values: [1]}\n");
  const auto runs = expand_study(s);
  try {
    load_config(s.base, runs[0].overrides, test::registry());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("axes.0 (controller.params.kp_zeta=1)"), std::string::npos)
        << e.what();
  }
}

TEST(StudySchema, TheDocsReferenceIsTheSchema) {
  // docs/study.md's key table is generated from the table load_study() reads
  // the keys by: regenerate it with `cmake --build build --target docs`.
  EXPECT_EQ(test::generated_section("docs/study.md", "study_reference_markdown()"),
            study_reference_markdown())
      << "regenerate with: cmake --build build --target docs";
}

TEST(StudySchema, EveryDeclaredKeyIsReadAndItsExampleLoads) {
  // Each key of the table, given its example (and what that needs), loads;
  // a key the loader did not read would be an unknown key.
  int n = 0;
  for (const StudyKeyExample& k : study_key_examples()) {
    SCOPED_TRACE(k.section + "." + k.key + ": " + k.value);
    std::string yaml = k.needs.empty() ? "" : k.needs + "\n";
    if (k.section == "axes[]") {
        yaml += "axes:\n  - {key: " + std::string(k.key == "key" ? k.value : "task.grasp_force") +
              (k.key == "key" ? ", values: [1]" : ", " + k.key + ": " + k.value) +
              (k.key == "log" ? ", range: [0.3, 0.7]" : "") + "}\n";
    } else {
      yaml += k.needs.find("combine: refine") != std::string::npos
                  ? "axes:\n  - {key: task.grasp_force, range: [0.4, 0.5]}\n"
                    "  - {key: t_end, range: [0.1, 0.2]}\n"
                  : "axes:\n  - {key: task.grasp_force, values: [0.4, 0.5]}\n";
      if (k.key == "base") continue;  // spec_of() writes the base
      if (k.section.empty())
        yaml += k.key + ": " + k.value + "\n";
      else
        yaml += k.section + ":\n  " + k.key + ": " + k.value + "\n";
    }
    StudySpec s;
    ASSERT_NO_THROW(s = spec_of(yaml)) << yaml;
    EXPECT_FALSE(expand_study(s).empty());
    ++n;
  }
  EXPECT_GE(n, 14);
  // An undeclared key is refused with its file, line and path, at every level.
  EXPECT_NE(error_of("axes:\n  - {key: a, values: [1]}\nlimits:\n  run_minutes: 3\n")
                .find(".yaml:5:3: limits.run_minutes: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("axes:\n  - {key: a, values: [1], spacing: 2}\n").find("axes.0.spacing: unknown key"),
            std::string::npos);
}

TEST(StudyNumbers, EveryNumberARunRecordsIsDeclaredWithUnitsAndLongName) {
  // The study file writes each per-run number with the units and long name
  // of its declaration (study_metrics(), run_numbers()), and refuses an
  // undeclared one: metrics() computes exactly the declared metrics.
  Simulation sim = test::simulation("configs/paper-slip.yaml", {"t_end=0.2"});
  const RunResult r = run_simulation(sim);
  const std::map<std::string, double> m = study_detail::metrics(r);
  std::set<std::string> declared;
  for (const study_detail::StudyNumber& n : study_detail::study_metrics()) {
    if (!n.from_metrics) continue;
    if (n.per_finger)
      for (int i = 1; i <= 2; ++i) declared.insert(std::string(n.name) + "_" + std::to_string(i));
    else
      declared.insert(n.name);
  }
  std::set<std::string> computed;
  for (const auto& [k, v] : m) computed.insert(k);
  EXPECT_EQ(computed, declared);
  std::map<std::string, double> extra = m;
  for (const study_detail::StudyNumber& n : study_detail::study_metrics())
    if (!n.from_metrics) extra[n.name] = 1;  // what the study adds: run_seconds, point, ...
  const study_detail::Record rec = study_detail::make_record(0, r, extra, {});
  for (const auto& [k, v] : rec.numbers) {
    const auto info = study_detail::study_number_info(k);
    ASSERT_TRUE(info) << k << " is not declared";
    EXPECT_FALSE(info->units.empty()) << k;
    EXPECT_FALSE(info->long_name.empty()) << k;
  }
  EXPECT_FALSE(study_detail::study_number_info("strain_max_3"));
  EXPECT_EQ(study_detail::study_number_info("strain_max_2")->units, "J");
}

TEST(StudyConfigs, ParsedInParallelTheFirstFailingRunIsTheOneReported) {
  // 300 runs parsed on 3 threads, each taking every 3rd run. Runs 151
  // (thread 1), 200 (thread 2) and 225 (thread 0) have a friction
  // coefficient out of range. In turn, run 151's error comes first, and in
  // parallel it must be that one too: not the first thread's (225), nor the
  // last to fail (225 again, reached last), nor a race between them. Nothing
  // may be written.
  std::ostringstream values;
  for (int k = 0; k < 300; ++k)
    values << (k ? ", " : "") << (k == 151 ? "-1.5" : k == 200 ? "-2.5" : k == 225 ? "-3.5" : "0.5");
  const StudySpec spec =
      spec_of("axes:\n  - {key: contact.friction.mu, values: [" + values.str() + "]}\n");
  StudyOptions o;
  o.jobs = 3;
  o.output = ::testing::TempDir() + "/study_test_parallel_configs.h5";
  for (int attempt = 0; attempt < 5; ++attempt) {
    try {
      run_study(spec, o, test::registry());
      FAIL() << "accepted";
    } catch (const ConfigError& e) {
      test::expect_contains(e.what(), "value -1.5 is out of range");
    }
  }
  EXPECT_FALSE(std::filesystem::exists(o.output + ".parts"));
  EXPECT_FALSE(std::filesystem::exists(o.output));
}

}  // namespace
}  // namespace torsim
