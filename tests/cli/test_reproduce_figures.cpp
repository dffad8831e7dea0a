// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan reproduce --only fig5_pipeline` and `--only fig6_contours` write every file they
// promise: each mesh readable by read_mesh, each point cloud by read_point_file, each line set
// as a line set (edges indexing its vertices), and tables with one row per scenario and variant
// (a preset with a mapping model: paper_tps, recommended_radial, recommended_flow,
// recommended_tps), and height, loop or line. The fold-free models fold nowhere.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/mesh_io.h"
#include "io/points.h"
#include "support/support.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

/// A CSV table with text fields (quoted where they hold commas), as the experiments write.
struct TextTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return int(i);
    FAIL("no column " << name);
    return -1;
  }
  double number(std::size_t row, const std::string& name) const {
    return std::stod(rows[row][std::size_t(column(name))]);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][std::size_t(column(name))];
  }
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

TextTable read_table(const fs::path& path) {
  std::istringstream in(read_text(path));
  TextTable t;
  std::string line;
  REQUIRE(std::getline(in, line));
  t.columns = split_csv(line);
  while (std::getline(in, line)) {
    t.rows.push_back(split_csv(line));
    REQUIRE(t.rows.back().size() == t.columns.size());
  }
  return t;
}

/// An ASCII PLY line set as write_ply_lines writes it.
struct LineSet {
  Eigen::MatrixX3d V;
  Eigen::MatrixX2i E;
};

LineSet read_line_set(const fs::path& path) {
  INFO(path.string());
  std::istringstream in(read_text(path));
  std::string line, word;
  Eigen::Index nv = -1, ne = -1;
  int vertex_properties = 0;
  std::string element;
  REQUIRE(std::getline(in, line));
  REQUIRE(line == "ply");
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    ls >> word;
    if (word == "format") {
      ls >> word;
      REQUIRE(word == "ascii");
    } else if (word == "element") {
      Eigen::Index count = 0;
      ls >> element >> count;
      (element == "vertex" ? nv : ne) = count;
    } else if (word == "property" && element == "vertex") {
      ++vertex_properties;
    }
  }
  REQUIRE(nv >= 0);
  REQUIRE(ne >= 0);
  REQUIRE(vertex_properties == 3);
  LineSet s;
  s.V.resize(nv, 3);
  s.E.resize(ne, 2);
  for (Eigen::Index i = 0; i < nv; ++i) REQUIRE(in >> s.V(i, 0) >> s.V(i, 1) >> s.V(i, 2));
  for (Eigen::Index e = 0; e < ne; ++e) {
    REQUIRE(in >> s.E(e, 0) >> s.E(e, 1));
    REQUIRE(s.E.row(e).minCoeff() >= 0);
    REQUIRE(s.E.row(e).maxCoeff() < nv);
  }
  CHECK_FALSE(in >> word);  // nothing after the edges
  // read_point_file reads the same vertices (it skips the edge element).
  CHECK(workspan::read_point_file(path).positions.rows() == nv);
  return s;
}

/// Every .ply under `dir`, by name relative to it.
/// The line set `rel` under `dir`, with the tubes written beside it (io/mesh_io.h,
/// write_line_set): both go into `expected`, and the tubes hold 4 (6 - 1) triangles per segment
/// of nonzero length.
LineSet read_line_set_and_tubes(const fs::path& dir, const std::string& rel,
                                std::set<std::string>& expected) {
  const LineSet ls = read_line_set(dir / rel);
  const std::string tubes = workspan::tubes_path(fs::path(rel)).string();
  expected.insert(rel);
  expected.insert(tubes);
  Eigen::Index segments = 0;
  for (Eigen::Index e = 0; e < ls.E.rows(); ++e)
    segments += (ls.V.row(ls.E(e, 0)) - ls.V.row(ls.E(e, 1))).norm() > 0.0 ? 1 : 0;
  const workspan::TriangleMesh t = workspan::read_mesh(dir / tubes);
  CHECK(t.F.rows() == 20 * segments);
  return ls;
}

std::set<std::string> ply_files(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".ply") names.insert(fs::relative(e.path(), dir).string());
  return names;
}

const std::vector<std::string> kScenarioFolders = {"1_container_to_mug", "2_wrist_to_pot",
                                                   "3_shoulder_to_pot"};
/// Folder names <preset>_<model>, in the order of the tables' rows.
const std::vector<std::string> kVariants = {"paper_tps", "recommended_radial", "recommended_flow",
                                            "recommended_tps"};

}  // namespace

