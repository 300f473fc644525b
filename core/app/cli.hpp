// What the CLI's two parts share (main.cpp, the `torsim` executable, and
// commands.cpp, the module it loads for the commands that use files): how a
// command's errors reach the user.
#pragma once

#include <dlfcn.h>

#include <boost/program_options/errors.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>
#include <string>

namespace torsim::app {

/// The commands of libtorsim_commands.so (commands.cpp's torsim_command()):
/// main.cpp loads the module for these (and `torsim run` for its file).
inline constexpr const char* kFileCommands[] = {"study", "merge", "status", "view"};

/// The symbol `name` of libtorsim_commands.so (beside libtorsim_core, found
/// through the executable's RUNPATH), loaded now if it is not; nullptr, with
/// `error` saying why, if the module or the symbol is missing.
inline void* commands_module_symbol(const char* name, std::string& error) {
  void* module = dlopen("libtorsim_commands.so", RTLD_LAZY | RTLD_LOCAL);
  if (module == nullptr) {
    error = std::string("cannot load its commands module: ") + dlerror();
    return nullptr;
  }
  void* symbol = dlsym(module, name);
  if (symbol == nullptr) error = std::string("libtorsim_commands.so has no ") + name + ": " + dlerror();
  return symbol;
}

/// Runs `body` (a command; returns its exit code) and reports what it throws:
/// an option error (exit 2), out of memory (1), any other error (1, leaving
/// without the libraries' teardown, see below).
template <class F>
int guarded(const std::string& cmd, F&& body) {
  namespace po = boost::program_options;
  try {
    return body();
  } catch (const po::error& e) {
    std::cerr << "torsim " << cmd << ": " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "torsim " << cmd
              << ": error: out of memory (the machine could not give what this command asked "
                 "for: a smaller output grid, fewer variables, or fewer runs at once)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "torsim " << cmd << ": error: " << e.what() << "\n";
    // After an I/O error HDF5 may hold a file it could not close (a full
    // disk): its library teardown at exit would then crash on it (1.10's
    // H5F__close_cb). The message is out and temporary files are removed, so
    // leave without that teardown.
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(1);
  }
}

}  // namespace torsim::app
