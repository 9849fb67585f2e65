// The flow-eval report as JSON (every figure, for scripts) and as text (the tables a person
// reads; analysis/FLOW.md quotes them).
#include <cstdio>
#include <string>

#include "floweval/flow_eval.hpp"

namespace efference::floweval {
namespace {

using json = nlohmann::ordered_json;

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

double fraction(std::int64_t num, std::int64_t den) {
  return den ? static_cast<double>(num) / static_cast<double>(den) : 0.0;
}

json group_json(const GroupStats& g, bool vectors) {
  const double cells = static_cast<double>(g.cells);
  return {{"cells", g.cells},
          {"epe", vectors && g.cells ? json(g.epe()) : json(nullptr)},
          {"magnitude_error", g.cells ? json(g.magnitude_error()) : json(nullptr)},
          {"mean_magnitude", g.cells ? json(g.magnitude_sum / cells) : json(nullptr)},
          {"mean_true_magnitude", g.cells ? json(g.true_magnitude_sum / cells) : json(nullptr)},
          {"iou", optional_number(g.iou())},
          {"moving_fraction", fraction(g.est_moving, g.cells)},
          {"true_moving_fraction", fraction(g.true_moving, g.cells)}};
}

json edges_json(const StaticEdges& e) {
  json j = json::object();
  const char* names[StaticEdges::kParts] = {"right_column", "bottom_row", "interior"};
  for (int p = 0; p < StaticEdges::kParts; ++p)
    j[names[p]] = {
        {"cells", e.cells[p]},
        {"mean_magnitude",
         e.cells[p] ? json(e.magnitude_sum[p] / static_cast<double>(e.cells[p])) : json(nullptr)},
        {"moving_fraction", fraction(e.moving[p], e.cells[p])}};
  return j;
}

json border_json(const BorderStats& b) {
  json cols = json::array(), rows = json::array(), cols_m = json::array(), rows_m = json::array();
  for (int i = 0; i < kSide; ++i) {
    cols.push_back(b.column_mean(i));
    rows.push_back(b.row_mean(i));
    cols_m.push_back(b.column_moving_fraction(i));
    rows_m.push_back(b.row_moving_fraction(i));
  }
  return {{"frames", b.frames},
          {"frames_nonzero", b.frames_nonzero},
          {"max", b.max},
          {"left_column", b.column_mean(0)},
          {"right_column", b.column_mean(kSide - 1)},
          {"top_row", b.row_mean(0)},
          {"bottom_row", b.row_mean(kSide - 1)},
          {"interior", b.interior_mean()},
          {"right_column_moving_fraction", b.column_moving_fraction(kSide - 1)},
          {"bottom_row_moving_fraction", b.row_moving_fraction(kSide - 1)},
          {"interior_moving_fraction", b.interior_moving_fraction()},
          {"column_mean", cols},
          {"row_mean", rows},
          {"column_moving_fraction", cols_m},
          {"row_moving_fraction", rows_m}};
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string opt(const char* f, bool have, double v) { return have ? fmt(f, v) : "-"; }

}  // namespace

json to_json(const Report& r) {
  json est = json::array();
  for (const EstimatorStats& e : r.estimators) {
    json groups = json::object();
    for (int g = 0; g < kGroups; ++g)
      groups[group_name(g)] = group_json(e.groups[static_cast<std::size_t>(g)], e.has_vectors);
    est.push_back({{"name", e.name},
                   {"vectors", e.has_vectors},
                   {"groups", groups},
                   {"static_edges", edges_json(e.static_edges)}});
  }
  return {{"command", "flow-eval"},
          {"file", r.file},
          {"scenario", r.scenario},
          {"stored_method", r.stored_method},
          {"test_only", r.test_only},
          {"first", r.first},
          {"samples", r.samples},
          {"file_samples", r.file_samples},
          {"flow_scale", r.flow_scale},
          {"threshold", r.threshold},
          {"units", "pixels of the 32x32 image; valid cells (flow_true_valid) only"},
          {"estimators", est},
          {"stored_reproduced", r.stored_reproduced},
          {"next_frame_checked", r.next_frame_checked},
          {"next_frame_mismatch", r.next_frame_mismatch},
          {"variational_solves", r.variational_solves},
          {"variational_max_relative_residual", r.variational_max_residual},
          {"identical_frames",
           {{"farneback", border_json(r.farneback_border)},
            {"variational", border_json(r.variational_border)}}}};
}

std::string to_text(const Report& r) {
  std::string s = "flow-eval " + r.file + ": " + r.scenario + ", test part samples [" +
                  std::to_string(r.first) + ", " + std::to_string(r.first + r.samples) + ") of " +
                  std::to_string(r.file_samples) + (r.test_only ? " (test-only file)" : "") +
                  "\n  stored target: " + r.stored_method + ", flow_scale " +
                  fmt("%g", r.flow_scale) + ", moving = magnitude / flow_scale > " +
                  fmt("%g", r.threshold) +
                  "\n  errors in pixels of the 32x32 image over valid cells (flow_true_valid)\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-18s %-7s %8s %8s %9s %9s %9s %7s %7s %7s\n", "estimator",
                "source", "cells", "EPE", "|mag|err", "mean|mag|", "true|mag|", "IoU", "moving",
                "true_mv");
  s += line;
  for (const EstimatorStats& e : r.estimators)
    for (int g = 0; g < kGroups; ++g) {
      const GroupStats& x = e.groups[static_cast<std::size_t>(g)];
      const double c = static_cast<double>(x.cells);
      const std::optional<double> iou = x.iou();
      std::snprintf(line, sizeof line, "  %-18s %-7s %8lld %8s %9s %9s %9s %7s %7.3f %7.3f\n",
                    e.name.c_str(), group_name(g), static_cast<long long>(x.cells),
                    opt("%.4f", e.has_vectors && x.cells, x.epe()).c_str(),
                    opt("%.4f", x.cells > 0, x.magnitude_error()).c_str(),
                    opt("%.4f", x.cells > 0, x.magnitude_sum / c).c_str(),
                    opt("%.4f", x.cells > 0, x.true_magnitude_sum / c).c_str(),
                    opt("%.3f", iou.has_value(), iou.value_or(0)).c_str(),
                    fraction(x.est_moving, x.cells), fraction(x.true_moving, x.cells));
      s += line;
    }

