// rt_mesh/asset/file_io.h — whole-file reads and writes that never leave a
// half-written file behind (what every writer of the project uses: assets,
// OBJ, PNG, JSON).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "rt_mesh/core/result.h"

namespace rtm {

/// Writes `bytes` to a temporary file next to `path` ("<path>.tmp.<pid>.<n>",
/// unique to the process and call, so concurrent writers of one path never
/// take each other's temporary), then renames it over `path`; on any failure
/// the temporary is removed and `path` is untouched. Errors name `path`. O(size).
Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// Reads a regular file of at most `max_bytes`. Errors name the file: missing,
/// not a regular file, larger than the limit, read error. O(size).
Result<std::vector<unsigned char>> read_file(const std::filesystem::path& path, std::uint64_t max_bytes);

}  // namespace rtm
