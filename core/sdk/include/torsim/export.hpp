// Symbol visibility for the torsim SDK. Plugins are built with
// -fvisibility=hidden; SDK classes and functions stay visible so that their
// vtables and typeinfo are shared between the core and every plugin.
#pragma once

#define TORSIM_API __attribute__((visibility("default")))
