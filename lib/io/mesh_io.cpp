// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/mesh_io.h"
#include "io/gltf.h"
#include "io/mesh_check.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "common/csv.h"
#include "common/error.h"
#include "common/input.h"
#include "common/tubes.h"

namespace workspan {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string quoted(const std::filesystem::path& path) {
  return "'" + path.string() + "'";
}

/// Build a mesh from a polygon soup: fan-triangulate, check indices, merge exactly equal
/// positions (assimp joins vertices per sub-mesh only; STL has none to join).
TriangleMesh from_soup(const std::filesystem::path& path,
                       const std::vector<std::array<double, 3>>& P,
                       const std::vector<std::vector<std::size_t>>& polygons) {
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(P.size());
  std::vector<std::array<double, 3>> kept;
  for (std::size_t i = 0; i < P.size(); ++i) {
    for (const double c : P[i]) {
      if (!std::isfinite(c)) {
        throw InputError("mesh file " + quoted(path) + ": vertex " + std::to_string(i) +
                         " has a non-finite coordinate; fix or re-export the mesh");
      }
    }
    const auto [it, fresh] = index_of.emplace(P[i], static_cast<int>(kept.size()));
    if (fresh) kept.push_back(P[i]);
    remap[i] = it->second;
  }
  std::vector<std::array<int, 3>> triangles;
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& poly = polygons[f];
    for (const std::size_t v : poly) {
      if (v >= P.size()) {
        throw InputError("mesh file " + quoted(path) + ": face " + std::to_string(f) +
                         " uses vertex " + std::to_string(v) + " but there are only " +
                         std::to_string(P.size()) + " vertices; fix or re-export the mesh");
      }
    }
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      triangles.push_back({remap[poly[0]], remap[poly[k]], remap[poly[k + 1]]});
    }
  }
  if (triangles.empty()) {
    throw InputError("mesh file " + quoted(path) +
                     " holds no triangle (a point cloud?); give a triangle mesh, or pass point "
                     "files where points are expected");
  }
  TriangleMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    for (int c = 0; c < 3; ++c) mesh.V(static_cast<Eigen::Index>(i), c) = kept[i][c];
  }
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(f), c) = triangles[f][c];
  }
  return mesh;
}

/// Write the raw bytes of `value` in little-endian order.
template <typename T>
void put_le(std::ostream& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.write(bytes, sizeof(T));
}

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw InputError("cannot write " + quoted(path) +
                     "; check that its folder exists and is writable");
  }
  return out;
}

void finish(std::ofstream& out, const std::filesystem::path& path) {
  out.flush();
  if (!out) {
    const int error = errno;  // ENOSPC (a full disk) or EFBIG (past ulimit -f)
    throw InputError("writing " + quoted(path) + " failed (" +
                     std::strerror(error != 0 ? error : EIO) +
                     "); check the free space of the disk and the file size limit (ulimit -f)");
  }
}

}  // namespace

TriangleMesh read_mesh(const std::filesystem::path& path) {
  check_input_file(path, "mesh file");
  const std::string ext = lower_extension(path);
  if (ext == ".ply" || ext == ".off" || ext == ".obj" || ext == ".stl") {
    const MeshSoup soup = ext == ".ply"   ? read_ply_soup(path)
                          : ext == ".off" ? read_off_soup(path)
                          : ext == ".obj" ? read_obj_soup(path)
                                          : read_stl_soup(path);
    return from_soup(path, soup.points, soup.polygons);
  }
  if (ext == ".gltf" || ext == ".glb") {
    const MeshSoup soup = read_gltf_soup(path);
    return from_soup(path, soup.points, soup.polygons);
  }
  throw InputError("mesh file " + quoted(path) + " has an unknown extension '" + ext +
                   "'; use .ply, .off, .obj, .stl, .gltf or .glb");
}

void write_mesh_ply(const std::filesystem::path& path, const TriangleMesh& mesh,
                    const PlyWriteOptions& options) {
  const bool colours = options.vertex_colors.rows() > 0;
  if (colours && options.vertex_colors.rows() != mesh.V.rows()) {
    throw InputError("write_mesh_ply: " + std::to_string(options.vertex_colors.rows()) +
                     " colours for " + std::to_string(mesh.V.rows()) +
                     " vertices; give one colour per vertex");
  }
  std::ofstream out = open_for_writing(path);
  out << "ply\nformat " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment written by workspan\n"
      << "element vertex " << mesh.V.rows() << "\n"
      << "property double x\nproperty double y\nproperty double z\n";
  if (colours) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << mesh.F.rows() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    if (options.binary) {
      for (int c = 0; c < 3; ++c) put_le(out, mesh.V(i, c));
      if (colours) {
        for (int c = 0; c < 3; ++c) put_le(out, options.vertex_colors(i, c));
      }
    } else {
      out << format_double(mesh.V(i, 0)) << ' ' << format_double(mesh.V(i, 1)) << ' '
          << format_double(mesh.V(i, 2));
      if (colours) {
        for (int c = 0; c < 3; ++c) out << ' ' << static_cast<int>(options.vertex_colors(i, c));
      }
      out << '\n';
    }
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (options.binary) {
      put_le(out, static_cast<std::uint8_t>(3));
      for (int c = 0; c < 3; ++c) put_le(out, static_cast<std::int32_t>(mesh.F(f, c)));
    } else {
      out << "3 " << mesh.F(f, 0) << ' ' << mesh.F(f, 1) << ' ' << mesh.F(f, 2) << '\n';
    }
  }
  finish(out, path);
}

void write_ply_lines(const std::filesystem::path& path, const Eigen::MatrixX3d& V,
                     const Eigen::MatrixX2i& E) {
  std::ofstream out = open_for_writing(path);
  out << "ply\nformat ascii 1.0\ncomment written by workspan\n"
      << "element vertex " << V.rows() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "element edge " << E.rows() << "\n"
      << "property int vertex1\nproperty int vertex2\nend_header\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out << format_double(V(i, 0)) << ' ' << format_double(V(i, 1)) << ' ' << format_double(V(i, 2))
        << '\n';
  }
  for (Eigen::Index e = 0; e < E.rows(); ++e) out << E(e, 0) << ' ' << E(e, 1) << '\n';
  finish(out, path);
}

std::filesystem::path tubes_path(const std::filesystem::path& lines) {
  std::filesystem::path tubes = lines;
  tubes.replace_filename(lines.stem().string() + "_tubes.ply");
  return tubes;
}

void write_line_set(const std::filesystem::path& lines, const std::filesystem::path& tubes,
                    const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E) {
  write_ply_lines(lines, V, E);
  write_mesh_ply(tubes, line_tubes(V, E, tube_radius(V, E)));
}

}  // namespace workspan
