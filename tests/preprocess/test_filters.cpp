// SPDX-License-Identifier: GPL-3.0-or-later
// Preprocessing (lib/preprocess): down-sampling keeps order and count, the fast filters match
// PCL's, the voxel guard survives PCL's int32 limit, out-of-range parameters are refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "common/error.h"
#include "common/threads.h"
#include "preprocess/kdtree.h"
#include "preprocess/pipeline.h"

using workspan::FilterBackend;
using workspan::InputError;

namespace {

/// A demonstration-like cloud: a smooth random walk sampled densely (pauses give near
/// duplicates), plus `outliers` spikes 1-5 cm off the path. Returns the outlier flags.
Eigen::MatrixX3d walk(int n, unsigned seed, double outlier_fraction, std::vector<bool>* flags) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixX3d P(n, 3);
  Eigen::RowVector3d p(0, 0, 0), v(0, 0, 0);
  for (int i = 0; i < n; ++i) {
    v = 0.995 * v + 2e-5 * Eigen::RowVector3d(g(rng), g(rng), g(rng));
    p += v;
    if (p.norm() > 0.1) v -= 2e-4 * p;  // stay within about 10 cm
    P.row(i) = p + 1e-4 * Eigen::RowVector3d(g(rng), g(rng), g(rng));
  }
  if (flags) flags->assign(static_cast<std::size_t>(n), false);
  const int count = static_cast<int>(outlier_fraction * n);
  for (int j = 0; j < count; ++j) {
    const int i = static_cast<int>(u(rng) * n) % n;
    Eigen::RowVector3d d(g(rng), g(rng), g(rng));
    P.row(i) += d.normalized() * (0.01 + 0.04 * u(rng));
    if (flags) (*flags)[static_cast<std::size_t>(i)] = true;
  }
  return P;
}

Eigen::MatrixX3d rows(const Eigen::MatrixX3d& P, const std::vector<Eigen::Index>& kept) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = P.row(kept[i]);
  return out;
}

}  // namespace

TEST_CASE("temporal down-sampling keeps m samples in order, first and last included",
          "[preprocess]") {
  for (const auto& [n, m] :
       std::vector<std::pair<int, int>>{{45000, 5000}, {10, 3}, {7, 6}, {100, 2}}) {
    INFO(n << " -> " << m);
    const auto r = workspan::temporal_downsample(n, m);
    REQUIRE(static_cast<int>(r.kept.size()) == m);
    CHECK(r.kept.front() == 0);
    CHECK(r.kept.back() == n - 1);
    CHECK(std::adjacent_find(r.kept.begin(), r.kept.end(), std::greater_equal<>()) == r.kept.end());
    CHECK(r.report.removed() == n - m);
    // Even spacing: consecutive gaps differ by at most one sample.
    std::vector<Eigen::Index> gaps;
    for (std::size_t j = 1; j < r.kept.size(); ++j) gaps.push_back(r.kept[j] - r.kept[j - 1]);
    CHECK(*std::max_element(gaps.begin(), gaps.end()) -
              *std::min_element(gaps.begin(), gaps.end()) <=
          1);
  }
  CHECK(workspan::temporal_downsample(5, 9).kept.size() == 5);
  CHECK(workspan::temporal_downsample(5, 1).kept == std::vector<Eigen::Index>{0});
  CHECK_THROWS_AS(workspan::temporal_downsample(5, 0), InputError);
}

