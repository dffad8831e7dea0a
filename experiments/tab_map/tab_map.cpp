// SPDX-License-Identifier: GPL-3.0-or-later
// tab_map: the whole pipeline (`workspan map`, pipeline/pipeline.h) with its two presets, every
// mapping model and ray origin, single changes to the recommended preset, the recommended
// preset onto the object's true boundary (`map --slave-boundary`), and two baselines a
// teleoperation researcher compares with (uniform scaling, per-axis scaling of the bounding
// boxes), on the paper's three scenarios (section IV), the C-shaped hypertonic arm and
// demonstrations with 1 % spikes.
//
// Every row is scored by the pipeline's own check (measure_map, pipeline/quality.h): folds on
// the samples and on a grid, det and anisotropy percentiles, the landmark residual, where the
// mapped samples and g(master boundary) land against the slave boundary, reach, smoothness and
// evaluation time. The baselines are affine maps built as a ThinPlateSpline without kernel
// centres and measured with the same call against the recommended run's boundaries. Each
// scenario has a ground truth (demo::scenario_truth), so the boundaries (volume IoU) and the
// mapped samples (inside the object) are scored against it too.
//
// The paper's thin plate spline folds (det dg/dx <= 0), and build_map refuses a folding map
// unless allow_folds is set: every variant here sets it, so that the folds are measured rather
// than refused, and the note column says which rows `workspan map` would refuse.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "boundary/iou.h"
#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"
#include "experiments/table.h"
#include "mesh/exact/measures.h"
#include "pipeline/pipeline.h"
#include "pipeline/quality.h"

namespace workspan::experiments {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr std::uint64_t kMasterSeed = 1;
constexpr std::uint64_t kSlaveSeed = 2;
// The note column keeps an error's first words.
constexpr int kNoteWords = 24;

struct Scenario {
  std::string label;
  std::string master;
  std::string slave;
  double outliers = 0.0;  ///< fraction of spikes in both demonstrations
};

enum class Kind {
  Pipeline,  ///< build_map on the two demonstrations
  Truth,     ///< build_map onto the slave truth (`map --slave-boundary`)
  Uniform,   ///< baseline: g(x) = o_s + k (x - o_m), k = cbrt(vol slave / vol master)
  Box,       ///< baseline: g(x) = c_s + (x - c_m) .* ext_s ./ ext_m, bounding boxes
};

struct Variant {
  std::string label;
  Kind kind = Kind::Pipeline;
  MapOptions options;
  bool spikes_only = false;  ///< only where the demonstrations have outliers (filter rows)
};

/// One row of the table: what was measured, or the note saying why nothing was.
struct Row {
  std::string scenario, variant, model, centre, note;
  bool ran = false;
  Eigen::Index master_kept = 0, slave_kept = 0, pairs = 0;
  int flow_steps = 0;
  double condition = kNaN, bending_energy = kNaN;
  double fit_seconds = kNaN, total_seconds = kNaN;
  double master_iou = kNaN, slave_iou = kNaN, in_object = kNaN;
  /// Targets rows: the radial rounding's factor (MapReport::rounding_factor), and the
  /// smoothness p99.9 along another recording of the same arm, one the map was not made from.
  double rounding_factor = kNaN, held_out_smoothness = kNaN;
  MapQuality q;
};

Eigen::MatrixX3d demonstration(const std::string& scenario, std::uint64_t seed, double outliers) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.outliers = outliers;
  return demo::simulate(o).positions;
}

MapOptions with_folds_allowed(MapOptions o) {
  // The paper's spline folds, and its folds are what is measured: keep every map (the note
  // says which ones `workspan map` refuses).
  o.allow_folds = true;
  return o;
}

