// SPDX-License-Identifier: GPL-3.0-or-later
// The whole pipeline, from a master and a slave demonstration to a mapping (`workspan map`):
//
//   filter (preprocess/: outliers, eq. 8) -> boundary (boundary/: eq. 9 or better)
//   -> landmark pairs (landmarks/: eq. 10-11 or better) -> spline fit (tps/: eq. 2-7)
//   -> check (the master boundary sent through g, against the slave boundary)
//
// Each stage is the library function the single-stage commands call; this file only chains
// them, records what each did, and names the stage and the demonstration in its errors.
// Two presets: `paper`, the paper's choices, and `recommended`, what this project's own
// measurements (docs/mapping.md) say works better; explicit overrides win over either.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "boundary/boundary.h"
#include "landmarks/landmarks.h"
#include "mapping/mapping.h"
#include "mesh/mesh.h"
#include "pipeline/quality.h"
#include "pipeline/reports.h"
#include "preprocess/pipeline.h"
#include "preprocess/report.h"
#include "tps/spline.h"

namespace workspan {

enum class MapPreset {
  /// The paper's choices: temporal down-sampling to m = kPaperDownsample samples (eq. 8),
  /// slices (section III-A), paper rays d = 10 (eq. 10-11), the paper kernel r^2 ln r^2
  /// (eq. 3), lambda = 0.
  Paper,
  /// The measured better choices (docs/mapping.md, "Presets", experiments/tab_map): radius outlier
  /// removal with a 5 mm radius (kRecommendedRadius), the 3D convex hull (on 45 s
  /// demonstrations, which reach only part of their workspace, it follows the truth better
  /// than the alpha wrap at its default alpha, which shrinks onto the trajectory), Fibonacci
  /// rays (N = 100), the biharmonic kernel r (the 3D minimiser of eq. 1), lambda = 0.
  Recommended,
};

/// "paper" or "recommended".
std::string preset_name(MapPreset preset);
/// Inverse of preset_name; throws InputError naming the value.
MapPreset parse_map_preset(const std::string& name);

/// m of eq. 8 in the paper preset. The paper leaves m open. Measured (experiments/tab_map,
/// docs/mapping.md, "Presets"): on 45 s clean demonstrations the slices boundary of m = 2,000
/// samples follows the true workspace better than that of 10,000 in every scenario (master volume
/// IoU 0.32-0.76 against 0.25-0.69): the automatic band thickness gives 4 thick bands, and a
/// thin band of a trajectory holds too few passes for its hull to reach the walls.
inline constexpr Eigen::Index kPaperDownsample = 2000;

/// The recommended preset's filter. The radius filter's own default (1.5 mm) is made for
/// 1 kHz recordings: on the shipped 100 Hz datasets it removes 37-43 % of the real samples.
/// At 5 mm it removes 0-2 % of those, no inlier of a 1 kHz recording, and 84-93 % of 1-5 cm
/// spikes (91 % at 100 Hz); a spike it keeps lies within 5 mm of a real sample, so it moves
/// a hull by at most that much.
inline constexpr RadiusOptions kRecommendedRadius{0.005, 2};

/// Everything build_map does, as plain options of the stages. map_options() fills them from
/// a preset and overrides; a caller may also edit any field directly.
struct MapOptions {
  MapPreset preset = MapPreset::Recommended;  ///< the preset the fields started from
  /// Filter steps for both demonstrations (none set: no filtering). The command line and the
  /// Python module read them from a spec, parse_filter_spec; reports write filter_spec.
  FilterPipeline filter;
  BoundaryOptions boundary;   ///< both demonstrations
  LandmarkOptions landmarks;  ///< pairs on the two boundaries
  /// The mapping model through the pairs (docs/mapping.md, "Mapping models"): the paper's
  /// TPS, or a fold-free model.
  MapModel model = MapModel::Radial;
  FitOptions fit;  ///< the spline through the pairs (Tps), or each step's (Flow)
  /// Refuse (ComputeError, nothing written) a mapping that folds anywhere it is checked
  /// (det dg/dx <= 0 on a kept master sample or a grid point inside the master boundary).
  /// false keeps it, so that the paper's own behaviour can be measured.
  bool allow_folds = false;
  QualityOptions quality;  ///< the check after the fit (grid, trajectory rate)
  /// Radial model on two convex boundaries: the hull variant (mapping/radial.h), which sends
  /// the master boundary onto the slave boundary between the landmark directions too; false,
  /// or a boundary that is not convex: the spline variant.
  bool radial_hull = true;
  double radial_sharpness = 200.0;  ///< RadialHulls::sharpness of the hull variant (slave hull)
  /// RadialHulls::profile, master_sharpness, shell_start, shell_peak and shell_end_slope of
  /// the hull variant (the core profile ignores these and radial_sharpness: it takes the
  /// sharpness, margin and support it had, RadialHulls::kCore*).
  RadialProfile radial_profile = RadialProfile::Shell;
  double radial_master_sharpness = 60.0;
  double radial_shell_start = 0.6;
  double radial_shell_peak = 0.9;
  double radial_shell_end_slope = 0.5;
  /// RadialHulls::margin of the hull variant: the master boundary is sent this fraction of the
  /// slave radius inside the slave boundary between the landmarks.
  double radial_margin = 0.003;
  /// The radial hull variant's shell profile softens both roundings (the sharpness of both hulls
  /// times each factor of kRadialSoftening in turn) while the Jacobian's p99.9 relative change
  /// along the master recording, per second (MapQuality::smoothness_p999_per_s: per sample
  /// times quality.sample_rate, so the same goal holds at any rate), exceeds this; 100 is 0.1
  /// per sample at 1 kHz. 0 keeps the roundings as given. An explicit sharpness (MapOverrides)
  /// sets it to 0 unless it is given too.
  double radial_smoothness_goal = 100.0;
  /// A demonstration with fewer samples than this after filtering is refused: a filter that
  /// left so few has removed the workspace, not its outliers.
  Eigen::Index min_samples = 20;
};

/// The factors MapOptions::radial_smoothness_goal tries after the roundings as given, softest
/// last (docs/mapping.md, "The radial model's roundings").
inline constexpr double kRadialSoftening[] = {0.8, 0.65};

/// What an explicit flag sets, over the preset (unset: the preset's value).
struct MapOverrides {
  std::optional<FilterPipeline> filter;
  std::optional<BoundaryMethod> boundary;
  std::optional<LandmarkMethod> landmarks;
  std::optional<Kernel> kernel;
  std::optional<double> lambda;
  std::optional<double> support;  ///< Wendland support radius (metres)
  std::optional<MapModel> model;
  std::optional<int> landmark_count;   ///< Fibonacci directions (or angle-matched seeds)
  std::optional<CentreMethod> centre;  ///< origin of the landmark rays on both boundaries
  /// The radial hull variant's roundings (radial_master_sharpness, radial_sharpness): sharper
  /// follows the boundaries more closely, at the price of smoothness (docs/mapping.md).
  std::optional<double> master_sharpness, slave_sharpness;
  std::optional<double> margin;           ///< radial_margin
  std::optional<double> end_slope;        ///< radial_shell_end_slope
  std::optional<double> smoothness_goal;  ///< radial_smoothness_goal (0: off)
};

/// The options of `preset` with `overrides` applied on top, checked (check_map_options).
MapOptions map_options(MapPreset preset, const MapOverrides& overrides = {});

/// Throws InputError for options no stage can run with: a filter step that cannot run
/// (check_filters, naming the step), lambda not a finite number >= 0, a Wendland kernel without a
/// support radius > 0, a radial sharpness outside [1, 1e4], margin outside [0, 0.05] or end
/// slope outside [0.05, 1], a
/// smoothness goal that is negative or not finite, a quality sample rate that is not > 0,
/// min_samples < 5. Cheap: run it
/// before reading any file.
void check_map_options(const MapOptions& options);

/// One demonstration through filter and boundary.
struct MapSideReport {
  Eigen::Index samples = 0;           ///< samples in the demonstration
  Eigen::Index kept = 0;              ///< samples left after filtering
  std::vector<FilterReport> filters;  ///< one per filter step run
  double filter_seconds = 0.0;
  BoundaryMeasures measures;  ///< of the boundary, over the kept samples
};

struct MapReport {
  MapSideReport master;
  MapSideReport slave;
  /// True when the slave boundary was given (build_map's mesh overload), not computed from a
  /// demonstration: slave.samples and slave.kept are 0 then.
  bool slave_boundary_given = false;
  Eigen::Index pairs = 0;  ///< landmark pairs the mapping was fitted to
  int flow_steps = 0;      ///< Flow: K, the number of composed steps
  /// Radial hull variant: the factor its roundings' sharpness was multiplied by (1, or one of
  /// kRadialSoftening), and the smoothness p99.9 per second of each rounding tried, in order
  /// (empty when MapOptions::radial_smoothness_goal did not apply).
  double rounding_factor = 1.0;
  std::vector<double> rounding_smoothness_per_s;
  double rounding_seconds = 0.0;  ///< the search: its refits and smoothness passes
  double landmark_seconds = 0.0;
  double fit_seconds = 0.0;     ///< the first fit (a softened rounding's refit is as long)
  double max_residual = 0.0;    ///< largest |g(r_i) - t_i| (metres)
  double bending_energy = 0.0;  ///< ThinPlateSpline::bending_energy() (Tps; NaN otherwise)
  double condition = 0.0;       ///< 1-norm condition estimate of the solved system (Tps)
  /// Fraction of the vertices of g(master boundary) (mapped_master_boundary) inside (or on)
  /// the slave boundary: how much of the recorded workspace's edge lands in the object.
  double boundary_inside = 0.0;
  /// Fraction of the kept master samples whose image lies inside the slave boundary.
  double samples_inside = 0.0;
  /// Largest distance of a mapped master sample outside the slave boundary (metres): the
  /// most `apply --clamp` moves a point of the recording.
  double max_outside = 0.0;
  /// Fraction of the kept master samples where g folds: det(dg/dx) <= 0, so that g is not
  /// locally invertible there and a hand movement can send the robot the mirrored way.
  double folded = 0.0;
  double mapped_volume = 0.0;  ///< volume enclosed by g(master boundary), m^3
  /// Everything the check measured (pipeline/quality.h): folds on the samples and on a grid
  /// inside the master boundary, det and anisotropy percentiles, boundary match, reach,
  /// smoothness, evaluation time. The fields above are taken from it.
  MapQuality quality;
  double check_seconds = 0.0;
  double total_seconds = 0.0;
};

/// Everything build_map made.
struct MapResult {
  MapOptions options;                     ///< as used
  std::vector<Eigen::Index> master_kept;  ///< rows of the master input kept by the filter
  std::vector<Eigen::Index> slave_kept;   ///< rows of the slave input kept by the filter
  Eigen::MatrixX3d master_samples;        ///< #kept by 3 filtered master samples (metres)
  Eigen::MatrixX3d slave_samples;         ///< #kept by 3 filtered slave samples (metres)
  Boundary master_boundary;
  Boundary slave_boundary;
  LandmarkPairs landmarks;
  Mapping mapping;  ///< g: master -> slave, fitted to the landmark pairs
  /// g(master boundary): the master boundary subdivided (edges of at most 8 % of its
  /// bounding-box diagonal, then split wherever an edge's image is longer than 4 % of the
  /// slave boundary's, or its midpoint's image lies more than 0.2 % of that diagonal, at most
  /// 1 mm, from the image's chord) and every vertex sent through g: the image of the master
  /// workspace, which should cover the slave boundary.
  TriangleMesh mapped_master_boundary;
  MapReport report;
};

/// How build_map names the demonstrations in its errors (the CLI passes the files).
struct MapNames {
  std::string master = "the master demonstration";
  std::string slave = "the slave demonstration";
};

/// Run the pipeline. Errors keep their kind (InputError: bad data or options; ComputeError:
/// a stage that could not give a trustworthy answer) and say which stage failed on which
/// demonstration, with the stage's own message and fix.
/// @param[in] master_samples  #M by 3 master (patient) demonstration samples, metres
/// @param[in] slave_samples   #S by 3 slave (object) demonstration samples, metres
MapResult build_map(const Eigen::MatrixX3d& master_samples, const Eigen::MatrixX3d& slave_samples,
                    const MapOptions& options, const MapNames& names = {});

/// The same onto a known slave boundary (an object's CAD mesh, `map --slave-boundary`)
/// instead of one computed from a slave demonstration, which reaches only part of the
/// object. names.slave names the mesh.
/// @param[in] slave_boundary  closed, outward-oriented mesh of the slave workspace (metres):
///                            one solid without cavities (require_single_solid, InputError
///                            naming names.slave before any other work)
MapResult build_map(const Eigen::MatrixX3d& master_samples, const TriangleMesh& slave_boundary,
                    const MapOptions& options, const MapNames& names = {});

/// g(master boundary), measured on a refinement of the master boundary: subdivided to edges
/// of at most 4 % of its bounding-box diagonal, then split wherever g stretches an edge past
/// 2 % of the slave boundary's (common/subdivide.h), so that chords of a coarse hull do not
/// stand in for the curved image. build_map and the experiments' baselines both use it.
/// @param[out] refined  the refined master boundary (same faces as the returned image)
/// @return the image: refined.V sent through g, refined.F
TriangleMesh map_master_boundary(const Mapping& g, const TriangleMesh& master_boundary,
                                 const TriangleMesh& slave_boundary, TriangleMesh& refined);

/// The spline through landmark pairs with the kernel of `options`: fit_tps (dense) for the
/// global kernels, fit_wendland_sparse (CHOLMOD) for Wendland, whose K is sparse.
/// @param[in] source  #n by 3 master landmarks (metres)
/// @param[in] target  #n by 3 slave landmarks (metres)
ThinPlateSpline fit_spline(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                           const FitOptions& options);

/// The "pipeline" member of the mapping file (JSON object text): preset, filter spec,
/// boundary method and parameters used, landmark method and its parameters, kernel,
/// support, lambda, and the counts (samples, kept, boundary vertices and faces, pairs).
std::string map_pipeline_json(const MapResult& result);

/// The report (JSON object text): the options used (map_pipeline_json), each stage's report
/// (filter steps, boundary_report_json of both boundaries, landmark_report_json), the fit
/// (residual, bending energy, condition) and the check, with timings in seconds.
std::string map_report_json(const MapResult& result);

/// Write the mapping file: the spline in the schema of mapping/mapping_file.h plus the members
/// "slave_boundary" (for apply --clamp) and "pipeline". Writes `path` directly: wrap it in an
/// OutputTransaction for all-or-nothing output.
void write_map(const std::filesystem::path& path, const MapResult& result);

}  // namespace workspan