TEST_CASE("k-d tree: k nearest and radius counts equal brute force, duplicates included",
          "[preprocess]") {
  Eigen::MatrixX3d P = walk(3000, 5, 0.01, nullptr);
  P.middleRows(100, 200).rowwise() = P.row(100);  // a resting hand: 200 identical samples
  const workspan::KdTree3 tree(P);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index qi = static_cast<Eigen::Index>(rng() % 3000);
    const Eigen::Vector3d q = P.row(qi).transpose();
    std::vector<double> all(3000);
    for (int i = 0; i < 3000; ++i)
      all[static_cast<std::size_t>(i)] = (P.row(i).transpose() - q).squaredNorm();
    std::vector<double> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    Eigen::Index index[21];
    double d2[21];
    REQUIRE(tree.nearest(q, 21, index, d2) == 21);
    for (int j = 0; j < 21; ++j) {
      CHECK(d2[j] == Approx(sorted[static_cast<std::size_t>(j)]).epsilon(1e-12));
      CHECK(all[static_cast<std::size_t>(index[j])] == Approx(d2[j]).epsilon(1e-12));
    }
    const double r = 0.002;
    const auto brute = std::count_if(all.begin(), all.end(), [&](double d) { return d <= r * r; });
    CHECK(tree.count_within(q, r, 1 << 30) == brute);
    CHECK(tree.count_within(q, r, 3) == std::min<Eigen::Index>(brute, 3));
  }
}

TEST_CASE("statistical filter: the fast implementation keeps the same points as PCL's",
          "[preprocess]") {
  Eigen::MatrixX3d P = walk(20000, 11, 0.01, nullptr);
  P.middleRows(500, 300).rowwise() = P.row(500);  // duplicates, where PCL's search is slow
  for (const auto& [k, std_ratio] :
       std::vector<std::pair<int, double>>{{20, 2.0}, {8, 1.0}, {30, 3.0}}) {
    INFO("k=" << k << " std_ratio=" << std_ratio);
    const auto fast = workspan::statistical_outlier_removal(P, {.k = k, .std_ratio = std_ratio});
    const auto pcl = workspan::statistical_outlier_removal(
        P, {.k = k, .std_ratio = std_ratio, .backend = FilterBackend::Pcl});
    // PCL works in float: a point within float rounding of the threshold may fall either way.
    std::vector<Eigen::Index> diff;
    std::set_symmetric_difference(fast.kept.begin(), fast.kept.end(), pcl.kept.begin(),
                                  pcl.kept.end(), std::back_inserter(diff));
    CHECK(diff.size() <= 2);
    CHECK(fast.report.removed() > 0);
  }
}

TEST_CASE("radius filter: the fast implementation keeps the same points as PCL's", "[preprocess]") {
  const Eigen::MatrixX3d P = walk(20000, 12, 0.01, nullptr);
  for (const auto& [radius, min] :
       std::vector<std::pair<double, int>>{{0.005, 5}, {0.002, 2}, {0.01, 20}}) {
    INFO("radius=" << radius << " min=" << min);
    const auto fast =
        workspan::radius_outlier_removal(P, {.radius = radius, .min_neighbours = min});
    const auto pcl = workspan::radius_outlier_removal(
        P, {.radius = radius, .min_neighbours = min, .backend = FilterBackend::Pcl});
    std::vector<Eigen::Index> diff;
    std::set_symmetric_difference(fast.kept.begin(), fast.kept.end(), pcl.kept.begin(),
                                  pcl.kept.end(), std::back_inserter(diff));
    CHECK(diff.size() <= 2);
    CHECK(fast.report.removed() > 0);
  }
}

TEST_CASE(
    "voxel down-sampling of a recording-like random walk keeps exactly the sample nearest "
    "each voxel's centre, the earliest on a tie",
    "[preprocess]") {
  // Consecutive samples share voxels (the fast path reuses the last voxel's slot) and the
  // walk visits thousands of voxels (the hash table grows several times).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> step(0.0, 2e-4);
  Eigen::MatrixX3d P(60000, 3);
  Eigen::RowVector3d x(0.01, -0.02, 0.03);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    for (int a = 0; a < 3; ++a) x(a) += step(rng);
    P.row(i) = x;
  }
  P.row(P.rows() - 1) = P.row(P.rows() - 3);  // an exact tie: the earlier row must win
  const double leaf = 0.001;
  std::map<std::array<long, 3>, std::pair<double, Eigen::Index>> best;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    std::array<long, 3> v;
    double d = 0.0;
    for (int a = 0; a < 3; ++a) {
      v[static_cast<std::size_t>(a)] = static_cast<long>(std::floor(P(i, a) / leaf));
      const double c = (static_cast<double>(v[static_cast<std::size_t>(a)]) + 0.5) * leaf;
      d += (P(i, a) - c) * (P(i, a) - c);
    }
    const auto [it, fresh] = best.emplace(v, std::pair{d, i});
    if (!fresh && d < it->second.first) it->second = {d, i};
  }
  std::vector<Eigen::Index> expected;
  for (const auto& [v, e] : best) expected.push_back(e.second);
  std::sort(expected.begin(), expected.end());
  REQUIRE(expected.size() > 4000);
  CHECK(workspan::voxel_downsample(P, {.leaf = leaf}).kept == expected);
}

