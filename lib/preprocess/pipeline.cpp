// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/pipeline.h"

#include <cmath>

#include "common/csv.h"
#include "common/error.h"

namespace workspan {

namespace {

/// Map the kept rows of a step (indices into `current`) back onto the original rows.
void narrow(std::vector<Eigen::Index>& current, const FilterResult& step) {
  std::vector<Eigen::Index> next;
  next.reserve(step.kept.size());
  for (const Eigen::Index k : step.kept) next.push_back(current[static_cast<std::size_t>(k)]);
  current.swap(next);
}

Eigen::MatrixX3d rows_of(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                         const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = P.row(rows[i]);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<double> parse_values(const std::string& step, const std::string& text,
                                 std::size_t min_count, std::size_t max_count) {
  std::vector<double> values;
  if (!text.empty()) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      const std::string field = text.substr(start, comma - start);
      double v = 0.0;
      if (!parse_finite_double(field, v)) {
        throw InputError("filter step '" + step + "': '" + field + "' is not a finite number");
      }
      values.push_back(v);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (!values.empty() && (values.size() < min_count || values.size() > max_count)) {
    throw InputError("filter step '" + step + "' takes " + std::to_string(min_count) +
                     (max_count > min_count ? " or " + std::to_string(max_count) : "") +
                     " values, not " + std::to_string(values.size()));
  }
  return values;
}

int whole(const std::string& step, const char* name, double v) {
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw InputError("filter step '" + step + "': " + name + " = " + format_double(v) +
                     " must be a whole number");
  }
  return static_cast<int>(v);
}

// One step's values, as check_filters (preprocess/pipeline.h) names them.
void check_step(const StatisticalOptions& o) {
  if (o.k < 1 || o.k > kMaxFilterNeighbours) {
    throw InputError("filter step 'sor': K = " + std::to_string(o.k) + "; use K from 1 to " +
                     std::to_string(kMaxFilterNeighbours));
  }
  if (!std::isfinite(o.std_ratio)) {
    throw InputError("filter step 'sor': STD = " + format_double(o.std_ratio) +
                     "; use a finite number of standard deviations");
  }
}

void check_step(const RadiusOptions& o) {
  if (!(o.radius > 0)) {
    throw InputError("filter step 'ror': RADIUS = " + format_double(o.radius) +
                     "; use a radius > 0 (metres)");
  }
  if (o.min_neighbours < 1 || o.min_neighbours > kMaxFilterNeighbours) {
    throw InputError("filter step 'ror': MIN = " + std::to_string(o.min_neighbours) +
                     "; use MIN from 1 to " + std::to_string(kMaxFilterNeighbours));
  }
}

void check_step(const VoxelOptions& o) {
  if (!(o.leaf > 0)) {
    throw InputError("filter step 'voxel': LEAF = " + format_double(o.leaf) +
                     "; use a leaf > 0 (metres)");
  }
}

void check_downsample(Eigen::Index m) {
  if (m < 1)
    throw InputError("filter step 'downsample': M = " + std::to_string(m) + "; use M >= 1");
}

}  // namespace

void check_filters(const FilterPipeline& p) {
  if (p.statistical) check_step(*p.statistical);
  if (p.radius) check_step(*p.radius);
  if (p.voxel) check_step(*p.voxel);
  if (p.downsample) check_downsample(*p.downsample);
}

std::string filter_spec(const FilterPipeline& p) {
  std::string out;
  const auto add = [&](const std::string& step) { out += (out.empty() ? "" : ";") + step; };
  if (p.statistical) {
    add("sor=" + std::to_string(p.statistical->k) + "," + format_double(p.statistical->std_ratio));
  }
  if (p.radius) {
    add("ror=" + format_double(p.radius->radius) + "," + std::to_string(p.radius->min_neighbours));
  }
  if (p.voxel) add("voxel=" + format_double(p.voxel->leaf));
  if (p.downsample) add("downsample=" + std::to_string(*p.downsample));
  return out.empty() ? "none" : out;
}

PipelineResult run_filters(const Eigen::Ref<const Eigen::MatrixX3d>& P,
                           const FilterPipeline& pipeline) {
  PipelineResult result;
  result.kept.resize(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) result.kept[static_cast<std::size_t>(i)] = i;
  const auto step = [&](auto&& run) {
    const Eigen::MatrixX3d current = rows_of(P, result.kept);
    const FilterResult r = run(current);
    narrow(result.kept, r);
    result.reports.push_back(r.report);
  };
  if (pipeline.statistical) {
    step([&](const Eigen::MatrixX3d& Q) {
      return statistical_outlier_removal(Q, *pipeline.statistical);
    });
  }
  if (pipeline.radius) {
    step([&](const Eigen::MatrixX3d& Q) { return radius_outlier_removal(Q, *pipeline.radius); });
  }
  if (pipeline.voxel) {
    step([&](const Eigen::MatrixX3d& Q) { return voxel_downsample(Q, *pipeline.voxel); });
  }
  if (pipeline.downsample) {
    step([&](const Eigen::MatrixX3d& Q) {
      return temporal_downsample(Q.rows(), *pipeline.downsample);
    });
  }
  return result;
}

FilterPipeline parse_filter_spec(const std::string& spec) {
  FilterPipeline p;
  std::size_t start = 0;
  bool none = false, steps = false;  // "none" means no step: it cannot come with one
  while (start <= spec.size()) {
    const std::size_t semi = spec.find(';', start);
    const std::string item = trim(spec.substr(start, semi - start));
    start = semi == std::string::npos ? spec.size() + 1 : semi + 1;
    // An empty step: ';' alone ran no filter at all (map's presets filter by default), and
    // 'sor;' or 'sor;;ror' read past it.
    if (item.empty()) {
      throw InputError("filter steps '" + spec +
                       "' hold an empty step (a ';' at either end, or two in a row); remove it, "
                       "or give none for no filter");
    }
    if (item == "none") none = true;
    if (item == "none") continue;
    steps = true;
    const std::size_t eq = item.find('=');
    const std::string name = trim(item.substr(0, eq));
    const std::string args = eq == std::string::npos ? "" : trim(item.substr(eq + 1));
    // Each step runs once, in a fixed order: a step named twice kept the last of its settings
    // and dropped the other without a word ('sor=8,1;sor=4,3' ran sor=4,3 alone).
    if ((name == "sor" && p.statistical) || (name == "ror" && p.radius) ||
        (name == "voxel" && p.voxel) || (name == "downsample" && p.downsample)) {
      throw InputError("filter steps '" + spec + "' name '" + name +
                       "' twice; each step runs once (in the order sor, ror, voxel, "
                       "downsample): give it once, with the settings you want");
    }
    if (name == "sor") {
      const auto v = parse_values(name, args, 2, 2);
      StatisticalOptions o;
      if (!v.empty()) {
        o.k = whole(name, "K", v[0]);
        o.std_ratio = v[1];
      }
      check_step(o);
      p.statistical = o;
    } else if (name == "ror") {
      const auto v = parse_values(name, args, 2, 2);
      RadiusOptions o;
      if (!v.empty()) {
        o.radius = v[0];
        o.min_neighbours = whole(name, "MIN", v[1]);
      }
      check_step(o);
      p.radius = o;
    } else if (name == "voxel") {
      const auto v = parse_values(name, args, 1, 1);
      VoxelOptions o;
      if (!v.empty()) o.leaf = v[0];
      check_step(o);
      p.voxel = o;
    } else if (name == "downsample") {
      const auto v = parse_values(name, args, 1, 1);
      if (v.empty()) throw InputError("filter step 'downsample' needs M: downsample=M");
      const int m = whole(name, "M", v[0]);
      check_downsample(m);
      p.downsample = m;
    } else {
      throw InputError("unknown filter step '" + name +
                       "'; use sor[=K,STD], ror[=RADIUS,MIN], voxel[=LEAF] or downsample=M, "
                       "separated by ';'");
    }
  }
  if (none && steps) {
    throw InputError("filter steps '" + spec +
                     "' name 'none' and a step; give either none or the steps");
  }
  return p;
}

}  // namespace workspan
