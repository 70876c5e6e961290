#pragma once
/// The CLI's charts, drawn with PLplot (LGPL, linked by tools/ only; DESIGN.md): line charts,
/// horizontal grouped bar charts and a labelled heat map. Each is rendered off-screen by PLplot's
/// `mem` driver into a CV_8UC3 (BGR) picture of the stated size, which the caller writes with
/// io::write_image (atomic) or stacks with cv::vconcat. The library returns the numbers; only
/// tools/ turns them into pictures.
/// Thread safety: PLplot keeps global state, so every function here serialises on one mutex.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace onlinesurg::cli::plot {

/// An 8-bit RGB colour.
struct Colour {
  std::uint8_t r = 0, g = 0, b = 0;
};
inline constexpr Colour kBlack{0, 0, 0}, kGrey{150, 150, 150}, kRed{220, 40, 40},
    kBlue{30, 90, 200}, kGreen{60, 160, 60}, kOrange{255, 140, 0}, kYellow{230, 170, 0};

/// One curve: the points (x[i], y[i]); a non-finite coordinate breaks the line there.
struct Series {
  std::string name;  ///< its legend entry
  Colour colour;
  std::vector<double> x, y;
};

/// `y` over its index 0, 1, ..., n-1 (e.g. frames).
[[nodiscard]] Series indexed_series(std::string name, Colour colour, std::vector<double> y);

/// Curves in one frame with ticks, a grid, axis labels and a legend.
struct LineChart {
  std::string title{}, x_label{}, y_label{};
  std::vector<Series> series{};
  bool equal_aspect = false;  ///< a unit is as long on both axes (trajectories in a plane)
  bool flip_y = false;        ///< y grows downwards (image coordinates)
  int width = 720;            ///< px
  int height = 480;           ///< px
};
[[nodiscard]] cv::Mat line_chart(const LineChart& chart);

/// Horizontal bars: one row per label, one bar per series in each row, values from 0.
struct BarChart {
  std::string title{};
  std::vector<std::string> series_names{};  ///< the legend
  std::vector<Colour> series_colours{};     ///< one per series
  std::vector<std::string> row_labels{};
  std::vector<std::vector<double>> values{};  ///< [row][series]; NaN: no bar
  std::string unit{};                         ///< appended to the tick labels, e.g. "%"
  bool print_last_value = true;               ///< the last series' value beside its bar
  int width = 980;                            ///< px; the height follows from the rows
  int label_width = 290;                      ///< px left of the bars for the row labels
  int row_height = 26;                        ///< px
};
[[nodiscard]] cv::Mat bar_chart(const BarChart& chart);

/// A curve in 3D (drawn over a point cloud, with a legend entry).
struct Series3d {
  std::string name;
  Colour colour;
  std::vector<Eigen::Vector3d> points;
};

/// A point cloud in a 3D box seen obliquely (PLplot's plw3d/plpoin3), each point coloured by its
/// z on a dark-blue-to-yellow scale with a colour bar, curves drawn over it.
struct Scatter3d {
  std::string title{}, x_label{}, y_label{}, z_label{};
  std::vector<Eigen::Vector3d> points{};
  std::string colour_label{};     ///< the colour bar's title, e.g. "depth z [mm]"
  std::vector<Series3d> lines{};  ///< curves over the points
  /// camera coordinates (x right, y down in the image, z along the view): drawn turned 180°
  /// about x, so the box is seen from the camera's side with the near surface on top (a turn,
  /// not a mirror); tick labels keep the camera's coordinates
  bool camera_frame = false;
  double altitude_deg = 35.0;  ///< elevation of the viewpoint above the xy plane
  double azimuth_deg = -35.0;  ///< PLplot's azimuth of the viewpoint
  int width = 720;             ///< px
  int height = 480;            ///< px
};
[[nodiscard]] cv::Mat scatter_3d(const Scatter3d& chart);

/// A grid of labelled cells, each shaded from white towards its colour by `shade` in [0, 1] and
/// showing its text (e.g. a confusion matrix: counts, row-normalised shares).
struct HeatMap {
  std::string title{}, subtitle{}, caption{};  ///< caption: a line below the grid
  std::vector<std::string> row_labels{}, column_labels{};
  Eigen::MatrixXd shade{};                       ///< rows × columns, [0, 1]
  std::vector<std::vector<std::string>> text{};  ///< [row][column]
  std::vector<std::vector<Colour>> colour{};     ///< [row][column], the colour at shade 1
  int cell = 90;                                 ///< px, a cell's side
  int label_width = 190;                         ///< px left of the grid for the row labels
};
/// The picture is (70 + rows·cell + 150) px high and wide enough for the grid and the texts.
[[nodiscard]] cv::Mat heat_map(const HeatMap& map);

}  // namespace onlinesurg::cli::plot