std::vector<Variant> variants() {
  std::vector<Variant> v;
  const auto pipeline = [](MapPreset p, const std::string& label, auto&& set) {
    MapOverrides o;
    set(o);
    return Variant{label, Kind::Pipeline, with_folds_allowed(map_options(p, o))};
  };
  const auto none = [](MapOverrides&) {};
  v.push_back(pipeline(MapPreset::Paper, "paper (tps, median)", none));
  v.push_back(pipeline(MapPreset::Paper, "paper, downsample=10000", [](MapOverrides& o) {
    FilterPipeline f;
    f.downsample = 10000;
    o.filter = f;
  }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended (radial, deepest)", none));
  {
    // The radial hull map before the shell profile (mapping files of version 2): the stretch
    // in full from a small core outward, one sharpness for both hulls.
    Variant core = pipeline(MapPreset::Recommended, "recommended, core profile (version 2)", none);
    core.options.radial_profile = RadialProfile::Core;
    v.push_back(core);
  }
  // The shell profile with end slope 1 (mapping files of version 3): dR/dr = R / r on the
  // rounded master boundary, so the master hull's rounding reaches the image in full.
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --end-slope 1 (version 3)",
                       [](MapOverrides& o) { o.end_slope = 1.0; }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --model flow",
                       [](MapOverrides& o) { o.model = MapModel::Flow; }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --model tps",
                       [](MapOverrides& o) { o.model = MapModel::Tps; }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --centre median",
                       [](MapOverrides& o) { o.centre = CentreMethod::Median; }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --model tps --centre median",
                       [](MapOverrides& o) {
                         o.model = MapModel::Tps;
                         o.centre = CentreMethod::Median;
                       }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --model tps --kernel paper",
                       [](MapOverrides& o) {
                         o.model = MapModel::Tps;
                         o.kernel = Kernel::Paper;
                       }));
  // The radial model refuses the slices and alpha-wrap boundaries where they are not
  // star-shaped from their origins (the alpha-wrap row shows the refusal); the flow maps both.
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --boundary slices --model flow",
                       [](MapOverrides& o) {
                         o.boundary = BoundaryMethod::Slices;
                         o.model = MapModel::Flow;
                       }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --boundary alpha-wrap",
                       [](MapOverrides& o) { o.boundary = BoundaryMethod::AlphaWrap; }));
  v.push_back(pipeline(MapPreset::Recommended, "recommended, --boundary alpha-wrap --model flow",
                       [](MapOverrides& o) {
                         o.boundary = BoundaryMethod::AlphaWrap;
                         o.model = MapModel::Flow;
                       }));
  {
    Variant f = pipeline(MapPreset::Recommended, "recommended, --filter none",
                         [](MapOverrides& o) { o.filter = FilterPipeline{}; });
    f.spikes_only = true;  // on a clean recording the filter removes nothing: the same row
    v.push_back(f);
  }
  {
    Variant t =
        pipeline(MapPreset::Recommended, "recommended, --slave-boundary (the object)", none);
    t.kind = Kind::Truth;
    v.push_back(t);
  }
  const MapOptions recommended = with_folds_allowed(map_options(MapPreset::Recommended));
  v.push_back({"baseline: uniform scaling about the origins", Kind::Uniform, recommended});
  v.push_back({"baseline: per-axis scaling of the boxes", Kind::Box, recommended});
  return v;
}

/// The first kNoteWords words of an error message, for the note column.
std::string first_words(const std::string& message) {
  std::istringstream in(message);
  std::string word, out;
  int n = 0;
  while (in >> word) {
    if (n == kNoteWords) return out + " ...";
    out += (n++ ? " " : "") + word;
  }
  return out;
}

/// An affine map g(x) = b + A x as a thin plate spline without kernel centres (SplineParts:
/// centre 0 and scale 1, so affine row 0 is b and rows 1..3 are A^T), carrying the landmark
/// pairs so that its residual at them is measured like a fitted model's.
Mapping affine_mapping(const Eigen::Matrix3d& A, const Eigen::Vector3d& b,
                       const LandmarkPairs& pairs) {
  SplineParts p;
  p.kernel = Kernel::Biharmonic;
  p.centre = Eigen::Vector3d::Zero();
  p.scale = 1.0;
  p.affine.row(0) = b.transpose();
  p.affine.bottomRows<3>() = A.transpose();
  p.source = pairs.master;
  p.target = pairs.slave;
  p.bending_energy = 0.0;
  return Mapping(ThinPlateSpline(std::move(p)));
}

/// Volume IoU of a boundary with a truth, once per distinct boundary (model changes keep the
/// boundaries, and the exact IoU costs a corefinement).
class IouCache {
 public:
  explicit IouCache(const TriangleMesh& truth) : truth_(truth) {}
  double operator()(const TriangleMesh& mesh) {
    for (const auto& [m, iou] : seen_)
      if (m.V.rows() == mesh.V.rows() && m.F.rows() == mesh.F.rows() && m.V == mesh.V &&
          m.F == mesh.F)
        return iou;
    const double iou = volume_iou(mesh, truth_);
    seen_.emplace_back(mesh, iou);
    return iou;
  }

 private:
  const TriangleMesh& truth_;
  std::vector<std::pair<TriangleMesh, double>> seen_;
};

void fill_from_result(Row& row, const MapResult& m, const TriangleMesh& truth_s) {
  const MapReport& r = m.report;
  row.ran = true;
  row.master_kept = r.master.kept;
  row.slave_kept = r.slave.kept;
  row.pairs = r.pairs;
  row.flow_steps = r.flow_steps;
  row.condition = r.condition;
  row.bending_energy = r.bending_energy;
  row.fit_seconds = r.fit_seconds;
  row.total_seconds = r.total_seconds;
  row.q = r.quality;
  row.in_object = fraction_inside(truth_s, m.mapping.evaluate(m.master_samples));
}

/// The held-out recording of a targets row: the same arm, seed + kHeldOutSeed, no spikes.
constexpr std::uint64_t kHeldOutSeed = 100;

void held_out(Row& row, const MapResult& m, const std::string& master, std::uint64_t seed) {
  row.rounding_factor = m.report.rounding_factor;
  row.held_out_smoothness = trajectory_smoothness(
      m.mapping, demonstration(master, seed + kHeldOutSeed, 0.0), m.options.quality);
}

/// The note of a row that ran: what `workspan map` would do with this map.
std::string fold_note(const Row& row) {
  if (!folds(row.q)) return "";
  return "folds: `map` refuses it without --allow-folds";
}

// ---- cells ----

/// Three significant digits ("inf", "-inf" for an infinity).
std::string sig(double v) {
  return std::isnan(v) ? dash() : format_g(v, 3);
}

std::string fixed_or_dash(double v, int digits) {
  return std::isfinite(v) ? format_fixed(v, digits) : (std::isinf(v) ? "inf" : dash());
}

