#pragma once
// Output files that are whole or absent: every file Vantage writes (reports, pictures, exported
// programs) goes through writeFileAtomically, so a full disk, a kill or a crash mid-write leaves
// the earlier file as it was, never a truncated one.
#include <filesystem>
#include <string>
#include <string_view>

namespace vantage {

/// Writes `bytes` to a temporary file in `file`'s folder (named temporaryPrefix() + the name +
/// random letters), flushes it to disk (fsync), renames it over `file` and syncs the folder. A
/// failure removes the temporary and throws Error (Runtime) naming the file and the system's
/// reason; the earlier `file` is untouched. A symlink named `file` is replaced, not followed. The
/// folder must exist.
void writeFileAtomically(const std::filesystem::path& file, std::string_view bytes);

/// ".vantage-tmp-": what the temporaries of writeFileAtomically start with, so that a later run
/// can remove those a killed one left.
const char* temporaryPrefix() noexcept;

}  // namespace vantage
