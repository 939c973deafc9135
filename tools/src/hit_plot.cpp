#include "dartcatch/tools/hit_plot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace dartcatch::tools {

namespace {
constexpr int kPanel = 230;  // px
constexpr int kColumns = 5;
constexpr int kHeader = 40;
// Dartboard ring radii (m): bull, outer bull, treble inner/outer, double inner/outer.
constexpr double kRings[] = {0.00635, 0.0159, 0.099, 0.107, 0.162, 0.170};

void append(std::string& out, const char* format, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, args...);
  out += buf;
}

std::string colour_for(double fraction) {
  // Early estimates light blue, late ones dark blue.
  const int r = static_cast<int>(170 - 160 * fraction);
  const int g = static_cast<int>(200 - 150 * fraction);
  const int b = static_cast<int>(255 - 105 * fraction);
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

void panel(std::string& out, const ThrowEvaluation& t, int px, int py) {
  double half = 0.02;
  for (const PredictionRow& p : t.estimates) {
    half = std::max(half, 1.15 * std::hypot(p.x - t.truth.x(), p.y - t.truth.y()));
  }
  half = std::min(half, 0.12);
  const double scale = (kPanel - 20) / (2.0 * half);  // px per metre
  const double cx = px + kPanel / 2.0, cy = py + kPanel / 2.0 + 8;
  const auto sx = [&](double x) { return cx + (x - t.truth.x()) * scale; };
  const auto sy = [&](double y) { return cy - (y - t.truth.y()) * scale; };

  append(out, "<clipPath id=\"c%d\"><rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\"/></clipPath>\n", t.throw_id,
         px + 4, py + 18, kPanel - 8, kPanel - 22);
  append(out, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#fbfbf8\" stroke=\"#999\"/>\n", px + 4,
         py + 18, kPanel - 8, kPanel - 22);
  append(out, "<g clip-path=\"url(#c%d)\">\n", t.throw_id);
  for (double r : kRings) {
    append(out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"none\" stroke=\"#2a7a2a\" stroke-width=\"1\"/>\n",
           sx(0.0), sy(0.0), r * scale);
  }
  const std::size_t n = t.estimates.size();
  std::string path;
  for (std::size_t i = 0; i < n; ++i) {
    const PredictionRow& p = t.estimates[i];
    const std::string colour = colour_for(n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 1.0);
    Eigen::Matrix2d cov;
    cov << p.cov_xx, p.cov_xy, p.cov_xy, p.cov_yy;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d ev = eig.eigenvalues().cwiseMax(0.0);
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    // SVG y points down, so the angle flips sign.
    const double angle = -std::atan2(major.y(), major.x()) * 180.0 / M_PI;
    append(out,
           "<ellipse cx=\"%.2f\" cy=\"%.2f\" rx=\"%.2f\" ry=\"%.2f\" transform=\"rotate(%.1f %.2f %.2f)\" "
           "fill=\"none\" stroke=\"%s\" stroke-width=\"1\"/>\n",
           sx(p.x), sy(p.y), std::sqrt(ev(1)) * scale, std::sqrt(ev(0)) * scale, angle, sx(p.x), sy(p.y),
           colour.c_str());
    append(out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"2.2\" fill=\"%s\"/>\n", sx(p.x), sy(p.y), colour.c_str());
    char point[48];
    std::snprintf(point, sizeof point, "%s%.2f,%.2f", i == 0 ? "" : " ", sx(p.x), sy(p.y));
    path += point;
  }
  if (n > 1) {
    append(out, "<polyline points=\"%s\" fill=\"none\" stroke=\"#6688bb\" stroke-width=\"0.7\"/>\n", path.c_str());
  }
  // True hit: a red cross.
  append(out,
         "<path d=\"M%.2f %.2fl10 10m0 -10l-10 10\" stroke=\"#d00\" stroke-width=\"2\"/>\n",
         sx(t.truth.x()) - 5, sy(t.truth.y()) - 5);
  // Scale bar: 1 cm.
  append(out, "<path d=\"M%d %dh%.2f\" stroke=\"#333\" stroke-width=\"2\"/>\n", px + 12, py + kPanel - 10,
         0.01 * scale);
  append(out, "<text x=\"%d\" y=\"%d\" font-size=\"9\">1 cm</text>\n", px + 14, py + kPanel - 13);
  out += "</g>\n";
  if (t.track == 0) {
    append(out, "<text x=\"%d\" y=\"%d\" font-size=\"11\">throw %d: not tracked</text>\n", px + 6, py + 13, t.throw_id);
  } else {
    append(out, "<text x=\"%d\" y=\"%d\" font-size=\"11\">throw %d: last %.2f cm, %d meas, %zu est</text>\n",
           px + 6, py + 13, t.throw_id, *t.last_error_m * 100.0, t.measurements, n);
  }
}
}  // namespace

std::string hit_plot_svg(const Evaluation& ev, const std::string& title) {
  const int rows = (static_cast<int>(ev.throws.size()) + kColumns - 1) / kColumns;
  const int width = kColumns * kPanel, height = kHeader + std::max(rows, 1) * kPanel;
  std::string out;
  append(out,
         "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
         "font-family=\"sans-serif\">\n",
         width, height, width, height);
  append(out, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", width, height);
  append(out, "<text x=\"8\" y=\"18\" font-size=\"14\">%s</text>\n", title.c_str());
  append(out,
         "<text x=\"8\" y=\"34\" font-size=\"10\">board rings green; estimates light (early) to dark (late) with "
         "1-sigma ellipses; true hit red; view from the thrower, x right, y up</text>\n");
  for (std::size_t i = 0; i < ev.throws.size(); ++i) {
    panel(out, ev.throws[i], static_cast<int>(i % kColumns) * kPanel,
          kHeader + static_cast<int>(i / kColumns) * kPanel);
  }
  out += "</svg>\n";
  return out;
}

Result<void> write_hit_plot_svg(const std::filesystem::path& file, const Evaluation& ev, const std::string& title) {
  std::ofstream out(file);
  if (!out) return fail(file.string() + ": cannot open for writing");
  out << hit_plot_svg(ev, title);
  if (!out) return fail(file.string() + ": write failed");
  return {};
}

}  // namespace dartcatch::tools
