#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coopnav::sim::plot {
namespace {

constexpr int kPanelW = 620, kPanelH = 260, kMarginL = 80, kMarginR = 15, kMarginT = 28, kMarginB = 34;

std::string tick_text(double v) {
  char buf[32];
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e-2 && a < 1e3) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.1e", v);
  }
  return buf;
}

void draw_panel(cv::Mat& img, const Panel& p, cv::Rect area, const std::string& x_label) {
  const cv::Rect plot(area.x + kMarginL, area.y + kMarginT, area.width - kMarginL - kMarginR,
                      area.height - kMarginT - kMarginB);
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& l : p.lines) {
    for (std::size_t i = 0; i < l.x.size(); ++i) {
      if (!std::isfinite(l.y[i])) continue;
      x0 = std::min(x0, l.x[i]);
      x1 = std::max(x1, l.x[i]);
      y0 = std::min(y0, l.y[i]);
      y1 = std::max(y1, l.y[i]);
    }
  }
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (x0 > 0.0 && x0 < 0.05 * (x1 - x0)) x0 = 0.0;  // time axes start at 0
  if (!(y1 > y0)) {
    y0 -= 1.0;
    y1 += 1.0;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>((x - x0) / (x1 - x0) * plot.width),
                     plot.y + plot.height - static_cast<int>((y - y0) / (y1 - y0) * plot.height));
  };
  cv::rectangle(img, plot, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double yv = y0 + (y1 - y0) * k / 4.0;
    const cv::Point a = px(x0, yv);
    cv::line(img, a, px(x1, yv), cv::Scalar(225, 225, 225), 1);
    cv::putText(img, tick_text(yv), {area.x + 4, a.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    const double xv = x0 + (x1 - x0) * k / 4.0;
    const cv::Point b = px(xv, y0);
    cv::putText(img, tick_text(xv), {b.x - 10, plot.y + plot.height + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (const auto& l : p.lines) {
    std::vector<cv::Point> pts;
    pts.reserve(l.x.size());
    for (std::size_t i = 0; i < l.x.size(); ++i) {
      if (std::isfinite(l.y[i])) pts.push_back(px(l.x[i], l.y[i]));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, l.color, l.thickness, cv::LINE_AA);
  }
  cv::putText(img, p.title, {plot.x, area.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, p.y_label, {plot.x + plot.width - 120, area.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  cv::putText(img, x_label, {plot.x + plot.width / 2 - 20, area.y + area.height - 4},
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
}

}  // namespace

cv::Mat draw(const std::vector<Panel>& panels, int columns, const std::string& x_label,
             const std::string& heading) {
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(columns) - 1) /
                                    static_cast<std::size_t>(columns));
  const int legend_h = 66;
  cv::Mat img(rows * kPanelH + legend_h, columns * kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  // The heading wraps at the figure's width.
  const std::size_t chars_per_line = static_cast<std::size_t>(img.cols / 9);
  std::string rest = heading;
  for (int line = 0; line < 2 && !rest.empty(); ++line) {
    std::size_t cut = rest.size() <= chars_per_line ? rest.size() : rest.rfind(' ', chars_per_line);
    if (cut == std::string::npos || cut == 0) cut = std::min(rest.size(), chars_per_line);
    cv::putText(img, rest.substr(0, cut), {10, 18 + 18 * line}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    rest = cut < rest.size() ? rest.substr(cut + 1) : "";
  }
  // Legend from the first panel's labelled lines.
  int lx = 10;
  if (!panels.empty()) {
    for (const auto& l : panels.front().lines) {
      if (l.label.empty()) continue;
      cv::line(img, {lx, 54}, {lx + 25, 54}, l.color, 2, cv::LINE_AA);
      cv::putText(img, l.label, {lx + 30, 58}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
      lx += 40 + 9 * static_cast<int>(l.label.size());
    }
  }
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    draw_panel(img, panels[i], cv::Rect(c * kPanelW, legend_h + r * kPanelH, kPanelW, kPanelH), x_label);
  }
  return img;
}

}  // namespace coopnav::sim::plot
