// Private: minimal line plots drawn with OpenCV, for the paper-style figures.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace coopnav::sim::plot {

struct Line {
  std::vector<double> x, y;
  cv::Scalar color;  // BGR
  int thickness = 1;
  std::string label;
};

struct Panel {
  std::string title, y_label;
  std::vector<Line> lines;
};

// Panels stacked in `columns` columns; every panel shares the x axis label.
cv::Mat draw(const std::vector<Panel>& panels, int columns, const std::string& x_label,
             const std::string& heading);

}  // namespace coopnav::sim::plot