std::string csv_number(double v) {
  return std::isnan(v) ? "" : format_double(v);
}

/// The table of the runs: a row per scenario and variant, one CSV over every scenario and a
/// Markdown table per scenario.
Table map_table() {
  return {{{"scenario", "", false, true},
           {"variant", "variant", false, true},
           {"model", ""},
           {"centre", ""},
           {"note", "", false, true},
           {"master_kept", ""},
           {"slave_kept", ""},
           {"pairs", ""},
           {"flow_steps", ""},
           {"condition", ""},
           {"bending_energy", ""},
           {"folded_samples", ""},
           {"folded_grid", ""},
           {"", "folds samples / grid"},
           {"grid_points", ""},
           {"min_det_rel_samples", ""},
           {"min_det_rel_grid", ""},
           {"", "min det_rel samples / grid"},
           {"p1_det_rel_samples", ""},
           {"p1_det_rel_grid", ""},
           {"", "p1 det_rel samples / grid"},
           {"anisotropy_p99_samples", ""},
           {"anisotropy_p99_grid", ""},
           {"", "anisotropy p99 samples / grid"},
           {"max_residual_m", "residual (m)", true},
           {"samples_inside", "inside", true},
           {"max_outside_m", "outside (mm)", true},
           {"boundary_inside", ""},
           {"volume_ratio", "volume", true},
           {"hausdorff_m", "Hausdorff (mm)", true},
           {"mean_distance_m", ""},
           {"reach", "reach", true},
           {"smoothness_p999", "smoothness p99.9", true},
           {"smoothness_skipped_steps", ""},
           {"eval_p99_us", ""},
           {"eval_p99_in_order_us", ""},
           {"", "eval p99 spread / in order (us)", true},
           {"fit_seconds", "fit (ms)", true},
           {"total_seconds", ""},
           {"master_iou", ""},
           {"slave_iou", ""},
           {"", "IoU master / slave"},
           {"samples_in_object", "in object", true},
           {"", "note"}}};
}

/// The cells of one row of map_table. A row that did not run has its measured fields empty
/// and its measured cells a dash.
std::vector<Cell> map_cells(const Row& r) {
  const MapQuality& q = r.q;
  const auto measured = [&](const std::string& csv, const std::string& md) {
    return r.ran ? Cell(csv, md) : Cell("", dash());
  };
  const auto number = [&](double v) { return measured(csv_number(v), ""); };
  const auto count = [&](auto n) { return measured(std::to_string(n), ""); };
  const auto pair = [&](const std::string& a, const std::string& b) {
    return measured("", a + " / " + b);
  };
  std::vector<Cell> cells = {
      r.scenario,
      r.variant,
      r.model,
      r.centre,
      r.note,
      count(r.master_kept),
      count(r.slave_kept),
      count(r.pairs),
      count(r.flow_steps),
      number(r.condition),
      number(r.bending_energy),
      number(q.samples.fraction),
      number(q.grid.fraction),
      pair(percent(q.samples.fraction), percent(q.grid.fraction)),
      count(q.grid.points),
      number(q.samples.min_det_rel),
      number(q.grid.min_det_rel),
      pair(sig(q.samples.min_det_rel), sig(q.grid.min_det_rel)),
      number(q.samples.p1_det_rel),
      number(q.grid.p1_det_rel),
      pair(sig(q.samples.p1_det_rel), sig(q.grid.p1_det_rel)),
      number(q.samples.anisotropy_p99),
      number(q.grid.anisotropy_p99),
      pair(sig(q.samples.anisotropy_p99), sig(q.grid.anisotropy_p99)),
      measured(csv_number(q.max_residual),
               std::isfinite(q.max_residual) ? format_sci(q.max_residual, 1) : dash()),
      measured(csv_number(q.samples_inside), percent(q.samples_inside)),
      measured(csv_number(q.max_outside), fixed_or_dash(1000 * q.max_outside, 1)),
      number(q.boundary_inside),
      measured(csv_number(q.volume_ratio), fixed_or_dash(q.volume_ratio, 3)),
      measured(csv_number(q.hausdorff), fixed_or_dash(1000 * q.hausdorff, 1)),
      number(q.mean_distance),
      measured(csv_number(q.reach), percent(q.reach)),
      measured(csv_number(q.smoothness_p999), sig(q.smoothness_p999)),
      count(q.smoothness_skipped),
      number(q.eval_p99_us),
      number(q.eval_p99_in_order_us),
      pair(fixed_or_dash(q.eval_p99_us, 2), fixed_or_dash(q.eval_p99_in_order_us, 2)),
      measured(csv_number(r.fit_seconds), fixed_or_dash(1000 * r.fit_seconds, 2)),
      number(r.total_seconds),
      number(r.master_iou),
      number(r.slave_iou),
      pair(fixed_or_dash(r.master_iou, 3), fixed_or_dash(r.slave_iou, 3)),
      measured(csv_number(r.in_object), percent(r.in_object)),
      markdown_escape(r.note)};
  return cells;
}

/// "a-b" (or "a" when both are the same) of already formatted bounds.
std::string range(const std::string& lo, const std::string& hi) {
  return lo == hi ? lo : lo + " to " + hi;
}