TEST_CASE(
    "voxel down-sampling keeps one sample per occupied voxel, nearest its centre, as "
    "PCL's UniformSampling",
    "[preprocess]") {
  // Coordinates on a 1/4096 m lattice and a power-of-two leaf: float and double agree exactly.
  std::mt19937_64 rng(4);
  Eigen::MatrixX3d P(20000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int a = 0; a < 3; ++a)
      P(i, a) = static_cast<double>(static_cast<int>(rng() % 1024) - 512) / 4096.0;
  const double leaf = 1.0 / 64.0;
  const auto fast = workspan::voxel_downsample(P, {.leaf = leaf});
  std::set<std::array<long, 3>> voxels;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    voxels.insert({static_cast<long>(std::floor(P(i, 0) / leaf)),
                   static_cast<long>(std::floor(P(i, 1) / leaf)),
                   static_cast<long>(std::floor(P(i, 2) / leaf))});
  }
  CHECK(fast.kept.size() == voxels.size());
  const auto pcl = workspan::voxel_downsample(P, {.leaf = leaf, .backend = FilterBackend::Pcl});
  REQUIRE(pcl.kept.size() == fast.kept.size());
  // Same voxels; where the chosen sample differs, PCL's is no nearer the centre, and only by
  // float rounding (PCL adds the homogeneous coordinate's 1 to both squared distances).
  const auto voxel_of = [&](Eigen::Index i) {
    return std::array<long, 3>{static_cast<long>(std::floor(P(i, 0) / leaf)),
                               static_cast<long>(std::floor(P(i, 1) / leaf)),
                               static_cast<long>(std::floor(P(i, 2) / leaf))};
  };
  const auto to_centre = [&](Eigen::Index i) {
    const auto v = voxel_of(i);
    const Eigen::RowVector3d c((v[0] + 0.5) * leaf, (v[1] + 0.5) * leaf, (v[2] + 0.5) * leaf);
    return (P.row(i) - c).squaredNorm();
  };
  std::map<std::array<long, 3>, Eigen::Index> chosen;
  for (const Eigen::Index i : fast.kept) chosen[voxel_of(i)] = i;
  std::size_t differ = 0;
  for (const Eigen::Index i : pcl.kept) {
    const auto it = chosen.find(voxel_of(i));
    REQUIRE(it != chosen.end());
    if (it->second == i) continue;
    ++differ;
    CHECK(to_centre(it->second) <= to_centre(i));
    CHECK(to_centre(i) - to_centre(it->second) <= 2.5e-7);  // 2 float ulps of 1
  }
  CHECK(differ < fast.kept.size() / 10);
}

TEST_CASE(
    "voxel guard: a cloud spanning 1 km at a 1 mm leaf is filtered in blocks, not "
    "returned unfiltered",
    "[preprocess]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> km(0.0, 1000.0);
  std::uniform_real_distribution<double> mm(0.0, 0.004);
  Eigen::MatrixX3d P(3000, 3);
  for (Eigen::Index i = 0; i < 1000; ++i) P.row(i) << km(rng), km(rng), km(rng);
  // A dense 4 mm cube of 2000 samples: at most 5^3 voxels, so most must go.
  for (Eigen::Index i = 1000; i < 3000; ++i)
    P.row(i) << 1.0 + mm(rng), 2.0 + mm(rng), 3.0 + mm(rng);
  REQUIRE(workspan::voxel_count(P, 0.001) > 2147483647.0);
  const auto fast = workspan::voxel_downsample(P, {.leaf = 0.001});
  const auto pcl = workspan::voxel_downsample(P, {.leaf = 0.001, .backend = FilterBackend::Pcl});
  CHECK(fast.kept.size() <= 1000 + 125);
  CHECK(fast.kept.size() >= 1000 + 27);
  CHECK(pcl.kept.size() == fast.kept.size());
  CHECK_THAT(pcl.report.note, Catch::Matchers::Contains("blocks"));
}

