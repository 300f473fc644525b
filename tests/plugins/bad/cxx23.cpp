// Built as C++23 (CXX_STANDARD 23): its ABI tag says cxx-202100, torsim's
// cxx-202002, so the loader must refuse it and say to build it as C++20.
#include "bad_plugins.hpp"
#include "torsim/plugin.hpp"

TORSIM_PLUGIN(torsim::test_plugins::Quiet, torsim::PluginKind::Torsion, "cxx23", "1.0.0",
              "built as C++23")
