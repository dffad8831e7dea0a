// SPDX-License-Identifier: GPL-3.0-or-later
// MeshQuery::signed_distance with a hint (mesh/query.h): the face of a nearby point bounds the
// search, and the answer is signed_distance's, bit for bit, and its face the same, whatever the
// hint.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "common/threads.h"
#include "mesh/primitives.h"
#include "mesh/query.h"

using namespace workspan;

TEST_CASE("mesh query: a hinted signed distance is the unhinted one, bit for bit",
          "[mesh][query]") {
  // A fine curved surface (the faces of its mesh meet at shallow angles, many near-ties), a
  // ring sector with edges and corners, and a box with exact ties on its edges.
  const TriangleMesh meshes[] = {
      icosphere_mesh(0.12, 4), ring_sector_mesh(0.05, 0.2, 0.1, 0.3, 4.5, 48),
      box_mesh(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.05, 0.2, 0.3))};
  for (const TriangleMesh& mesh : meshes) {
    const MeshQuery query(mesh);
    const int faces = int(mesh.F.rows());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.4, 0.4), step(-0.004, 0.004);
    std::uniform_int_distribution<int> any_face(0, faces - 1);
    // A walk (each point near the one before, as a recording's samples), jumps, points on the
    // box's planes and edges (exact ties), and hints that are near, random, stale or invalid.
    int chained = -1, searched = 0;
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    for (int k = 0; k < 4000; ++k) {
      if (k % 400 == 0) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
      p += Eigen::Vector3d(step(rng), step(rng), step(rng));
      Eigen::Vector3d q = p;
      if (k % 7 == 0) q.x() = 0.05;                // on a plane of the box
      if (k % 11 == 0) q.head<2>() << 0.05, -0.1;  // on an edge of the box
      const double expected = query.signed_distance(q);
      const double walked = query.signed_distance(q, chained);
      REQUIRE(chained >= 0);
      REQUIRE(chained < faces);
      CHECK(std::signbit(walked) == std::signbit(expected));
      CHECK(walked == expected);
      // The face found is the one the search without a hint finds (of faces as near, the same).
      int plain = -1;
      CHECK(query.signed_distance(q, plain) == expected);
      CHECK(chained == plain);
      for (int hint : {any_face(rng), plain, faces, -7}) {
        CHECK(query.signed_distance(q, hint) == expected);
        CHECK(hint == plain);
        ++searched;
      }
    }
    CHECK(searched == 16000);
    // Far away (searched from the point at kFarDiagonals box diagonals) and on a vertex.
    for (const Eigen::Vector3d& q :
         {Eigen::Vector3d(1e9, -3e8, 2e8), Eigen::Vector3d(mesh.V.row(0))}) {
      int hint = any_face(rng);
      CHECK(query.signed_distance(q, hint) == query.signed_distance(q));
    }
  }
}

TEST_CASE("mesh query: a hierarchy built on several threads is the one built on one",
          "[mesh][query][threads]") {
  struct RestoreThreads {
    ~RestoreThreads() { set_thread_count(0); }
  } restore;
  // Past the size from which subtrees are built on threads of their own (81,920 faces), with
  // faces in a shuffled order so that the splits move them.
  TriangleMesh mesh = icosphere_mesh(0.1, 6);
  std::mt19937 rng(5);
  for (Eigen::Index f = mesh.F.rows() - 1; f > 0; --f)
    mesh.F.row(f).swap(mesh.F.row(std::uniform_int_distribution<Eigen::Index>(0, f)(rng)));
  set_thread_count(1);
  const MeshQuery one(mesh);
  for (const int threads : {2, 3, 8}) {
    INFO(threads << " threads");
    set_thread_count(threads);
    const MeshQuery several(mesh);
    std::uniform_real_distribution<double> u(-0.15, 0.15);
    std::vector<MeshHit> a, b;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng)), q(u(rng), u(rng), u(rng));
      Eigen::Vector3d ca, cb;
      REQUIRE(one.signed_distance(p, &ca) == several.signed_distance(p, &cb));
      REQUIRE(ca == cb);
      int ha = -1, hb = -1;
      CHECK(one.signed_distance(q, ha) == several.signed_distance(q, hb));
      CHECK(ha == hb);
      const bool da = one.segment_hits(p, q, a), db = several.segment_hits(p, q, b);
      REQUIRE(da == db);
      REQUIRE(a.size() == b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].face == b[i].face);
        CHECK(a[i].point == b[i].point);
      }
    }
  }
}