/// What the rows of one variant say about folds, over the scenarios where it ran.
std::string fold_summary(const std::string& variant, const std::vector<Row>& rows) {
  double lo_s = 1.0, hi_s = 0.0, lo_g = 1.0, hi_g = 0.0;
  int ran = 0, folding = 0, failed = 0;
  for (const Row& r : rows) {
    if (r.variant != variant) continue;
    if (!r.ran) {
      ++failed;
      continue;
    }
    ++ran;
    folding += folds(r.q);
    lo_s = std::min(lo_s, r.q.samples.fraction);
    hi_s = std::max(hi_s, r.q.samples.fraction);
    lo_g = std::min(lo_g, r.q.grid.fraction);
    hi_g = std::max(hi_g, r.q.grid.fraction);
  }
  std::string s = "- *" + variant + "*: ";
  if (ran == 0) return s + "did not run on any scenario (see its notes)";
  if (folding == 0) {
    s += ran == 1 ? "folds at no sample and no grid point"
                  : "folds at no sample and no grid point in any of its " + std::to_string(ran) +
                        " rows";
  } else {
    s += "folds in " + std::to_string(folding) + " of its " + std::to_string(ran) +
         (ran == 1 ? " row" : " rows") + ", on " + range(percent(lo_s), percent(hi_s)) +
         " of the samples and " + range(percent(lo_g), percent(hi_g)) + " of the grid";
  }
  if (failed) s += " (" + std::to_string(failed) + " more failed, see the notes)";
  return s;
}

/// How many of the rows of each model fold, over every scenario and variant.
std::string model_summary(const std::vector<Row>& rows) {
  std::string s;
  for (const char* model : {"tps", "radial", "flow", "affine"}) {
    int ran = 0, folding = 0;
    for (const Row& r : rows) {
      if (r.model != model || !r.ran) continue;
      ++ran;
      folding += folds(r.q);
    }
    if (ran == 0) continue;
    s += (s.empty() ? "" : "; ") + std::string(model) + ": " + std::to_string(folding) + " of " +
         std::to_string(ran) + " rows fold";
  }
  return s;
}

// ---- the fold-free issue's targets, on the scenarios above and on new seeds and shapes ----

/// The targets a recommended map is held to (docs/mapping.md, "Measured: the tab_map table").
struct Targets {
  double residual = 1e-9;    // m
  double inside = 0.97;      // fraction of mapped samples inside the slave boundary
  double outside = 0.005;    // m
  double volume = 0.97;      // vol(g(master boundary)) / vol(slave boundary)
  double hausdorff = 0.005;  // m
  double smoothness = 0.1;   // p99.9
  double eval_us = 1.0;      // p99, one point
  double fit_seconds = 0.010;
};

/// The targets a row misses, by name ("" when it meets them all).
std::string missed_targets(const Row& r) {
  const Targets t;
  const MapQuality& q = r.q;
  std::string out;
  const auto miss = [&](bool bad, const char* name) {
    if (bad) out += (out.empty() ? "" : ", ") + std::string(name);
  };
  miss(folds(q), "folds");
  miss(!(q.max_residual <= t.residual), "residual");
  miss(!(q.samples_inside >= t.inside), "inside");
  miss(!(q.max_outside <= t.outside), "outside");
  miss(!(q.volume_ratio >= t.volume), "volume");
  miss(!(q.hausdorff <= t.hausdorff), "Hausdorff");
  miss(!(q.smoothness_p999 <= t.smoothness), "smoothness");
  miss(!(q.eval_p99_us <= t.eval_us), "eval");
  miss(!(r.fit_seconds <= t.fit_seconds), "fit");
  return out;
}

/// More recordings for the recommended preset: other seeds of the paper's pairs, and shapes
/// tab_map's scenarios do not have (the healthy arm's large, fast workspace; a sphere of
/// radius 1 m as the object; the wrist onto the mug).
struct Recording {
  std::string master, slave;
  std::uint64_t master_seed, slave_seed;
};

std::vector<Recording> more_recordings() {
  std::vector<Recording> out;
  for (const auto& [m, s] :
       std::vector<std::pair<std::string, std::string>>{{"container", "mug"},
                                                        {"wrist", "pot"},
                                                        {"shoulder", "pot"},
                                                        {"hypertonic", "pot"},
                                                        {"wrist", "mug"},
                                                        {"healthy", "container"},
                                                        {"healthy", "pot"},
                                                        {"shoulder", "sphere"}}) {
    for (std::uint64_t seed : std::initializer_list<std::uint64_t>{3, 5, 7, 9})
      out.push_back({m, s, seed, seed + 1});
  }
  return out;
}

/// The table of the recommended preset against the targets: a row per recording.
Table targets_table() {
  return {{{"recording", "recording", false, true},
           {"master_seed", ""},
           {"slave_seed", ""},
           {"", "seeds"},
           {"folded_samples", ""},
           {"folded_grid", ""},
           {"", "folds samples / grid"},
           {"max_residual_m", "residual (m)", true},
           {"samples_inside", "inside", true},
           {"max_outside_m", "outside (mm)", true},
           {"volume_ratio", "volume", true},
           {"hausdorff_m", "Hausdorff (mm)", true},
           {"smoothness_p999", "smoothness p99.9", true},
           {"smoothness_skipped_steps", ""},
           {"rounding_factor", "rounding", true},
           {"held_out_smoothness", "held-out smoothness", true},
           {"eval_p99_us", ""},
           {"eval_p99_in_order_us", ""},
           {"", "eval p99 spread / in order (us)", true},
           {"fit_seconds", "fit (ms)", true},
           {"missed", "", false, true},
           {"", "missed"}}};
}

