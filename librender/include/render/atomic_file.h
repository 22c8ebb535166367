// Atomic replacement of output files: write to a temporary file in the destination's
// directory, then rename() over the destination. A failure or an interruption leaves the
// previous file (or none) and no partial one.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace render {

// Creates the missing parent directories, calls write(temporaryPath) and, when it returns without throwing, renames the
// temporary file to `path`. The temporary keeps the destination's extension (image
// writers choose the format by it). On any exception the temporary is removed and the
// exception propagates; `path` is untouched.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

// A process-wide check consulted after the temporary is written and before the rename:
// when it returns true (e.g. Ctrl-C was pressed), the temporary is removed and
// writeAtomically throws, leaving `path` as it was. The CLI installs it; nullptr: none.
void setInterruptCheck(bool (*check)());

// Writes text to `path` atomically.
void writeTextAtomically(const std::filesystem::path& path, const std::string& text);

// Throws std::runtime_error naming the path when it names a directory, or when the
// nearest existing directory above it is not writable (missing directories are created
// by writeAtomically): the check the CLI makes before long work, so that bad output paths fail
// at once, before anything is computed.
void checkWritable(const std::filesystem::path& path);

}  // namespace render
