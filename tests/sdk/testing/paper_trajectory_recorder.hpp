// Records the paper scenario's contacts for the test kit
// (torsim/testing/paper_trajectory_data.inc): one row per contact and output
// time, the columns of torsim::testing::ContactRecord.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace torsim::test {

using ContactRow = std::array<double, 22>;

/// Runs configs/paper.yaml and records both contacts every `stride` output samples.
std::vector<ContactRow> record_paper_contacts(int stride);
/// The rows as the generated header's text.
std::string format_contact_table(const std::vector<ContactRow>& rows, int stride);

}  // namespace torsim::test
