// What a plugin shared object exports, and the macro that exports it.
//
// A plugin is a shared object with one entry point, the Boost.DLL alias
// `torsim_plugin_entry`, returning a PluginHandshake. The loader reads the
// handshake's plain-C fields (magic, API version, ABI tag, manifest size)
// before it touches anything else and refuses a plugin that does not match
// the core it is loaded into. Then the manifest gives the plugin's name,
// kind, version, summary, parameter declarations and factory.
//
// A registration file is three lines:
//
//   #include "torsim/plugin.hpp"
//   #include "my_model.hpp"
//   TORSIM_PLUGIN(my::MyModel, torsim::PluginKind::Torsion, "my-model", "1.0.0",
//                 "One line saying what the model is.")
//
// where MyModel has a constructor MyModel(const torsim::ParamSet&) and a
// static `std::vector<torsim::ParamSpec> params()`. Built by
// torsim_add_plugin(my-model KIND torsion ...) as torsim-plugin-torsion-my-model.so:
// the loader refuses a single-plugin library whose file name disagrees with
// its manifest's kind and name.
//
// Several plugins sharing their sources are one library (built once):
//
//   TORSIM_PLUGIN_LIBRARY(
//       TORSIM_PLUGIN_ENTRY(my::Stiff, torsim::PluginKind::Torsion, "my-stiff", "1.0.0", "..."),
//       TORSIM_PLUGIN_ENTRY(my::Soft, torsim::PluginKind::Torsion, "my-soft", "1.0.0", "..."))
//
// built by torsim_add_plugin_library(my-family ...) as torsim-plugin-my-family.so.
// Every name is a lowercase identifier (a-z, 0-9, inner hyphens).
#pragma once

#include <boost/dll/alias.hpp>
#include <cstdint>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/params.hpp"
#include "torsim/plugin_kinds.hpp"
#include "torsim/plugin_object.hpp"

/// The SDK's API version, the one place it is written (torsimConfig.cmake
/// reads it from here). 5: model claims and state edges (claims.hpp).
/// 6: OdeProblem::kinematic_pairs() (a virtual an integrator built against 6
/// calls, which a torsim of 5 does not have). 7: PluginObject::kind() (the
/// kinds declared once, plugin_kinds.hpp). 8: ContactState's patch,
/// moments and elastic constants (the bounded patch, docs/model.md §8).
/// 9: switching functions and held branches (OdeProblem::switches(),
/// ContactState::held, TangentialModel::switches()). 10: object shapes
/// (torsim/shape.hpp, PluginKind::Shape) and the contact frame on a curved
/// surface (ContactState::curvature).
#define TORSIM_SDK_API_VERSION 10
#ifndef TORSIM_PLUGIN_API_VERSION
/// The SDK API version a plugin is compiled against (overridden only by
/// torsim's own test of a mismatched plugin).
#define TORSIM_PLUGIN_API_VERSION TORSIM_SDK_API_VERSION
#endif

#define TORSIM_DETAIL_STR2(x) #x
#define TORSIM_DETAIL_STR(x) TORSIM_DETAIL_STR2(x)
/// Compiler, standard library and language standard a plugin is built with.
#define TORSIM_ABI_TAG                                      \
  "gcc-" TORSIM_DETAIL_STR(__GNUC__) "." TORSIM_DETAIL_STR( \
      __GNUC_MINOR__) "/libstdc++-" TORSIM_DETAIL_STR(_GLIBCXX_RELEASE) "/cxx-" TORSIM_DETAIL_STR(__cplusplus)

namespace torsim {

/// The API version of this SDK: a plugin must be built against the same.
inline constexpr std::uint32_t kApiVersion = TORSIM_SDK_API_VERSION;
inline constexpr std::uint32_t kHandshakeMagic = 0x4D495354;  // "TSIM"


struct PluginManifest {
  const char* name;
  PluginKind kind;
  const char* version;
  const char* summary;
  std::vector<ParamSpec> (*params)();
  PluginObject* (*create)(const ParamSet&);  ///< returns a new object owned by the caller
};

/// Plain-C header checked before the manifests are used (its first four
/// fields are those of every API version, so a mismatch can be reported).
struct PluginHandshake {
  std::uint32_t magic;
  std::uint32_t api_version;
  const char* abi_tag;
  std::uint32_t manifest_size;
  const PluginManifest* manifests;  ///< manifest_count plugins of this library
  std::uint32_t manifest_count;
};

namespace detail {
template <class T>
PluginObject* create_plugin(const ParamSet& p) {
  return new T(p);
}
}  // namespace detail

}  // namespace torsim

/// One plugin of a TORSIM_PLUGIN_LIBRARY.
#define TORSIM_PLUGIN_ENTRY(CLASS, KIND, NAME, VERSION, SUMMARY) \
  ::torsim::PluginManifest {                                      \
    NAME, KIND, VERSION, SUMMARY, &CLASS::params, &::torsim::detail::create_plugin<CLASS> \
  }

/// A library of one or more plugins (TORSIM_PLUGIN_ENTRY each).
#define TORSIM_PLUGIN_LIBRARY(...)                                                                \
  namespace {                                                                                     \
  const ::torsim::PluginManifest torsim_plugin_manifests_[] = {__VA_ARGS__};                      \
  const ::torsim::PluginHandshake* torsim_plugin_handshake_() {                                   \
    static const ::torsim::PluginHandshake h{                                                     \
        ::torsim::kHandshakeMagic, TORSIM_PLUGIN_API_VERSION, TORSIM_ABI_TAG,                     \
        static_cast<std::uint32_t>(sizeof(::torsim::PluginManifest)), torsim_plugin_manifests_,   \
        static_cast<std::uint32_t>(sizeof torsim_plugin_manifests_ / sizeof(::torsim::PluginManifest))}; \
    return &h;                                                                                    \
  }                                                                                               \
  }                                                                                               \
  BOOST_DLL_ALIAS(torsim_plugin_handshake_, torsim_plugin_entry)

/// A library of one plugin.
#define TORSIM_PLUGIN(CLASS, KIND, NAME, VERSION, SUMMARY) \
  TORSIM_PLUGIN_LIBRARY(TORSIM_PLUGIN_ENTRY(CLASS, KIND, NAME, VERSION, SUMMARY))
