// Opening input files safely: the one place every reader of user-named files goes through, so
// that a device (/dev/zero), a FIFO or a directory is refused before a byte is read and no file
// larger than its reader's limit is loaded into memory.
//
//   RequireRegularFile: the path names a regular file (symlinks followed) of at most max_bytes.
//   ReadRegularFile:    the same, then the whole file as bytes; a file that grows past max_bytes
//                       while it is read is refused as well.
// Errors: ConfigError "<field> = <path>: <why>" (no such file, a directory, not a regular file,
// N bytes above the limit, read failure), the path made printable (Printable).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ehsteer {

/// Input limits of the readers (bytes). A scenario is a page of TOML; path files and CAN logs
/// are the large ones (a 24 h candump log of both channels is about 6 GB: logs that size are
/// cut up first).
inline constexpr std::uintmax_t kMaxScenarioFileBytes = 1u << 20;     // 1 MiB
inline constexpr std::uintmax_t kMaxPathFileBytes = 64u << 20;        // 64 MiB
inline constexpr std::uintmax_t kMaxCaptureFileBytes = 2048ull << 20;  // 2 GiB

void RequireRegularFile(std::string_view field, const std::string& path, std::uintmax_t max_bytes);
std::string ReadRegularFile(std::string_view field, const std::string& path,
                            std::uintmax_t max_bytes);

}  // namespace ehsteer