/// The cells of one row of targets_table. A recording that did not run has the numbers of an
/// empty MapQuality in the CSV and a dash in each measured Markdown cell.
std::vector<Cell> targets_cells(const std::string& label, std::uint64_t ms, std::uint64_t ss,
                                const Row& r) {
  const MapQuality& q = r.q;
  const std::string missed = r.ran ? missed_targets(r) : "did not run: " + r.note;
  const auto measured = [&](const std::string& csv, const std::string& md) {
    return Cell(csv, r.ran ? md : dash());
  };
  return {Cell(label, markdown_escape(label)),
          ms,
          ss,
          std::to_string(ms) + " / " + std::to_string(ss),
          csv_number(q.samples.fraction),
          csv_number(q.grid.fraction),
          measured("", percent(q.samples.fraction) + " / " + percent(q.grid.fraction)),
          measured(csv_number(q.max_residual), format_sci(q.max_residual, 1)),
          measured(csv_number(q.samples_inside), percent(q.samples_inside)),
          measured(csv_number(q.max_outside), fixed_or_dash(1000 * q.max_outside, 2)),
          measured(csv_number(q.volume_ratio), fixed_or_dash(q.volume_ratio, 3)),
          measured(csv_number(q.hausdorff), fixed_or_dash(1000 * q.hausdorff, 1)),
          measured(csv_number(q.smoothness_p999), sig(q.smoothness_p999)),
          q.smoothness_skipped,
          measured(csv_number(r.rounding_factor),
                   std::isfinite(r.rounding_factor) ? "x " + format_g(r.rounding_factor) : dash()),
          measured(csv_number(r.held_out_smoothness), sig(r.held_out_smoothness)),
          csv_number(q.eval_p99_us),
          csv_number(q.eval_p99_in_order_us),
          measured("", fixed_or_dash(q.eval_p99_us, 2) + " / " +
                           fixed_or_dash(q.eval_p99_in_order_us, 2)),
          measured(csv_number(r.fit_seconds), fixed_or_dash(1000 * r.fit_seconds, 1)),
          missed,
          missed.empty() ? "none" : markdown_escape(missed)};
}

/// The radial model's roundings (map --master-sharpness, --slave-sharpness, --margin,
/// --end-slope): the preset's, softer ones, then sharper ones, and the preset's with the shell's
/// end slope 1 (the profile of mapping files of version 3) and 0.25, on the recordings whose
/// targets were hardest and on scenario 2. What a sharper rounding buys in boundary match it
/// costs in smoothness.
struct Rounding {
  double master, slave, margin, end_slope;
};

std::vector<Rounding> roundings() {
  const MapOptions preset = map_options(MapPreset::Recommended);
  const double ms = preset.radial_master_sharpness, ss = preset.radial_sharpness,
               margin = preset.radial_margin, slope = preset.radial_shell_end_slope;
  const auto scaled = [&](double f) -> Rounding { return {f * ms, f * ss, margin, slope}; };
  return {scaled(1.0),
          scaled(0.8),
          scaled(0.65),
          {ms, ss, 0.0, slope},
          {120.0, 400.0, 0.0, slope},
          {200.0, 600.0, 0.0, slope},
          {300.0, 800.0, 0.0, slope},
          {ms, ss, margin, 1.0},
          {ms, ss, margin, 0.25}};
}

/// targets_table with the roundings after the seeds.
Table rounding_table() {
  Table t = targets_table();
  const std::vector<Column> more = {{"master_sharpness", ""},
                                    {"slave_sharpness", ""},
                                    {"margin", ""},
                                    {"end_slope", ""},
                                    {"", "sharpness master / slave, margin, end slope"}};
  t.columns.insert(t.columns.begin() + 4, more.begin(), more.end());
  return t;
}

std::vector<Cell> rounding_cells(const std::string& label, std::uint64_t ms, std::uint64_t ss,
                                 const Rounding& k, const Row& r) {
  std::vector<Cell> cells = targets_cells(label, ms, ss, r);
  const std::vector<Cell> more = {k.master, k.slave, k.margin, k.end_slope,
                                  format_g(k.master) + " / " + format_g(k.slave) + ", " +
                                      format_g(k.margin) + ", " + format_g(k.end_slope)};
  cells.insert(cells.begin() + 4, more.begin(), more.end());
  return cells;
}

