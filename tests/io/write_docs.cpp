// Rewrites the generated sections of the docs from the tables the code is
// written from (target docs):
//   write_docs <source dir>
// docs/config.md: config_reference_markdown() (the config schema);
// docs/file-format.md: run_file_reference_markdown() (dimensions, variables,
// root attributes, status codes) and study_numbers_markdown() (a study file's
// per-run numbers); docs/study.md: study_reference_markdown() (the study
// spec's keys); docs/writing-plugins.md: plugin_kinds_markdown() (the kinds).
#include <fstream>
#include <iostream>
#include <sstream>

#include "run_record.hpp"
#include "study_file.hpp"
#include "torsim/study.hpp"
#include "torsim/config.hpp"

namespace {

bool rewrite(const std::string& file, const std::string& marker, const std::string& body) {
  std::stringstream ss;
  ss << std::ifstream(file).rdbuf();
  std::string text = ss.str();
  const std::string begin = "<!-- BEGIN " + marker + " -->\n", end = "<!-- END " + marker + " -->";
  const auto a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) {
    std::cerr << file << ": no generated section (" << begin << "... " << end << ")\n";
    return false;
  }
  text.replace(a + begin.size(), b - a - begin.size(), body);
  std::ofstream(file) << text;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_docs <source dir>\n";
    return 2;
  }
  const std::string src = argv[1];
  const bool ok =
      rewrite(src + "/docs/config.md", "config_reference_markdown()",
              torsim::config_reference_markdown()) &&
      rewrite(src + "/docs/file-format.md", "run_file_reference_markdown()",
              torsim::run_file_reference_markdown()) &&
      rewrite(src + "/docs/file-format.md", "study_numbers_markdown()",
              torsim::study_detail::study_numbers_markdown()) &&
      rewrite(src + "/docs/study.md", "study_reference_markdown()",
              torsim::study_reference_markdown()) &&
      rewrite(src + "/docs/writing-plugins.md", "plugin_kinds_markdown()",
              torsim::plugin_kinds_markdown());
  return ok ? 0 : 1;
}