TEST_CASE("filters refuse out-of-range parameters", "[preprocess]") {
  const Eigen::MatrixX3d P = walk(100, 1, 0.0, nullptr);
  CHECK_THROWS_AS(workspan::statistical_outlier_removal(P, {.k = 0}), InputError);
  CHECK_THROWS_AS(workspan::statistical_outlier_removal(P, {.k = 100}), InputError);
  CHECK_THROWS_AS(workspan::radius_outlier_removal(P, {.radius = -0.1}), InputError);
  CHECK_THROWS_AS(workspan::radius_outlier_removal(P, {.radius = 0.01, .min_neighbours = 0}),
                  InputError);
  CHECK_THROWS_AS(workspan::voxel_downsample(P, {.leaf = 0.0}), InputError);
  CHECK_THROWS_AS(workspan::voxel_downsample(P, {.leaf = std::nan("")}), InputError);
  CHECK_THROWS_AS(workspan::parse_filter_spec("sor=0,2"), InputError);
  CHECK_THROWS_AS(workspan::parse_filter_spec("ror=-1,3"), InputError);
  CHECK_THROWS_AS(workspan::parse_filter_spec("voxel=x"), InputError);
  CHECK_THROWS_AS(workspan::parse_filter_spec("blur=3"), InputError);
  // An empty step: ';' ran no filter, 'sor;;ror' read past it.
  for (const char* spec : {"", ";", "sor;", ";ror", "sor;;ror", " ; "})
    CHECK_THROWS_WITH(workspan::parse_filter_spec(spec), Catch::Contains("hold an empty step"));
  CHECK_FALSE(workspan::parse_filter_spec("none").radius);
  // A step named twice: the last one's settings ran alone (hostile pass 11).
  for (const char* spec :
       {"sor=8,1;sor=4,3", "ror;voxel;ror=0.01,3", "voxel;voxel", "downsample=5; downsample=9"})
    CHECK_THROWS_WITH(workspan::parse_filter_spec(spec),
                      Catch::Contains("twice; each step runs once"));
}

TEST_CASE("filter_spec writes the steps that parse_filter_spec reads back to the same values",
          "[preprocess]") {
  using workspan::filter_spec;
  using workspan::parse_filter_spec;
  CHECK(filter_spec({}) == "none");
  CHECK(filter_spec(parse_filter_spec("none")) == "none");
  CHECK(filter_spec(parse_filter_spec("ror=0.005,2")) == "ror=0.005,2");
  CHECK(filter_spec(parse_filter_spec("downsample=2000")) == "downsample=2000");
  // Defaults are written out, and the steps come in the order they run.
  CHECK(filter_spec(parse_filter_spec("downsample=1000; voxel; ror; sor")) ==
        "sor=2,1;ror=0.0015,2;voxel=0.002;downsample=1000");
  for (const char* spec : {"sor=7,0.3", "ror=0.0123456789,4;voxel=1e-05", "sor;downsample=5"}) {
    CAPTURE(spec);
    const workspan::FilterPipeline a = parse_filter_spec(spec);
    const workspan::FilterPipeline b = parse_filter_spec(filter_spec(a));
    CHECK(filter_spec(b) == filter_spec(a));
    REQUIRE(bool(a.statistical) == bool(b.statistical));
    if (a.statistical) {
      CHECK(a.statistical->k == b.statistical->k);
      CHECK(a.statistical->std_ratio == b.statistical->std_ratio);
    }
    REQUIRE(bool(a.radius) == bool(b.radius));
    if (a.radius) CHECK(a.radius->radius == b.radius->radius);
    REQUIRE(bool(a.voxel) == bool(b.voxel));
    if (a.voxel) CHECK(a.voxel->leaf == b.voxel->leaf);
    CHECK(a.downsample == b.downsample);
  }
  // Typed steps are checked as the spec's are, in the spec's words.
  workspan::FilterPipeline bad;
  bad.statistical = workspan::StatisticalOptions{.k = 3, .std_ratio = INFINITY};
  CHECK_THROWS_WITH(workspan::check_filters(bad), Catch::Matchers::Contains("STD"));
  bad.statistical.reset();
  bad.downsample = 0;
  CHECK_THROWS_WITH(workspan::check_filters(bad), Catch::Matchers::Contains("M = 0"));
}

