#ifndef OBJMEM_HTTP_CONSOLE_ASSETS_H_
#define OBJMEM_HTTP_CONSOLE_ASSETS_H_

#include <span>
#include <string_view>

namespace objmem::http {

// One file of the console (http/console/), embedded at build time.
struct ConsoleAsset {
  std::string_view path;   // "/index.html"
  std::string_view bytes;  // the file's contents
};

std::span<const ConsoleAsset> ConsoleAssets();

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_CONSOLE_ASSETS_H_
