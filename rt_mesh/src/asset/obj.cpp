// Wavefront OBJ reading and writing (asset/obj.h).
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "rt_mesh/asset/obj.h"

#include "rt_mesh/asset/file_io.h"

namespace rtm {

Result<Mesh> load_obj(const std::filesystem::path& path) {
  auto f = read_obj(path);
  if (!f) return f.error();
  return std::move(f->mesh);
}

Result<ObjFile> read_obj(const std::filesystem::path& path) {
  std::error_code dir_ec;
  if (std::filesystem::is_directory(path, dir_ec)) return make_error(path.string() + ": cannot open (a directory)");
  std::ifstream in(path);
  if (!in) return make_error(path.string() + ": cannot open (" + std::generic_category().message(errno) + ")");
  ObjFile file;
  Mesh& mesh = file.mesh;
  std::string line;
  std::size_t line_no = 0;
  std::vector<long> face, face_vt;
  auto where = [&] { return path.string() + ":" + std::to_string(line_no) + ": "; };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      // Three numbers (an optional fourth, w, and vertex colours are ignored).
      std::istringstream s(line.substr(2));
      double c[3];
      std::string tok;
      for (double& x : c) {
        if (!(s >> tok)) return make_error(where() + "vertex " + std::to_string(mesh.positions.size()) +
                                           ": expected three coordinates");
        const char* b = tok.data() + (tok[0] == '+' ? 1 : 0);
        const auto [ptr, ec] = std::from_chars(b, tok.data() + tok.size(), x);
        if (ec == std::errc::result_out_of_range)
          return make_error(where() + "vertex " + std::to_string(mesh.positions.size()) + ": coordinate '" +
                            tok.substr(0, 40) + "' is out of the range of a double");
        if (ec != std::errc() || ptr != tok.data() + tok.size())
          return make_error(where() + "vertex " + std::to_string(mesh.positions.size()) + ": malformed coordinate '" +
                            tok.substr(0, 40) + "'");
        if (!std::isfinite(x))
          return make_error(where() + "vertex " + std::to_string(mesh.positions.size()) + " is not finite");
      }
      mesh.positions.push_back({c[0], c[1], c[2]});
    } else if (line[0] == 'v' && line[1] == 't' && line.size() > 2 && (line[2] == ' ' || line[2] == '\t')) {
      // Texture coordinates: u and v (an optional w is ignored).
      std::istringstream s(line.substr(3));
      double c[2];
      std::string tok;
      for (double& x : c) {
        if (!(s >> tok)) return make_error(where() + "texture coordinate " + std::to_string(file.texcoords.size() / 2) +
                                           ": expected two numbers");
        const char* b = tok.data() + (tok[0] == '+' ? 1 : 0);
        const auto [ptr, ec] = std::from_chars(b, tok.data() + tok.size(), x);
        if (ec != std::errc() || ptr != tok.data() + tok.size() || !std::isfinite(x))
          return make_error(where() + "texture coordinate " + std::to_string(file.texcoords.size() / 2) +
                            ": malformed or not finite '" + tok.substr(0, 40) + "'");
      }
      file.texcoords.push_back(float(c[0]));
      file.texcoords.push_back(float(c[1]));
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      face.clear();
      face_vt.clear();
      std::istringstream s(line.substr(2));
      std::string tok;
      while (s >> tok) {
        long idx = 0;
        const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), idx);
        if (ec != std::errc() || (ptr != tok.data() + tok.size() && *ptr != '/'))
          return make_error(where() + "malformed face index '" + tok.substr(0, 40) + "'");
        const long n = static_cast<long>(mesh.positions.size());
        if (idx < 0) idx = n + idx + 1;  // relative index
        if (idx < 1 || idx > n)
          return make_error(where() + "face index " + tok.substr(0, 40) + " out of range (" + std::to_string(n) +
                            " vertices so far)");
        face.push_back(idx - 1);
        // "v/vt", "v/vt/vn" or "v//vn": the texture coordinate index, -1 for none.
        long vt = -1;
        if (ptr != tok.data() + tok.size() && ptr + 1 < tok.data() + tok.size() && ptr[1] != '/') {
          const char* t0 = ptr + 1;
          const auto [p2, e2] = std::from_chars(t0, tok.data() + tok.size(), vt);
          if (e2 != std::errc() || (p2 != tok.data() + tok.size() && *p2 != '/'))
            return make_error(where() + "malformed texture coordinate index in '" + tok.substr(0, 40) + "'");
          const long nt = static_cast<long>(file.texcoords.size() / 2);
          if (vt < 0) vt = nt + vt + 1;
          if (vt < 1 || vt > nt)
            return make_error(where() + "texture coordinate index in '" + tok.substr(0, 40) + "' out of range (" +
                              std::to_string(nt) + " so far)");
          vt -= 1;
        }
        face_vt.push_back(vt);
      }
      if (face.size() < 3) return make_error(where() + "face with fewer than 3 vertices");
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.push_back({static_cast<std::uint32_t>(face[0]), static_cast<std::uint32_t>(face[k]),
                                  static_cast<std::uint32_t>(face[k + 1])});
        file.triangle_texcoords.push_back({face_vt[0], face_vt[k], face_vt[k + 1]});
      }
    }
  }
  if (in.bad()) return make_error(path.string() + ": read error");
  if (mesh.positions.empty()) return make_error(path.string() + ": no vertices");
  if (mesh.triangles.empty()) return make_error(path.string() + ": no faces");
  return file;
}

Status save_obj(const std::filesystem::path& path, const Mesh& mesh) {
  std::string text;
  text.reserve(mesh.positions.size() * 40 + mesh.triangles.size() * 24);
  char line[128];
  for (const Vec3& p : mesh.positions) {
    const int n = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    text.append(line, std::size_t(n));
  }
  for (const Tri& t : mesh.triangles) {
    const int n = std::snprintf(line, sizeof line, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
    text.append(line, std::size_t(n));
  }
  return write_file_atomically(path, text);
}

}  // namespace rtm
