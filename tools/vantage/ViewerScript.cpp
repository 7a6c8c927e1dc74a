// The viewer's script, bundled from tools/viewer by esbuild at build time (tools/CMakeLists.txt)
// and linked in as read-only data, so that the program writes self-contained report pages
// wherever it is installed. VANTAGE_VIEWER_SCRIPT names the bundle; without it (-DVANTAGE_VIEWER=OFF)
// the script is empty and the report says there is no 3-D view.
#include "Viewer.h"

#ifdef VANTAGE_VIEWER_SCRIPT
__asm__(".pushsection .rodata\n"
        ".balign 16\n"
        ".hidden vantage_viewer_script_begin\n"
        ".global vantage_viewer_script_begin\n"
        "vantage_viewer_script_begin:\n"
        ".incbin \"" VANTAGE_VIEWER_SCRIPT "\"\n"
        ".hidden vantage_viewer_script_end\n"
        ".global vantage_viewer_script_end\n"
        "vantage_viewer_script_end:\n"
        ".byte 0\n"
        ".popsection\n");
extern "C" __attribute__((visibility("hidden"))) const char vantage_viewer_script_begin[];
extern "C" __attribute__((visibility("hidden"))) const char vantage_viewer_script_end[];
#endif

namespace vantage::app {

std::string_view viewerScript() {
#ifdef VANTAGE_VIEWER_SCRIPT
  return {vantage_viewer_script_begin, static_cast<std::size_t>(vantage_viewer_script_end - vantage_viewer_script_begin)};
#else
  return {};
#endif
}

}  // namespace vantage::app
