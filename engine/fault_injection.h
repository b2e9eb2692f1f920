// Test hooks for the faults the server must survive (docs/reliability.md).
// LIGHTCAST_FAULTS="name[@N[+]],..." arms each named fault: "name@N" fires on
// its N-th check only, "name@N+" on the N-th and every later one, a bare
// "name" on every check. Names in use:
//   encoder          LightmapEncoder::encode fails as if x264 had
//   gl-context-lost  the server's per-frame reset check reports a lost context
//   gl-out-of-memory the server's per-frame error check reports GL_OUT_OF_MEMORY
// Unarmed, a check is one hash lookup.
#pragma once

#include <string>
#include <string_view>

namespace lc {

// Counts a check of `name`; true when the fault is armed and due.
bool fault_due(std::string_view name);
// Replaces the armed faults (tests); the same syntax as LIGHTCAST_FAULTS.
void set_faults(const std::string& spec);

}  // namespace lc
