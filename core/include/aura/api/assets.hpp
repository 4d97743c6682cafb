// aura/api/assets.hpp -- the dashboard's static files, compiled into the binary.
//
// The files of core/src/api/dashboard/ are embedded at build time (embed_assets.cmake), so
// aura-host serves the dashboard with nothing loaded from elsewhere at run time.
#pragma once

#include <string_view>
#include <vector>

namespace aura::api {

struct Asset {
  std::string_view path;          // URL path, e.g. "/index.html"
  std::string_view content_type;  // e.g. "text/html; charset=utf-8"
  std::string_view data;
};

const std::vector<Asset>& assets();
// nullptr when no asset has that path.
const Asset* find_asset(std::string_view path);

}  // namespace aura::api
