// One output schema: the dimensions, variables, root attributes and status
// codes are declared once (core/io/run_record.hpp), the run file, the study
// file and docs/file-format.md follow them.
#include <gtest/gtest.h>

#include "study_file.hpp"

#include <fstream>
#include <map>
#include <sstream>

#include "run_record.hpp"
#include "support/support.hpp"

namespace torsim {
namespace {

TEST(FileFormat, TheDocsReferenceIsTheOutputSchema) {
  // Regenerate with `cmake --build build --target docs`; tests/python/
  // test_run_file.py compares the same table with a written file.
  EXPECT_EQ(test::generated_section("docs/file-format.md", "run_file_reference_markdown()"),
            run_file_reference_markdown())
      << "regenerate with: cmake --build build --target docs";
}

TEST(FileFormat, TheStudyFilesTablesAreTheDeclaredOnes) {
  // docs/file-format.md's study tables (root attributes, per-run numbers)
  // come from study_attributes() and study_metrics()/run_numbers().
  EXPECT_EQ(test::generated_section("docs/file-format.md", "study_numbers_markdown()"),
            study_detail::study_numbers_markdown())
      << "regenerate with: cmake --build build --target docs";
}

TEST(FileFormat, EveryVariableUsesDeclaredDimensionsAndTheStatusCodesAreTheRunsOwn) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.01"});
  const RunResult r = run_simulation(sim);
  // The sizes each dimension means, independently of the table: the output
  // times, the two fingers, three joints and axes, a quaternion, the (Y, Z)
  // tangent directions.
  const std::map<std::string, std::size_t> meaning = {
      {"time", r.time.size()}, {"finger", 2}, {"joint", 3}, {"xyz", 3}, {"quat", 4}, {"dir", 2}};
  ASSERT_EQ(run_dimensions().size(), meaning.size());
  for (const Dimension& d : run_dimensions())
    EXPECT_EQ(dimension_size(d.name, r.time.size()), meaning.at(d.name)) << d.name;
  for (const RunVariable& v : run_variables(r)) {
    ASSERT_EQ(v.dims.size(), v.shape.size()) << v.name;
    EXPECT_EQ(v.dims.front(), "time") << v.name;
    std::size_t n = 1;
    for (std::size_t k = 0; k < v.dims.size(); ++k) {
      ASSERT_TRUE(meaning.count(v.dims[k])) << v.name << " uses an undeclared dimension " << v.dims[k];
      EXPECT_EQ(v.shape[k], meaning.at(v.dims[k])) << v.name << " " << v.dims[k];
      n *= v.shape[k];
    }
    EXPECT_EQ(v.data.size(), n) << v.name;
  }
  for (RunStatus st : {RunStatus::Ok, RunStatus::ContactLost, RunStatus::Diverged,
                       RunStatus::Failed, RunStatus::OutOfMemory})
    EXPECT_EQ(status_names()[static_cast<std::size_t>(status_code(to_string(st)))], to_string(st));
  EXPECT_EQ(status_code(""), 4);
}

TEST(FileFormat, StatusFlagsListEveryStatusARunReportsItself) {
  RunResult r;
  std::string flags;
  for (const RunAttribute& a : run_attributes(r, RunMetadata{}))
    if (std::string(a.name) == "status_flags") flags = a.text;
  for (RunStatus st : {RunStatus::Ok, RunStatus::ContactLost, RunStatus::Diverged,
                       RunStatus::Failed, RunStatus::OutOfMemory})
    EXPECT_NE(flags.find(to_string(st)), std::string::npos) << to_string(st) << " not in " << flags;
  for (const char* study_only : {"missing", "crashed", "timeout"})
    EXPECT_EQ(flags.find(study_only), std::string::npos) << flags;
}

}  // namespace
}  // namespace torsim
