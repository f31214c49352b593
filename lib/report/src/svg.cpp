#include "fruitmesh/report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

namespace fruitmesh::report {
namespace {

// Plot geometry, in SVG user units (pixels at 100%).
constexpr double kWidth = 520, kHeight = 360;
constexpr double kLeft = 64, kRight = 16, kTop = 50, kBottom = 52;
// A character's width at font size 11 (an estimate: SVG cannot measure text before drawing),
// and the slant of bar labels too wide for their slot.
constexpr double kCharWidth = 6.2;
constexpr double kSlant = std::numbers::pi / 3;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

/// Round tick positions covering [lo, hi]: steps of 1, 2 or 5 times a power of ten, about 5.
std::vector<double> ticks(double lo, double hi) {
  const double span = hi - lo;
  const double raw = span / 5;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (raw <= step) break;
  }
  std::vector<double> out;
  // At most a dozen: a step under the values' precision would otherwise never advance.
  constexpr std::size_t kMaxTicks = 12;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * span && out.size() < kMaxTicks;
       t += step) {
    out.push_back(std::abs(t) < 1e-12 * span ? 0.0 : t);
  }
  return out;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  /// Widened by 5% each way, and to a unit span when degenerate.
  void pad() {
    if (!(lo <= hi)) {
      lo = 0;
      hi = 1;
    }
    if (hi - lo <= 0) {
      lo -= 0.5;
      hi += 0.5;
    }
    const double m = 0.05 * (hi - lo);
    lo -= m;
    hi += m;
  }
};

struct Frame {
  Range x, y;
  double px(double v) const {
    return kLeft + (v - x.lo) / (x.hi - x.lo) * (kWidth - kLeft - kRight);
  }
  double py(double v) const {
    return kHeight - kBottom - (v - y.lo) / (y.hi - y.lo) * (kHeight - kTop - kBottom);
  }
};

/// The picture opens; `height` is kHeight, or more below the axis for long slanted labels.
void open_svg(std::ostringstream& s, const char* kind, const Axes& axes, double height = kHeight) {
  s << "<svg class=\"plot " << kind << "\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 "
    << kWidth << " " << height << "\" width=\"" << kWidth << "\" height=\"" << height << "\">"
    << "<text class=\"plot-title\" x=\"" << kWidth / 2 << "\" y=\"20\" text-anchor=\"middle\">"
    << escape(axes.title) << "</text>";
}

void draw_axes(std::ostringstream& s, const Frame& f, const Axes& axes, bool x_ticks,
               double height = kHeight) {
  const double x0 = kLeft, x1 = kWidth - kRight, y0 = kHeight - kBottom, y1 = kTop;
  s << "<g class=\"axes\" stroke=\"#444\" fill=\"none\"><line x1=\"" << x0 << "\" y1=\"" << y0
    << "\" x2=\"" << x1 << "\" y2=\"" << y0 << "\"/><line x1=\"" << x0 << "\" y1=\"" << y0
    << "\" x2=\"" << x0 << "\" y2=\"" << y1
    << "\"/></g><g class=\"ticks\" font-size=\"11\" fill=\"#333\">";
  if (x_ticks) {
    for (double t : ticks(f.x.lo, f.x.hi)) {
      s << "<text x=\"" << f.px(t) << "\" y=\"" << y0 + 15 << "\" text-anchor=\"middle\">"
        << number(t) << "</text>";
    }
  }
  for (double t : ticks(f.y.lo, f.y.hi)) {
    s << "<line x1=\"" << x0 << "\" x2=\"" << x1 << "\" y1=\"" << f.py(t) << "\" y2=\"" << f.py(t)
      << "\" stroke=\"#e4e4e4\"/><text x=\"" << x0 - 6 << "\" y=\"" << f.py(t) + 4
      << "\" text-anchor=\"end\">" << number(t) << "</text>";
  }
  s << "</g><text x=\"" << (x0 + x1) / 2 << "\" y=\"" << height - 12
    << "\" text-anchor=\"middle\" font-size=\"12\">" << escape(axes.x_label)
    << "</text><text x=\"14\" y=\"" << (y0 + y1) / 2
    << "\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 14 " << (y0 + y1) / 2
    << ")\">" << escape(axes.y_label) << "</text>";
}

void legend(std::ostringstream& s, const std::vector<std::pair<std::string, std::string>>& items) {
  // One row between the title and the plot, so that it never hides a mark.
  double x = kLeft;
  for (const auto& [name, colour] : items) {
    s << "<g class=\"legend\"><rect x=\"" << x << "\" y=\"30\" width=\"10\" height=\"10\" fill=\""
      << colour << "\"/><text x=\"" << x + 14 << "\" y=\"39\" font-size=\"11\">" << escape(name)
      << "</text></g>";
    x += 24 + kCharWidth * static_cast<double>(name.size());
  }
}

}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<std::string> palette(std::size_t count) {
  // Okabe and Ito's colour-blind-safe set.
  static const char* colours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                  "#E69F00", "#56B4E9", "#F0E442", "#000000"};
  std::vector<std::string> out;
  for (std::size_t k = 0; k < count; ++k) out.emplace_back(colours[k % 8]);
  return out;
}