TEST_CASE("pipeline: steps run in the fixed order and the kept rows index the input",
          "[preprocess]") {
  std::vector<bool> flags;
  const Eigen::MatrixX3d P = walk(20000, 21, 0.01, &flags);
  const auto pipeline = workspan::parse_filter_spec("downsample=1000; sor; voxel=0.001");
  REQUIRE(pipeline.statistical);
  REQUIRE(pipeline.voxel);
  REQUIRE(pipeline.downsample == 1000);
  CHECK_FALSE(pipeline.radius);
  const auto result = workspan::run_filters(P, pipeline);
  REQUIRE(result.reports.size() == 3);
  CHECK(result.reports[0].step == "statistical");
  CHECK(result.reports[1].step == "voxel");
  CHECK(result.reports[2].step == "downsample");
  CHECK(result.kept.size() == 1000);
  CHECK(std::is_sorted(result.kept.begin(), result.kept.end()));
  // The statistical step alone, then the voxel step on its output, give the same rows.
  const auto sor = workspan::statistical_outlier_removal(P);
  const auto vox = workspan::voxel_downsample(rows(P, sor.kept), {.leaf = 0.001});
  CHECK(static_cast<Eigen::Index>(vox.kept.size()) == result.reports[1].kept_count);
  const auto down = workspan::temporal_downsample(static_cast<Eigen::Index>(vox.kept.size()), 1000);
  CHECK(result.kept[10] ==
        sor.kept[static_cast<std::size_t>(vox.kept[static_cast<std::size_t>(down.kept[10])])]);
}

TEST_CASE("score_outliers counts the labelled outliers removed and the other samples kept",
          "[preprocess]") {
  workspan::FilterResult r;
  r.kept = {0, 2, 3, 5};  // rows 1 and 4 removed
  const std::vector<bool> outlier{false, true, false, true, false, false};
  const workspan::OutlierScore s = workspan::score_outliers(r, outlier);
  CHECK(s.removed == 0.5);  // row 1 of the outliers 1 and 3
  CHECK(s.kept == 0.75);    // rows 0, 2, 5 of the inliers 0, 2, 4, 5
  const workspan::OutlierScore none = workspan::score_outliers(r, std::vector<bool>(6, false));
  CHECK(none.removed == 1.0);
  CHECK(none.kept == 4.0 / 6.0);
}

TEST_CASE("filters keep the same points on one thread and on all of them",
          "[preprocess][threads]") {
  // The k-d tree queries run through parallel_for_rows, which honours the thread count
  // (common/threads.h): the kept rows must not depend on it.
  const Eigen::MatrixX3d P = walk(20000, 13, 0.01, nullptr);
  workspan::set_thread_count(1);
  const auto sor1 = workspan::statistical_outlier_removal(P, {.k = 8, .std_ratio = 1.0});
  const auto ror1 = workspan::radius_outlier_removal(P, {.radius = 0.005, .min_neighbours = 5});
  workspan::set_thread_count(2);
  const auto sor2 = workspan::statistical_outlier_removal(P, {.k = 8, .std_ratio = 1.0});
  const auto ror2 = workspan::radius_outlier_removal(P, {.radius = 0.005, .min_neighbours = 5});
  workspan::set_thread_count(0);
  CHECK(sor1.kept == sor2.kept);
  CHECK(ror1.kept == ror2.kept);
  CHECK(sor1.report.note == sor2.report.note);
  CHECK(sor1.report.removed() > 0);
}

