// Shared by the fuzz targets: a private scratch folder, and the one thing a
// target may do with bad input besides succeed (throw a torsim::Error).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace torsim::fuzz {

/// A folder of this process's own under the temporary folder (removed at exit).
inline const std::string& scratch() {
  // Never destroyed: the exit handler that removes it runs after static destructors.
  static const std::string* const dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("torsim-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    auto* s = new std::string(d.string());
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return s;
  }();
  return *dir;
}

/// Writes the input to `name` in the scratch folder; its path.
inline std::string put(const char* name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch() + "/" + name;
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// A property the target checks failed: report it and abort (a finding).
[[noreturn]] inline void violated(const std::string& what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

}  // namespace torsim::fuzz
