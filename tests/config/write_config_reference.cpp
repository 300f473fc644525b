// Rewrites the generated section of docs/config.md from the config schema
// (target docs-config):  write_config_reference <docs/config.md>
#include <fstream>
#include <iostream>
#include <sstream>

#include "torsim/config.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_config_reference <docs/config.md>\n";
    return 2;
  }
  std::stringstream ss;
  ss << std::ifstream(argv[1]).rdbuf();
  std::string text = ss.str();
  const std::string begin = "<!-- BEGIN config_reference_markdown() -->\n",
                    end = "<!-- END config_reference_markdown() -->";
  const auto a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) {
    std::cerr << argv[1] << ": no generated section (" << begin << "... " << end << ")\n";
    return 1;
  }
  text.replace(a + begin.size(), b - a - begin.size(), torsim::config_reference_markdown());
  std::ofstream(argv[1]) << text;
}