TEST_CASE(
    "statistical filter: a cloud scaled by a power of two keeps the same points, whatever "
    "its squares do",
    "[preprocess]") {
  // At 2^520 only the spikes' squared distances overflowed, and they were removed as if
  // infinitely far; from 2^527 more of them, and the cloud was judged by the rest or refused.
  // At 2^-990 every square underflowed: a mean distance of 0 and nothing removed.
  Eigen::MatrixX3d P = walk(20000, 11, 0.01, nullptr);
  P.middleRows(500, 300).rowwise() = P.row(500);  // duplicates: distance 0 at any scale
  const workspan::StatisticalOptions o{.k = 8, .std_ratio = 1.0};
  const auto metres = workspan::statistical_outlier_removal(P, o);
  REQUIRE(metres.report.removed() > 0);
  const Eigen::VectorXd d = workspan::mean_neighbour_distances(P, o.k);
  for (const int e : {520, 527, 530, 600, 1020, -960, -990}) {
    INFO("scaled by 2^" << e);
    const Eigen::MatrixX3d S = P.unaryExpr([e](double x) { return std::ldexp(x, e); });
    const Eigen::VectorXd ds = workspan::mean_neighbour_distances(S, o.k);
    CHECK((ds.array() == d.array().unaryExpr([e](double x) { return std::ldexp(x, e); })).all());
    const auto scaled = workspan::statistical_outlier_removal(S, o);
    CHECK(scaled.kept == metres.kept);
  }
}

TEST_CASE("statistical filter: duplicates in a cloud whose squares underflow are no neighbours",
          "[preprocess]") {
  // Where every square underflows, the k-d tree may put another point first at "distance 0";
  // only the entries after the first were checked, so a point whose later entries were its own
  // duplicates kept a mean distance of 0 (a hostile sweep: 3,125 of 3,200 kept at 2^-664 against
  // 3,123 in metres).
  Eigen::MatrixX3d P(3200, 3);
  P.topRows(3000) = walk(3000, 5, 0.0, nullptr);
  P.bottomRows(200) = P.topRows(200);  // a duplicate of each of the first 200 points
  const workspan::StatisticalOptions o{.k = 2, .std_ratio = 1.0};
  const auto metres = workspan::statistical_outlier_removal(P, o);
  const Eigen::VectorXd d = workspan::mean_neighbour_distances(P, o.k);
  for (const int e : {-600, -664, -700}) {
    INFO("scaled by 2^" << e);
    const Eigen::MatrixX3d S = P.unaryExpr([e](double x) { return std::ldexp(x, e); });
    const Eigen::VectorXd ds = workspan::mean_neighbour_distances(S, o.k);
    CHECK((ds.array() == d.array().unaryExpr([e](double x) { return std::ldexp(x, e); })).all());
    CHECK(workspan::statistical_outlier_removal(S, o).kept == metres.kept);
  }
}

TEST_CASE("statistical filter: a spike is judged alike whether its squares overflow or not",
          "[preprocess]") {
  // A spike at 1e200 had an infinite distance and the others were judged among themselves
  // (about 15 % of them removed); at 1e100 it stays in the statistics and only it goes.
  Eigen::MatrixX3d P = walk(5000, 3, 0.0, nullptr);
  std::vector<Eigen::Index> all_but_spike;
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    if (i != 2500) all_but_spike.push_back(i);
  for (const double far : {1e100, 1e200, 1e300}) {
    INFO("spike at " << far);
    P.row(2500) << far, 0.05, 0.05;
    CHECK(workspan::statistical_outlier_removal(P, {.k = 5, .std_ratio = 1.0}).kept ==
          all_but_spike);
  }
}
