// For the libFuzzer targets whose reader takes a path (libxdf and libbiosig open the file
// themselves): the input written to one scratch file per process, under the extension the
// reader goes by.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace saferoute::fuzzing {

inline std::string scratch_file(const std::uint8_t* data, std::size_t size,
                                const std::string& extension) {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("saferoute-fuzz-" + std::to_string(::getpid()) + extension))
                                      .string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace saferoute::fuzzing
