#include "common/file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "common/error.h"

namespace ehsteer {

namespace fs = std::filesystem;

void RequireRegularFile(std::string_view field, const std::string& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    ThrowConfigError(field, path, ec && ec != std::errc::no_such_file_or_directory
                                      ? fmt::format("cannot be opened: {}", ec.message())
                                      : std::string("no such file"));
  }
  if (fs::is_directory(st)) ThrowConfigError(field, path, "is a directory, not a regular file");
  if (!fs::is_regular_file(st)) {
    ThrowConfigError(field, path, "is not a regular file (a device, FIFO or socket)");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) ThrowConfigError(field, path, fmt::format("cannot be opened: {}", ec.message()));
  if (size > max_bytes) {
    ThrowConfigError(field, path,
                     fmt::format("is {} bytes, more than the limit of {} bytes", size, max_bytes));
  }
}

std::string ReadRegularFile(std::string_view field, const std::string& path,
                            std::uintmax_t max_bytes) {
  RequireRegularFile(field, path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowConfigError(field, path, fmt::format("cannot be opened: {}", std::strerror(errno)));
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      ThrowConfigError(field, path, fmt::format("grew past the limit of {} bytes while read", max_bytes));
    }
  }
  if (in.bad()) ThrowConfigError(field, path, "read failed");
  return text;
}

}  // namespace ehsteer
