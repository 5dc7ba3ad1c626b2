// Whole-file reads and atomic writes (asset/file_io.h).
#include "rt_mesh/asset/file_io.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <fstream>
#include <string>
#include <system_error>

namespace rtm {

namespace fs = std::filesystem;

Status write_file_atomically(const fs::path& path, std::string_view bytes) {
  // A temporary name of this process and call: two writers of one path (two
  // processes, or two threads) each rename a whole file into place, the last
  // one wins, and neither loses its temporary to the other.
  static std::atomic<unsigned> serial{0};
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return make_error(path.string() + ": cannot write (" + std::generic_category().message(errno) + ")");
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return make_error(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    return make_error(path.string() + ": cannot rename into place (" + ec.message() + ")");
  }
  return {};
}

Result<std::vector<unsigned char>> read_file(const fs::path& path, std::uint64_t max_bytes) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return make_error(path.string() + ": cannot open (" +
                      (ec ? ec.message() : std::string(fs::exists(path) ? "not a regular file" : "no such file")) + ")");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return make_error(path.string() + ": cannot read (" + ec.message() + ")");
  if (size > max_bytes)
    return make_error(path.string() + ": file size " + std::to_string(size) + " exceeds the limit " +
                      std::to_string(max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string() + ": cannot open (" + std::generic_category().message(errno) + ")");
  std::vector<unsigned char> data(static_cast<std::size_t>(size));
  if (size > 0) in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (!in || static_cast<std::uintmax_t>(in.gcount()) != size) return make_error(path.string() + ": read error");
  return data;
}

}  // namespace rtm