void run_tab_map(const std::filesystem::path& out_dir) {
  const std::vector<Scenario> scenarios = {{"1: container -> mug", "container", "mug"},
                                           {"2: wrist -> pot", "wrist", "pot"},
                                           {"3: shoulder -> pot", "shoulder", "pot"},
                                           {"C: hypertonic -> pot", "hypertonic", "pot"},
                                           {"1 + 1 % spikes", "container", "mug", 0.01}};
  const std::vector<Variant> variant_list = variants();
  const QualityOptions quality = variant_list.front().options.quality;
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "tab_map.csv");
  const auto md_path = tx.stage(out_dir / "tab_map.md");
  const auto targets_csv_path = tx.stage(out_dir / "tab_map_targets.csv");
  const auto rounding_csv_path = tx.stage(out_dir / "tab_map_rounding.csv");
  Table runs = map_table(), targets = targets_table(), rounding = rounding_table();
  std::ostringstream tables;  // the Markdown tables of runs, one per scenario
  std::vector<Row> all_rows;

  for (const Scenario& sc : scenarios) {
    std::fprintf(stderr, "tab_map: %s\n", sc.label.c_str());
    const Eigen::MatrixX3d demo_m = demonstration(sc.master, kMasterSeed, sc.outliers);
    const Eigen::MatrixX3d demo_s = demonstration(sc.slave, kSlaveSeed, sc.outliers);
    const TriangleMesh truth_m = demo::scenario_truth(sc.master);
    const TriangleMesh truth_s = demo::scenario_truth(sc.slave);
    IouCache iou_m(truth_m), iou_s(truth_s);
    std::optional<MapResult> recommended;  // its boundaries and origins serve the baselines

    Table scenario_runs = map_table();
    for (const Variant& v : variant_list) {
      if (v.spikes_only && sc.outliers == 0.0) continue;
      Row row;
      row.scenario = sc.label;
      row.variant = v.label;
      row.model = v.kind == Kind::Uniform || v.kind == Kind::Box ? "affine"
                                                                 : map_model_name(v.options.model);
      row.centre = centre_method_name(v.options.landmarks.centre);
      try {
        if (v.kind == Kind::Pipeline || v.kind == Kind::Truth) {
          const MapResult m = v.kind == Kind::Pipeline
                                  ? build_map(demo_m, demo_s, v.options)
                                  : build_map(demo_m, truth_s, v.options,
                                              {"the master demonstration", "the object"});
          fill_from_result(row, m, truth_s);
          row.master_iou = iou_m(m.master_boundary.mesh);
          // onto the truth itself the slave boundary is the truth
          row.slave_iou = v.kind == Kind::Truth ? 1.0 : iou_s(m.slave_boundary.mesh);
          if (v.kind == Kind::Pipeline && v.label.starts_with("recommended (")) {
            recommended = m;
            held_out(row, m, sc.master, kMasterSeed);
          }
        } else {
          if (!recommended) throw ComputeError("the recommended row did not run");
          const MapResult& m = *recommended;
          const auto start = Clock::now();
          const TriangleMesh& MB = m.master_boundary.mesh;
          const TriangleMesh& SB = m.slave_boundary.mesh;
          Eigen::Matrix3d A;
          Eigen::Vector3d b;
          if (v.kind == Kind::Uniform) {
            const double k = std::cbrt(volume(SB) / volume(MB));
            const Eigen::Vector3d om = m.landmarks.report.master.origin;
            const Eigen::Vector3d os = m.landmarks.report.slave.origin;
            A = k * Eigen::Matrix3d::Identity();
            b = os - k * om;
          } else {
            const Eigen::Vector3d lo_m = MB.V.colwise().minCoeff(),
                                  hi_m = MB.V.colwise().maxCoeff();
            const Eigen::Vector3d lo_s = SB.V.colwise().minCoeff(),
                                  hi_s = SB.V.colwise().maxCoeff();
            const Eigen::Vector3d ratio = (hi_s - lo_s).cwiseQuotient(hi_m - lo_m);
            A = ratio.asDiagonal();
            b = 0.5 * (lo_s + hi_s) - A * (0.5 * (lo_m + hi_m));
          }
          const Mapping g = affine_mapping(A, b, m.landmarks);
          row.fit_seconds = std::chrono::duration<double>(Clock::now() - start).count();
          // Measured on the same refinement of the master boundary as a pipeline row.
          TriangleMesh refined;
          const TriangleMesh image = map_master_boundary(g, MB, SB, refined);
          row.q = measure_map(g, refined, SB, m.master_samples, m.options.quality, &image.V);
          row.ran = true;
          row.master_kept = m.report.master.kept;
          row.slave_kept = m.report.slave.kept;
          row.pairs = m.report.pairs;
          row.condition = kNaN;
          row.bending_energy = 0.0;
          row.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
          row.master_iou = iou_m(MB);
          row.slave_iou = iou_s(SB);
          row.in_object = fraction_inside(truth_s, g.evaluate(m.master_samples));
        }
        row.note = fold_note(row);
      } catch (const std::exception& e) {
        Row failed;
        failed.scenario = row.scenario;
        failed.variant = row.variant;
        failed.model = row.model;
        failed.centre = row.centre;
        failed.note = first_words(e.what());
        row = failed;
      }
      std::fprintf(stderr, "tab_map:   %s%s\n", v.label.c_str(), row.ran ? "" : " (failed)");
      add_row(scenario_runs, map_cells(row));
      if (v.kind == Kind::Pipeline && v.label.starts_with("recommended ("))
        add_row(targets, targets_cells(sc.label, kMasterSeed, kSlaveSeed, row));
      all_rows.push_back(row);
    }
    tables << "\n**" << sc.label << "**\n\n" << markdown_text(scenario_runs);
    runs.rows.insert(runs.rows.end(), scenario_runs.rows.begin(), scenario_runs.rows.end());
  }

  // The recommended preset alone on more recordings, against the targets.
  const MapOptions recommended_options = with_folds_allowed(map_options(MapPreset::Recommended));
  for (const Recording& rec : more_recordings()) {
    const std::string label = rec.master + " -> " + rec.slave;
    std::fprintf(stderr, "tab_map: %s, seeds %llu / %llu\n", label.c_str(),
                 static_cast<unsigned long long>(rec.master_seed),
                 static_cast<unsigned long long>(rec.slave_seed));
    Row row;
    try {
      const MapResult m =
          build_map(demonstration(rec.master, rec.master_seed, 0.0),
                    demonstration(rec.slave, rec.slave_seed, 0.0), recommended_options);
      row.ran = true;
      row.q = m.report.quality;
      row.fit_seconds = m.report.fit_seconds;
      held_out(row, m, rec.master, rec.master_seed);
    } catch (const std::exception& e) {
      row.note = first_words(e.what());
    }
    add_row(targets, targets_cells(label, rec.master_seed, rec.slave_seed, row));
  }

  // The roundings, on four recordings.
  for (const Recording& rec : std::vector<Recording>{{"shoulder", "sphere", 3, 4},
                                                     {"healthy", "container", 3, 4},
                                                     {"healthy", "container", 7, 8},
                                                     {"wrist", "pot", kMasterSeed, kSlaveSeed}}) {
    const std::string label = rec.master + " -> " + rec.slave;
    const Eigen::MatrixX3d master = demonstration(rec.master, rec.master_seed, 0.0);
    const Eigen::MatrixX3d slave = demonstration(rec.slave, rec.slave_seed, 0.0);
    for (const Rounding& k : roundings()) {
      std::fprintf(stderr, "tab_map: %s, sharpness %g / %g, margin %g, end slope %g\n",
                   label.c_str(), k.master, k.slave, k.margin, k.end_slope);
      MapOverrides o;
      o.master_sharpness = k.master;
      o.slave_sharpness = k.slave;
      o.margin = k.margin;
      o.end_slope = k.end_slope;
      Row row;
      try {
        const MapResult m =
            build_map(master, slave, with_folds_allowed(map_options(MapPreset::Recommended, o)));
        row.ran = true;
        row.q = m.report.quality;
        row.fit_seconds = m.report.fit_seconds;
        held_out(row, m, rec.master, rec.master_seed);
        row.rounding_factor = kNaN;  // the sharpness column says it: no softening applies
      } catch (const std::exception& e) {
        row.note = first_words(e.what());
      }
      add_row(rounding, rounding_cells(label, rec.master_seed, rec.slave_seed, k, row));
    }
  }

  std::ostringstream md;
  md << "`workspan map` (pipeline/pipeline.h) on the paper's three scenarios, the C-shaped "
        "workspace of Figure 1 (hypertonic arm) and scenario 1 with "
     << format_fixed(100 * scenarios.back().outliers, 0)
     << " % spikes in both demonstrations, one table per scenario. Demonstrations simulated "
        "with `demo::simulate` (master seed "
     << kMasterSeed << ", slave seed " << kSlaveSeed
     << "); truths from `demo::scenario_truth`. Rows: the two presets (*paper*: slices, paper "
        "rays from the boundaries' vertex medians, the paper's thin plate spline; "
        "*recommended*: convex hull, Fibonacci rays from each boundary's deepest point, the "
        "radial model), the radial model's two earlier profiles (the core profile of mapping "
        "files of version 2, and the shell profile with end slope 1 of version 3), the "
        "recommended preset with one or two flags changed (the mapping "
        "model, the ray origin, the kernel, the boundary, and on the spiky "
        "recording the filter), the recommended preset onto the object's true boundary instead "
        "of the slave demonstration's (`map --slave-boundary`), and two affine baselines scored "
        "against the recommended row's boundaries: uniform scaling about the two ray origins by "
        "the cube root of the boundaries' volume ratio, and per-axis scaling of the master "
        "boundary's bounding box onto the slave boundary's. Every row is measured by "
        "`measure_map` (pipeline/quality.h), the check `workspan map` runs; every map is kept "
        "(`allow_folds`), and the note says which ones `map` refuses.\n\n"
     << "Columns. *folds*: fraction of the kept master samples, and of the centres of the "
     << quality.grid
     << "^3 grid cells over the master boundary's box that lie inside it, where "
        "det(dg/dx) <= 0: there g is not locally invertible and a hand moving forward can drive "
        "the robot backward. *det_rel*: det(dg/dx) over the volume change vol(slave boundary) / "
        "vol(master boundary), so 1 is the average squeeze of the one workspace onto the "
        "other; *min* is the worst point, *p1* the 1st percentile (negative where it folds). "
        "*anisotropy p99*: 99th percentile of the ratio of the largest to the smallest singular "
        "value of dg/dx (1: locally a rotation and a uniform scaling; large: a hand movement "
        "in one direction is amplified far more than in another). *residual*: largest "
        "|g(r_i) - t_i| over the landmark pairs. *inside*: mapped master samples inside the "
        "slave boundary before clamping; *outside*: the farthest a mapped sample lies outside "
        "it (what `apply --clamp` moves it by). *volume*: vol(g(master boundary)) / vol(slave "
        "boundary) (1: the image fills the slave workspace; negative: turned inside out). "
        "*Hausdorff*: symmetric surface distance between g(master boundary) and the slave "
        "boundary. *reach*: fraction of the slave boundary's interior (grid cells) that "
        "g(master boundary) encloses: how much of the object the patient can reach. "
        "*smoothness p99.9*: 99.9th percentile over consecutive recorded samples of the "
        "relative change of dg/dx, |J(x_k+1) - J(x_k)| / |J(x_k)| (how abruptly the feel of "
        "the map changes), leaving out jumps, steps more than "
     << quality.jump_factor
     << " times the 90th percentile of the recording's steps: a spike the filter kept, not a "
        "movement of the hand (the CSV counts them, smoothness_skipped_steps). *eval p99*: 99th "
        "percentile of one evaluation of g and dg/dx, one point at a time on one thread (the "
        "1 kHz loop's cost): *spread* at "
     << quality.timing_points
     << " samples spread over the recording, each call in another part of the workspace; *in "
        "order* at as many consecutive samples from its middle, as the loop calls it (the "
        "targets table judges the spread one); each the smallest of three rounds, so that a "
        "stall of the shared machine during one round does not count as the evaluation's "
        "cost. *fit*: the model fit through the pairs "
        "(for a baseline: building it). *IoU*: volume IoU of the master and the slave boundary "
        "with their truths. *in object*: mapped master samples inside the slave TRUTH (the "
        "object, what the robot needs). *note*: why a row did not run (the error's first "
        "words), or that `map` would refuse it. All times are wall clock on the build "
        "machine, one run.\n\n"
     << "Folds, counted from the rows below. By model: " << model_summary(all_rows)
     << ". The radial model cannot fold by construction (wherever its boundaries are "
        "star-shaped from their origins; it refuses them otherwise), the flow checks every step "
        "on the samples and the grid, and a thin plate spline through the pairs is not "
        "constrained at all. By row:\n\n";
  std::vector<std::string> summarised;
  for (const Variant& v : variant_list) {
    bool any = false;
    for (const Row& r : all_rows) any = any || r.variant == v.label;
    if (!any) continue;
    summarised.push_back(fold_summary(v.label, all_rows));
  }
  for (const std::string& line : summarised) md << line << "\n";
  md << tables.str();
  const Targets t;
  md << "\n**The recommended preset against the fold-free targets**\n\n"
     << "The *recommended (radial, deepest)* row of each table above, then the recommended "
        "preset on more recordings (the seeds column: master / slave; the sphere has radius "
        "1 m), against the targets: no fold, residual <= "
     << format_sci(t.residual, 0) << " m, inside >= " << percent(t.inside, 0)
     << ", outside <= " << format_fixed(1000 * t.outside, 0) << " mm, volume >= " << t.volume
     << ", Hausdorff <= " << format_fixed(1000 * t.hausdorff, 0)
     << " mm, smoothness p99.9 <= " << t.smoothness << ", eval p99 <= " << t.eval_us
     << " us, fit <= " << format_fixed(1000 * t.fit_seconds, 0)
     << " ms. *rounding* is the factor the preset multiplied both roundings' sharpness by "
        "(`map --smoothness-goal`, 100 per second, 0.1 per sample at 1 kHz: x 1, then x 0.8 "
        "and x 0.65 while the map is rougher than that along the master recording); *held-out "
        "smoothness* is the same measure along "
        "another recording of the same arm (seed + "
     << kHeldOutSeed
     << "), one the map was neither made nor tuned on. *missed* names the targets a row misses "
        "(tab_map_targets.csv has the same rows).\n\n"
     << markdown_text(targets);
  md << "\n**The radial model's roundings**\n\n"
     << "The hull variant rounds the master hull outward and the slave hull inward (sharpness "
        "in units of 1 / radius in the normalised frames; `map --master-sharpness`, "
        "`--slave-sharpness`), and keeps the image of the master boundary a margin (a fraction "
        "of the slave radius, `--margin`) inside the slave boundary. Both roundings and the "
        "margin are fractions of the radius, so on a large object (the sphere of radius 1 m) "
        "they are millimetres. The preset's first, then softer (the preset's sharpness times "
        "0.8 and 0.65) and sharper ones, each as given (a sharpness given is not softened "
        "further), then the preset's with the shell profile's end slope 1 (`map --end-slope`: "
        "dR/dr on the rounded master boundary over R / r there; 1 is the profile of mapping "
        "files of version 3) and 0.25, on the recordings whose targets were hardest (the "
        "sphere's, the healthy arm's fast sweeps) and on scenario 2, against the same targets "
        "and with the same held-out recordings (tab_map_rounding.csv has the same rows).\n\n"
     << markdown_text(rounding);

  write_text_file(csv_path, csv_text(runs));
  write_text_file(md_path, md.str());
  write_text_file(targets_csv_path, csv_text(targets));
  write_text_file(rounding_csv_path, csv_text(rounding));
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_map",
     "the whole pipeline (workspan map): presets, models, origins, single changes and baselines, "
     "scored by the pipeline's check and on truths",
     &run_tab_map}};

}  // namespace
}  // namespace workspan::experiments
