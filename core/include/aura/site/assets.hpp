// aura/site/assets.hpp -- the site page's static files (core/src/site/page), compiled into
// the binary by core/src/api/embed_assets.cmake, so aura-site loads nothing at run time.
#pragma once

#include <string_view>
#include <vector>

#include "aura/api/assets.hpp"

namespace aura::site {

using api::Asset;

const std::vector<Asset>& assets();
// nullptr when no asset has that path.
const Asset* find_asset(std::string_view path);

}  // namespace aura::site