  s += "\n  static cells of real pairs (true motion 0): mean |estimate| px (fraction moving)\n";
  std::snprintf(line, sizeof line, "  %-18s %20s %20s %20s\n", "estimator", "right column",
                "bottom row", "interior");
  s += line;
  for (const EstimatorStats& e : r.estimators) {
    const StaticEdges& se = e.static_edges;
    char parts[StaticEdges::kParts][48];
    for (int p = 0; p < StaticEdges::kParts; ++p) {
      if (se.cells[p] == 0) {
        std::snprintf(parts[p], sizeof parts[p], "-");
        continue;
      }
      std::snprintf(parts[p], sizeof parts[p], "%.4f (%.3f)",
                    se.magnitude_sum[p] / static_cast<double>(se.cells[p]),
                    fraction(se.moving[p], se.cells[p]));
    }
    std::snprintf(line, sizeof line, "  %-18s %20s %20s %20s\n", e.name.c_str(), parts[0], parts[1],
                  parts[2]);
    s += line;
  }

  s += "\n  identical frames (each frame i against itself; true motion 0): mean magnitude px\n";
  std::snprintf(line, sizeof line, "  %-12s %9s %9s %9s %9s %9s %8s %8s %8s %8s %9s\n", "estimator",
                "left", "right", "top", "bottom", "interior", "right_mv", "bott_mv", "inner_mv",
                "max", "nonzero");
  s += line;
  for (const auto& [name, b] :
       {std::pair<const char*, const BorderStats*>{"farneback", &r.farneback_border},
        {"variational", &r.variational_border}}) {
    std::snprintf(line, sizeof line,
                  "  %-12s %9.5f %9.5f %9.5f %9.5f %9.5f %8.3f %8.3f %8.3f %8.4f %9s\n", name,
                  b->column_mean(0), b->column_mean(kSide - 1), b->row_mean(0),
                  b->row_mean(kSide - 1), b->interior_mean(), b->column_moving_fraction(kSide - 1),
                  b->row_moving_fraction(kSide - 1), b->interior_moving_fraction(), b->max,
                  (std::to_string(b->frames_nonzero) + "/" + std::to_string(b->frames)).c_str());
    s += line;
  }
  s += "  farneback column means x = 26..31:";
  for (int x = kSide - 6; x < kSide; ++x) s += fmt(" %.5f", r.farneback_border.column_mean(x));
  s += "\n  farneback row means    y = 26..31:";
  for (int y = kSide - 6; y < kSide; ++y) s += fmt(" %.5f", r.farneback_border.row_mean(y));
  s += "\n\n  checks: stored target reproduced in " + std::to_string(r.stored_reproduced) + "/" +
       std::to_string(r.samples) + " samples; frame i+1 = next sample's frame i in " +
       std::to_string(r.next_frame_checked - r.next_frame_mismatch) + "/" +
       std::to_string(r.next_frame_checked) +
       " pairs; variational: " + std::to_string(r.variational_solves) +
       " CHOLMOD solves, max relative residual " + fmt("%.2e", r.variational_max_residual) + "\n";
  return s;
}

}  // namespace efference::floweval
