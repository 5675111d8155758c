#pragma once
// Where the program finds what it ships with: house files, the dashboard, its chart
// library and the scenario data. An installed program has them under
// <prefix>/share/heatmpc/ beside <prefix>/bin/heatmpc; the build tree mirrors that layout
// (build/share/heatmpc links to the source folders), so the same lookup serves both and
// no source path is baked into the binary.
//
// Order: --share-dir (commands that take it), then $HEATMPC_SHARE_DIR, then
// <directory of the executable>/../share/heatmpc.
//
// Thread-safety: call SetShareDir before threads start; the getters are then read-only.

#include <string>

namespace heatmpc::cli {

// Overrides the share folder (from a command's --share-dir).
void SetShareDir(const std::string& dir);
// The share folder as found; never empty (it may not exist: then every lookup below names
// the missing path in its error).
std::string ShareDir();
std::string HousesDir();        // <share>/houses
std::string WebStaticDir();     // <share>/web-static
std::string VendorUplotDir();   // <share>/vendor/uplot (uPlot's dist folder)
std::string ScenarioDataDir();  // <share>/data (the data sets the named scenarios use)

}  // namespace heatmpc::cli
