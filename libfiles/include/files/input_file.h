// Files the user names as inputs (scenes, maps, meshes, tables, references): the one
// error type of bad input, and reading that never blocks on a special file nor runs
// past a size limit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace render {

// Bad input: a value, or a file that is missing, special, too large or malformed. Every
// command exits with status 2 on it, and nothing has been written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Opens `path` for reading, only when it is a regular file (checked on the descriptor;
// a FIFO is opened without waiting for a writer, a directory or device refused). Returns
// the descriptor, blocking; throws InputError "<path>: <why>".
int openRegularFile(const std::filesystem::path& path);

// The whole of a regular file of at most `maxBytes` bytes (InputError naming the size and
// the limit beyond).
std::string readRegularFile(const std::filesystem::path& path, uint64_t maxBytes);

}  // namespace render