TEST_CASE("reproduce: fig5_pipeline writes the meshes of Figure 5 and its table",
          "[cli][experiments]") {
  ScratchDir dir;
  const auto r = run_workspan("reproduce --only fig5_pipeline --out out", dir.path());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path out = dir / "out/fig5_pipeline";

  const TextTable t = read_table(out / "fig5.csv");
  REQUIRE(t.rows.size() == 12);  // 3 scenarios x 4 variants
  std::set<std::string> seen;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    INFO(t.text(i, "scenario") << " " << t.text(i, "variant"));
    seen.insert(t.text(i, "scenario") + "/" + t.text(i, "variant"));
    CHECK(t.text(i, "variant") == t.text(i, "preset") + "_" + t.text(i, "model"));
    CHECK(t.number(i, "pairs") >= 5);
    CHECK(t.number(i, "max_residual_m") <= 1e-10);  // every model interpolates its pairs
    for (const char* c : {"boundary_inside", "samples_inside", "folded", "folded_grid"}) {
      CHECK(t.number(i, c) >= 0.0);
      CHECK(t.number(i, c) <= 1.0);
    }
    if (t.text(i, "model") != "tps") {  // fold-free by construction or by check
      CHECK(t.number(i, "folded") == 0.0);
      CHECK(t.number(i, "folded_grid") == 0.0);
    }
    if (t.text(i, "model") == "flow") CHECK(t.number(i, "flow_steps") >= 1);
    CHECK(t.number(i, "mapped_volume_m3") > 0.0);
  }
  CHECK(seen.size() == 12);
  const std::string md = read_text(out / "fig5.md");
  for (const char* label :
       {"| 1: container -> mug | paper | tps |", "| 2: wrist -> pot | recommended | radial |",
        "| 2: wrist -> pot | recommended | flow |", "| 3: shoulder -> pot | recommended | tps |"})
    CHECK_THAT(md, Contains(label));

  std::set<std::string> expected;
  std::size_t row = 0;
  for (const std::string& sc : kScenarioFolders) {
    INFO(sc);
    for (const char* side : {"master", "slave"}) {
      const std::string name = sc + "/" + side + "_demonstration.ply";
      expected.insert(name);
      const workspan::PointSet p = workspan::read_point_file(out / name);
      CHECK(p.positions.rows() == 45000);  // 45 s at 1 kHz
      CHECK(p.extra_column("t") >= 0);
    }
    for (const std::string& preset : kVariants) {
      INFO(preset);
      const fs::path pd = out / sc / preset;
      for (const char* mesh :
           {"master_boundary.ply", "slave_boundary.ply", "mapped_master_boundary.ply",
            "normalised_master_boundary.ply", "normalised_slave_boundary.ply"}) {
        expected.insert(sc + "/" + preset + "/" + mesh);
        const workspan::TriangleMesh m = workspan::read_mesh(pd / mesh);
        CHECK(m.F.rows() > 0);
      }
      // The rows of the table follow the folders (scenario, then variant).
      CHECK(t.text(row, "variant") == preset);
      const workspan::TriangleMesh mb = workspan::read_mesh(pd / "master_boundary.ply");
      CHECK(mb.V.rows() == Eigen::Index(t.number(row, "master_boundary_vertices")));
      // A normalised boundary has extent 1 along every axis (section III-B).
      for (const char* side : {"master", "slave"}) {
        const workspan::TriangleMesh n =
            workspan::read_mesh(pd / ("normalised_" + std::string(side) + "_boundary.ply"));
        const Eigen::RowVector3d extent = n.V.colwise().maxCoeff() - n.V.colwise().minCoeff();
        CHECK(extent.isApprox(Eigen::RowVector3d::Ones(), 1e-12));
      }
      // The pairs: one segment from each master landmark to its slave partner.
      const Eigen::Index pairs = Eigen::Index(t.number(row, "pairs"));
      const std::string pdr = sc + "/" + preset + "/";
      const LineSet lp = read_line_set_and_tubes(out, pdr + "landmark_pairs.ply", expected);
      CHECK(lp.V.rows() == 2 * pairs);
      REQUIRE(lp.E.rows() == pairs);
      for (Eigen::Index e = 0; e < pairs; ++e) CHECK(lp.E(e, 1) == lp.E(e, 0) + pairs);
      for (const char* lines : {"landmark_rays.ply", "normalised_landmark_lines.ply"}) {
        const LineSet ls = read_line_set_and_tubes(out, pdr + lines, expected);
        CHECK(ls.E.rows() == 2 * pairs);  // one ray per landmark, master and slave
      }
      for (const char* other :
           {"landmarks.csv", "master_samples.csv", "slave_samples.csv", "report.json"})
        CHECK(fs::is_regular_file(pd / other));
      ++row;
    }
  }
  CHECK(ply_files(out) == expected);
}

