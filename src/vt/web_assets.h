// The operator page's static files (web/), compiled into ehsteer by embed_web.cmake so the VT
// needs no files and no network at run time.
#pragma once

#include <cstddef>
#include <string_view>

namespace ehsteer::vt {

struct WebAsset {
  std::string_view path;  ///< URL path, e.g. "/app.js"
  std::string_view mime;
  std::string_view body;
};

/// nullptr when no asset has this path ("/" is index.html).
const WebAsset* FindWebAsset(std::string_view path);

}  // namespace ehsteer::vt