std::string scatter_svg(const Axes& axes, const std::vector<ScatterSeries>& series,
                        const std::vector<ReferenceLine>& lines,
                        const std::vector<Segment>& segments) {
  Frame f;
  for (const Segment& g : segments) {
    f.x.add(g.x0);
    f.x.add(g.x1);
    f.y.add(g.y0);
    f.y.add(g.y1);
  }
  for (const ScatterSeries& s : series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        f.x.add(s.x[i]);
        f.y.add(s.y[i]);
      }
    }
  }
  f.x.pad();
  f.y.pad();
  std::ostringstream s;
  open_svg(s, "scatter", axes);
  draw_axes(s, f, axes, true);
  std::vector<std::pair<std::string, std::string>> items;
  for (const ReferenceLine& l : lines) {
    const double xa = f.x.lo, xb = f.x.hi;
    s << "<line class=\"reference\" x1=\"" << f.px(xa) << "\" y1=\""
      << f.py(l.slope * xa + l.intercept) << "\" x2=\"" << f.px(xb) << "\" y2=\""
      << f.py(l.slope * xb + l.intercept) << "\" stroke=\"" << l.colour
      << "\" stroke-dasharray=\"5 4\"><title>" << escape(l.name) << "</title></line>";
    items.emplace_back(l.name, l.colour);
  }
  for (const Segment& g : segments) {
    s << "<line class=\"segment\" x1=\"" << f.px(g.x0) << "\" y1=\"" << f.py(g.y0) << "\" x2=\""
      << f.px(g.x1) << "\" y2=\"" << f.py(g.y1) << "\" stroke=\"" << g.colour
      << "\" stroke-width=\"3\"/>";
  }
  for (const ScatterSeries& series_k : series) {
    s << "<g class=\"series\" fill=\"" << series_k.colour << "\" fill-opacity=\"0.7\">";
    for (std::size_t i = 0; i < series_k.x.size() && i < series_k.y.size(); ++i) {
      if (!std::isfinite(series_k.x[i]) || !std::isfinite(series_k.y[i])) continue;
      s << "<circle cx=\"" << f.px(series_k.x[i]) << "\" cy=\"" << f.py(series_k.y[i])
        << "\" r=\"3\">";
      if (i < series_k.labels.size()) s << "<title>" << escape(series_k.labels[i]) << "</title>";
      s << "</circle>";
      if (series_k.show_labels && i < series_k.labels.size()) {
        s << "<text x=\"" << f.px(series_k.x[i]) + 5 << "\" y=\"" << f.py(series_k.y[i]) - 5
          << "\" font-size=\"12\" fill=\"#000\">" << escape(series_k.labels[i]) << "</text>";
      }
    }
    s << "</g>";
    items.emplace_back(series_k.name, series_k.colour);
  }
  legend(s, items);
  s << "</svg>";
  return s.str();
}

std::string bars_svg(const Axes& axes, const std::vector<std::string>& series,
                     const std::vector<std::string>& colours, const std::vector<BarGroup>& groups) {
  Frame f;
  f.y.add(0);
  for (const BarGroup& g : groups) {
    for (std::size_t k = 0; k < g.values.size(); ++k) {
      const double w = k < g.whiskers.size() ? g.whiskers[k] : 0;
      f.y.add(g.values[k] + w);
      f.y.add(g.values[k] - w);
    }
  }
  f.y.pad();
  f.x.lo = 0;
  f.x.hi = static_cast<double>(std::max<std::size_t>(1, groups.size()));
  const double slot = (kWidth - kLeft - kRight) / f.x.hi;
  // Labels wider than their slot are slanted, and the picture grows below the axis to hold them.
  double widest = 0;
  for (const BarGroup& g : groups) widest = std::max(widest, kCharWidth * double(g.label.size()));
  const bool slanted = widest > 0.95 * slot;
  const double height =
      slanted ? kHeight + std::max(0.0, widest * std::sin(kSlant) + 14 - (kBottom - 24)) : kHeight;
  std::ostringstream s;
  open_svg(s, "bars", axes, height);
  draw_axes(s, f, axes, false, height);
  const double bar = 0.8 * slot / static_cast<double>(std::max<std::size_t>(1, series.size()));
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const BarGroup& g = groups[gi];
    const double left = kLeft + slot * static_cast<double>(gi) + 0.1 * slot;
    for (std::size_t k = 0; k < g.values.size() && k < series.size(); ++k) {
      if (!std::isfinite(g.values[k])) continue;
      const double y_top = f.py(std::max(0.0, g.values[k])),
                   y_bottom = f.py(std::min(0.0, g.values[k]));
      const double x = left + bar * static_cast<double>(k);
      s << "<rect class=\"bar\" x=\"" << x << "\" y=\"" << y_top << "\" width=\"" << bar * 0.92
        << "\" height=\"" << std::max(0.5, y_bottom - y_top) << "\" fill=\""
        << colours[k % colours.size()] << "\"><title>"
        << escape(g.label + ", " + series[k] + ": " + number(g.values[k])) << "</title></rect>";
      if (k < g.whiskers.size() && g.whiskers[k] > 0) {
        const double cx = x + bar * 0.46;
        s << "<line class=\"whisker\" x1=\"" << cx << "\" x2=\"" << cx << "\" y1=\""
          << f.py(g.values[k] - g.whiskers[k]) << "\" y2=\"" << f.py(g.values[k] + g.whiskers[k])
          << "\" stroke=\"#222\"/>";
      }
    }
    const double cx = left + 0.4 * slot, cy = kHeight - kBottom + 15;
    s << "<text x=\"" << cx << "\" y=\"" << cy << "\" font-size=\"11\" text-anchor=\""
      << (slanted ? "end" : "middle") << "\"";
    if (slanted) {
      s << " transform=\"rotate(" << -kSlant * 180 / std::numbers::pi << " " << cx << " " << cy
        << ")\"";
    }
    s << ">" << escape(g.label) << "</text>";
  }
  std::vector<std::pair<std::string, std::string>> items;
  for (std::size_t k = 0; k < series.size(); ++k)
    items.emplace_back(series[k], colours[k % colours.size()]);
  legend(s, items);
  s << "</svg>";
  return s.str();
}

}  // namespace fruitmesh::report