TEST_CASE("reproduce: fig6_contours writes the paths and lines of Figure 6 and its tables",
          "[cli][experiments]") {
  ScratchDir dir;
  const auto r = run_workspan("reproduce --only fig6_contours --out out", dir.path());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path out = dir / "out/fig6_contours";

  // 3 scenarios x 4 heights x 2 loops (object wall, slave boundary) x 4 variants.
  const TextTable t = read_table(out / "fig6.csv");
  REQUIRE(t.rows.size() == 96);
  std::set<std::string> keys;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    keys.insert(t.text(i, "scenario") + t.text(i, "height_m") + t.text(i, "contour") +
                t.text(i, "variant"));
    CHECK(t.text(i, "variant") == t.text(i, "preset") + "_" + t.text(i, "model"));
    if (t.text(i, "model") != "tps") {
      CHECK(t.number(i, "g_folded_samples") == 0.0);
      CHECK(t.number(i, "g_folded_grid") == 0.0);
    }
    // det dg/dx > 0 everywhere for the radial model, so no solution lies on a mirrored branch.
    if (t.text(i, "model") == "radial") CHECK(t.number(i, "folded_points") == 0);
    const double points = t.number(i, "points"), converged = t.number(i, "converged");
    CHECK(points == 180);
    CHECK(converged <= points);
    // Converged points meet the tolerance, so a fully converged loop does.
    if (converged == points) CHECK(t.number(i, "max_residual_m") <= 1e-12);
    CHECK(t.number(i, "folded_points") + t.number(i, "stalled_points") <= points);
    for (const char* c : {"contour_inside_slave_boundary", "path_inside_master_boundary"}) {
      CHECK(t.number(i, c) >= 0.0);
      CHECK(t.number(i, c) <= 1.0);
    }
    // A loop at 90 % of the way to the slave boundary lies inside it.
    if (t.text(i, "contour") == "slave boundary")
      CHECK(t.number(i, "contour_inside_slave_boundary") == 1.0);
    CHECK(t.number(i, "master_path_length_m") > 0.0);
  }
  CHECK(keys.size() == 96);

  // Scenario 3's lines: 9 offsets in each of 2 directions, for every variant.
  const TextTable lines = read_table(out / "fig6_lines.csv");
  REQUIRE(lines.rows.size() == 72);
  for (std::size_t i = 0; i < lines.rows.size(); ++i) {
    CHECK(lines.number(i, "deviation") >= 0.0);
    CHECK(lines.number(i, "middle_half_deviation") >= 0.0);
    CHECK(std::abs(lines.number(i, "offset_fraction")) <= 0.8 + 1e-12);
  }
  const std::string md = read_text(out / "fig6.md");
  CHECK_THAT(md,
             Contains("| 2: wrist -> pot | -14.0 | object wall | paper | tps |") &&
                 Contains("| 3: shoulder -> pot | 42.0 | slave boundary | recommended | "
                          "radial |") &&
                 Contains("| 1: container -> mug | 10.0 | object wall | recommended | flow |") &&
                 Contains("| along x | 0.0 | 0.0 |") && Contains("| along y |"));

  std::set<std::string> expected;
  const Eigen::Index loop_points = 4 * 180;
  for (const std::string& sc : kScenarioFolders) {
    INFO(sc);
    const LineSet wall = read_line_set_and_tubes(out, sc + "/wall_contours.ply", expected);
    CHECK(wall.V.rows() == loop_points);
    CHECK(wall.E.rows() == loop_points);  // 4 closed loops
    for (const std::string& preset : kVariants) {
      for (const char* f :
           {"boundary_contours.ply", "master_paths_wall.ply", "master_paths_boundary.ply"}) {
        const LineSet s = read_line_set_and_tubes(out, sc + "/" + preset + "/" + f, expected);
        CHECK(s.V.rows() == loop_points);
        CHECK(s.E.rows() <= loop_points);  // a segment with an unsolved end is left out
      }
    }
  }
  const Eigen::Index line_points = 18 * 101;
  const LineSet master =
      read_line_set_and_tubes(out, "3_shoulder_to_pot/master_lines.ply", expected);
  CHECK(master.V.rows() == line_points);
  CHECK(master.E.rows() == 18 * 100);
  for (const std::string& preset : kVariants) {
    const LineSet mapped =
        read_line_set_and_tubes(out, "3_shoulder_to_pot/" + preset + "/mapped_lines.ply", expected);
    CHECK(mapped.V.rows() == line_points);
    CHECK(mapped.E == master.E);
  }
  CHECK(ply_files(out) == expected);
}
