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
// static `std::vector<torsim::ParamSpec> params()`.
#pragma once

#include <boost/dll/alias.hpp>
#include <cstdint>
#include <vector>

#include "torsim/export.hpp"
#include "torsim/params.hpp"
#include "torsim/plugin_object.hpp"

#ifndef TORSIM_PLUGIN_API_VERSION
/// The SDK API version a plugin is compiled against.
#define TORSIM_PLUGIN_API_VERSION 3
#endif

#define TORSIM_DETAIL_STR2(x) #x
#define TORSIM_DETAIL_STR(x) TORSIM_DETAIL_STR2(x)
/// Compiler, standard library and language standard a plugin is built with.
#define TORSIM_ABI_TAG                                      \
  "gcc-" TORSIM_DETAIL_STR(__GNUC__) "." TORSIM_DETAIL_STR( \
      __GNUC_MINOR__) "/libstdc++-" TORSIM_DETAIL_STR(_GLIBCXX_RELEASE) "/cxx-" TORSIM_DETAIL_STR(__cplusplus)

namespace torsim {

/// The API version of this SDK: a plugin must be built against the same.
inline constexpr std::uint32_t kApiVersion = 3;
inline constexpr std::uint32_t kHandshakeMagic = 0x4D495354;  // "TSIM"

enum class PluginKind { Normal, Torsion, Controller, Integrator, Tangential };
TORSIM_API const char* to_string(PluginKind k);

struct PluginManifest {
  const char* name;
  PluginKind kind;
  const char* version;
  const char* summary;
  std::vector<ParamSpec> (*params)();
  PluginObject* (*create)(const ParamSet&);  ///< returns a new object owned by the caller
};

/// Plain-C header checked before the manifest is used.
struct PluginHandshake {
  std::uint32_t magic;
  std::uint32_t api_version;
  const char* abi_tag;
  std::uint32_t manifest_size;
  const PluginManifest* manifest;
};

namespace detail {
template <class T>
PluginObject* create_plugin(const ParamSet& p) {
  return new T(p);
}
}  // namespace detail

}  // namespace torsim

#define TORSIM_PLUGIN(CLASS, KIND, NAME, VERSION, SUMMARY)                                       \
  namespace {                                                                                    \
  const ::torsim::PluginManifest torsim_plugin_manifest_{                                        \
      NAME, KIND, VERSION, SUMMARY, &CLASS::params, &::torsim::detail::create_plugin<CLASS>};    \
  const ::torsim::PluginHandshake* torsim_plugin_handshake_() {                                  \
    static const ::torsim::PluginHandshake h{                                                    \
        ::torsim::kHandshakeMagic, TORSIM_PLUGIN_API_VERSION, TORSIM_ABI_TAG,                    \
        static_cast<std::uint32_t>(sizeof(::torsim::PluginManifest)), &torsim_plugin_manifest_}; \
    return &h;                                                                                   \
  }                                                                                              \
  }                                                                                              \
  BOOST_DLL_ALIAS(torsim_plugin_handshake_, torsim_plugin_entry)
