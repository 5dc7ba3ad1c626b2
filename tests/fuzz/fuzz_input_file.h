// A private temporary folder for the fuzz targets that read files (the
// loaders take paths and resolve URIs against the file's folder): made once,
// removed at exit; write() puts one input there.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fuzz {

inline std::filesystem::path& input_dir() {
  static std::filesystem::path dir;
  return dir;
}

/// Call from LLVMFuzzerInitialize; `name` names the folder (rtmesh_NAME.XXXXXX).
inline void make_input_dir(const char* name) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (std::string("rtmesh_") + name + ".XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) {
    std::perror("mkdtemp");
    std::abort();
  }
  input_dir() = tmpl;
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(input_dir(), ec);
  });
}

/// Writes the input as input_dir()/file and returns the path.
inline std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const std::string& file) {
  const std::filesystem::path path = input_dir() / file;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace fuzz
