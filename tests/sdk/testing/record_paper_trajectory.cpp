// Writes torsim/testing/paper_trajectory_data.inc (target kit-trajectory):
//   record_paper_trajectory <output file>
#include <fstream>
#include <iostream>

#include "paper_trajectory_recorder.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: record_paper_trajectory <output .inc>\n";
    return 2;
  }
  constexpr int kStride = 20;  // 20 ms on the paper's 1 ms grid
  std::ofstream f(argv[1]);
  f << torsim::test::format_contact_table(torsim::test::record_paper_contacts(kStride), kStride);
  if (!f) {
    std::cerr << "record_paper_trajectory: cannot write " << argv[1] << "\n";
    return 1;
  }
}
