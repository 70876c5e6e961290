#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "onlinesurg/control/path.hpp"
#include "onlinesurg/io/image.hpp"
#include "plot.hpp"

namespace onlinesurg::cli {
namespace {

std::string base64(const std::vector<unsigned char>& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    if (n > 1) v |= static_cast<std::uint32_t>(bytes[i + 1]) << 8;
    if (n > 2) v |= bytes[i + 2];
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

/// `picture` (8-bit) as an <img> with a PNG data URI.
std::string image_tag(const cv::Mat& picture, const std::string& alt) {
  std::vector<unsigned char> png;
  cv::imencode(".png", picture, png);
  return "<img alt=\"" + alt + "\" src=\"data:image/png;base64," + base64(png) + "\">";
}

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string number(double value, const char* format = "%.4g") {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string steps_table(const nlohmann::json& summary) {
  std::ostringstream html;
  html << "<table><tr><th>#</th><th>step</th><th>outcome</th><th>start [s]</th><th>duration "
          "[s]</th><th>wall [s]</th><th>error vs. truth</th></tr>\n";
  for (const nlohmann::json& step : summary["steps"]) {
    const std::string outcome = step["outcome"].get<std::string>();
    html << "<tr class=\"" << escape(outcome) << "\"><td>" << step["number"].get<int>()
         << "</td><td>" << escape(step["name"].get<std::string>()) << "</td><td>" << escape(outcome)
         << "</td><td>" << number(step["start_s"].get<double>(), "%.2f") << "</td><td>"
         << number(step["seconds"].get<double>(), "%.2f") << "</td><td>"
         << number(step["wall_seconds"].get<double>(), "%.3f") << "</td><td>"
         << (step["error_unit"].get<std::string>().empty()
                 ? std::string("–")
                 : number(step["error"].get<double>()) + " " +
                       escape(step["error_unit"].get<std::string>()))
         << "</td></tr>\n";
  }
  html << "</table>\n";
  return html.str();
}

/// The states over the program's clock as an inline SVG: one coloured band per visited state,
/// the events that ended them as ticks below.
std::string state_timeline_svg(const program::SimulatedDissectionRun& run) {
  const double end = std::max(run.simulated_seconds, 1e-3);
  constexpr int kWidth = 960, kBand = 34, kLeft = 20;
  const auto x_of = [&](double t) {
    return kLeft + (kWidth - 2 * kLeft) * std::clamp(t / end, 0.0, 1.0);
  };
  static const char* kPalette[] = {"#4e79a7", "#f28e2b", "#59a14f", "#b07aa1", "#edc948",
                                   "#76b7b2", "#ff9da7", "#9c755f", "#bab0ac", "#e15759"};
  std::map<std::string, const char*> colour_of;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"120\" "
      << "role=\"img\" aria-label=\"state timeline\">\n";
  for (std::size_t i = 0; i < run.log.size(); ++i) {
    const program::Transition& t = run.log[i];
    const double until = i + 1 < run.log.size() ? run.log[i + 1].time_s : end;
    if (!colour_of.contains(t.to))
      colour_of[t.to] = t.to == "safe" ? "#e15759" : kPalette[colour_of.size() % 9];
    const double x0 = x_of(t.time_s), x1 = std::max(x_of(until), x0 + 2.0);
    svg << "<rect x=\"" << x0 << "\" y=\"10\" width=\"" << x1 - x0 << "\" height=\"" << kBand
        << "\" fill=\"" << colour_of[t.to] << "\"><title>" << escape(t.to) << ": "
        << number(t.time_s, "%.2f") << " – " << number(until, "%.2f") << " s</title></rect>\n";
    if (x1 - x0 > 60)
      svg << "<text x=\"" << x0 + 4 << "\" y=\"32\" fill=\"white\" font-size=\"12\">"
          << escape(t.to) << "</text>\n";
    svg << "<line x1=\"" << x0 << "\" x2=\"" << x0 << "\" y1=\"46\" y2=\"56\" stroke=\"black\"/>\n";
  }
  for (int k = 0; k <= 10; ++k) {
    const double t = end * k / 10.0;
    svg << "<text x=\"" << x_of(t) << "\" y=\"74\" font-size=\"11\" text-anchor=\"middle\">"
        << number(t, "%.1f") << "</text>\n";
  }
  svg << "<text x=\"" << kWidth / 2 << "\" y=\"92\" font-size=\"12\" text-anchor=\"middle\">"
      << "program clock [s]</text>\n</svg>\n";
  return svg.str();
}

std::string transitions_table(const program::SimulatedDissectionRun& run) {
  std::ostringstream html;
  html << "<details><summary>" << run.log.size()
       << " transitions</summary><table><tr><th>time [s]</th><th>from</th><th>to</th><th>event"
          "</th></tr>\n";
  for (const program::Transition& t : run.log)
    html << "<tr><td>" << number(t.time_s, "%.3f") << "</td><td>" << escape(t.from) << "</td><td>"
         << escape(t.to) << "</td><td>" << escape(std::string(program::to_string(t.event)))
         << "</td></tr>\n";
  html << "</table></details>\n";
  return html.str();
}

std::string follow_section(const program::GuidedDissectionResult& r) {
  if (r.follow.empty()) return "<p>Step 2 did not run (no laparoscope arm).</p>\n";
  std::vector<double> centre, tip;
  for (const program::FollowSample& s : r.follow) {
    centre.push_back(s.centre_error_px);
    tip.push_back(s.tip_error_px);  // NaN (not tracked) breaks the line
  }
  const cv::Mat chart = plot::line_chart(
      {.title = "laparoscope following: the instrument tip in the image",
       .x_label = "laparoscope frame",
       .y_label = "[px]",
       .series = {plot::indexed_series("true tip to image centre", plot::kBlue, centre),
                  plot::indexed_series("tracked tip error", plot::kOrange, tip)},
       .width = 720,
       .height = 320});
  std::string html = "<p>" + std::to_string(r.follow.size()) + " ray-traced laparoscope frames, " +
                     std::to_string(r.follow_tracked_frames) +
                     " trusted by the hybrid tracker; tracked tip error " +
                     number(r.follow_tip_rms_px, "%.2f") + " px RMS (" +
                     number(r.follow_tip_max_px, "%.2f") +
                     " px max) against the renderer's tip; centring error after the last frame " +
                     number(r.follow_final_centre_px, "%.2f") + " px; rendering " +
                     number(r.follow_render_seconds, "%.2f") + " s, tracking " +
                     number(r.follow_track_seconds, "%.3f") + " s wall.</p>\n";
  if (!r.follow_overlay.empty())
    html += image_tag(r.follow_overlay,
                      "tracked instrument: prediction blue, tracked yellow, true tip green") +
            "\n<p>The last trusted frame (undistorted): kinematic prediction in blue, the "
            "tracked shaft and tip in yellow, the renderer's true tip as a green cross.</p>\n";
  return html + image_tag(chart, "centring error over frames") + "\n";
}

std::string servo_section(const program::GuidedDissectionResult& r) {
  if (r.servo_error_px.empty()) return "<p>Step 3 did not run.</p>\n";
  const cv::Mat chart =
      plot::line_chart({.title = "visual servoing: image error of the instrument tip",
                        .x_label = "vision frame",
                        .y_label = "max image error over both views [px]",
                        .series = {plot::indexed_series("error", plot::kBlue, r.servo_error_px)},
                        .width = 720,
                        .height = 360});
  return "<p>" + std::to_string(r.servo_frames) + " frames, final error " +
         number(r.servo_final_error_px) + " px, tip to incision point " +
         number(r.servo_final_error_mm) + " mm.</p>\n" + image_tag(chart, "servo convergence") +
         "\n";
}

/// Step 4's tissue surface as a point cloud (the triangulated disparity) coloured by depth, seen
/// obliquely from the camera's side, the extracted structure's centre line over it.
std::string point_cloud_view(const program::GuidedDissectionResult& r, int stride) {
  if (r.depth_points.empty()) return "<p>No point of the disparity could be triangulated.</p>\n";
  plot::Scatter3d chart{.title = "tissue surface from the micro stereo camera",
                        .x_label = "x [mm]",
                        .y_label = "y [mm]",
                        .z_label = "z [mm]",
                        .points = r.depth_points,
                        .colour_label = "depth z [mm]",
                        .camera_frame = true,
                        .width = 900,
                        .height = 560};
  if (!r.extracted_points_cam.empty())
    chart.lines.push_back({"extracted structure", plot::kRed, r.extracted_points_cam});
  return image_tag(plot::scatter_3d(chart), "tissue point cloud") + "\n<p>" +
         std::to_string(r.depth_points.size()) +
         " tissue points: the disparity triangulated (z = f&middot;b/d) at " +
         (stride == 1 ? std::string("every pixel")
                      : "one pixel of every " + std::to_string(stride) + " &times; " +
                            std::to_string(stride)) +
         ", in the left micro camera's frame (x right, y down in its image, z along "
         "its view; the camera looks down on the surface from above), coloured by depth" +
         (r.extracted_points_cam.empty()
              ? std::string()
              : ", the triangulated centre line of the extracted structure in red") +
         ".</p>\n";
}

std::string depth_section(const program::GuidedDissectionResult& r, int point_cloud_stride) {
  if (!r.depth_ran) return "<p>Step 4 did not run (no projection pattern).</p>\n";
  double lo = 0.0, hi = 0.0;  // one colour range: the truth's finite range
  cv::minMaxLoc(r.depth_truth, &lo, &hi, nullptr, nullptr, r.depth_truth == r.depth_truth);
  const auto shown = [](const cv::Mat& picture) {  // the NanEye's 250 px, shown at twice its size
    cv::Mat big;
    cv::resize(picture, big, {}, 2.0, 2.0, cv::INTER_NEAREST);
    return big;
  };
  std::string structure;
  if (!r.extracted_px.empty() && !r.depth_rectified_left.empty()) {
    cv::Mat overlay;
    cv::cvtColor(r.depth_rectified_left, overlay, cv::COLOR_GRAY2BGR);
    overlay = shown(overlay);
    std::vector<cv::Point> line;  // pixel centres at twice the size, 1/16 px (shift 4)
    for (const Eigen::Vector2d& p : r.extracted_px)
      line.emplace_back(static_cast<int>(std::lround((2 * p.x() + 0.5) * 16)),
                        static_cast<int>(std::lround((2 * p.y() + 0.5) * 16)));
    cv::polylines(overlay, line, false, cv::Scalar(0, 220, 0), 1, cv::LINE_AA, 4);
    structure =
        image_tag(overlay, "extracted structure to cut (green) on the rectified left image");
  }
  const std::string extraction =
      r.extraction_status == control::StructureStatus::kOk
          ? "<p>The structure to cut, extracted from the rectified left image (green) and "
            "triangulated with this disparity: " +
                number(r.extraction_rms_mm, "%.4f") + " mm RMS (" +
                number(r.extraction_max_mm, "%.4f") +
                " mm max) from the marking's true curve in the fitted cut plane; the true curve "
                "lies " +
                number(r.plane_rms_mm, "%.3f") + " mm RMS (" + number(r.plane_max_mm, "%.3f") +
                " mm max) off that plane.</p>\n"
          : "<p>No structure to cut: " + r.extraction_message + "</p>\n";
  return "<p>Census + belief propagation with the pattern's ground-control points, scored on the "
         "simulator's exact disparity: bad &gt; 1 px " +
         number(r.depth_metrics.bad_percent, "%.2f") + " %, RMS " +
         number(r.depth_metrics.rms, "%.3f") + " px over " +
         std::to_string(r.depth_metrics.evaluated) + " pixels.</p>\n<div class=\"row\">" +
         image_tag(shown(r.depth_left), "micro camera, left image") +
         image_tag(io::colorize_with_legend(r.depth_disparity, "disparity [px]", lo, hi),
                   "estimated disparity") +
         image_tag(io::colorize_with_legend(r.depth_truth, "true disparity [px]", lo, hi),
                   "true disparity") +
         structure + "</div>\n" + extraction + point_cloud_view(r, point_cloud_stride);
}

std::string cut_section(const program::SimulatedDissectionRun& run,
                        const program::SimulatedDissectionOptions& options) {
  const program::GuidedDissectionResult& r = run.result;
  if (r.cut_trace.empty()) return "<p>Step 5 did not run.</p>\n";
  plot::Series planned{r.path_extracted ? "true curve" : "planned path", plot::kGrey, {}, {}};
  plot::Series extracted{"extracted path", plot::kGreen, {}, {}};
  if (r.path_extracted) {
    const auto add = [](plot::Series& series, const std::vector<Eigen::Vector2d>& points) {
      for (const Eigen::Vector2d& p : points) {
        series.x.push_back(p.x());
        series.y.push_back(p.y());
      }
    };
    add(planned, r.true_path_mm);
    add(extracted, r.extracted_path_mm);
  } else {
    const control::PlanarPath path = program::make_planned_path(options.program);
    for (int i = 0; i <= 240; ++i) {
      const control::PathPoint p = path.evaluate(path.length() * i / 240.0);
      planned.x.push_back(p.position.x());
      planned.y.push_back(p.position.y());
    }
  }
  plot::Series blade{"blade", plot::kRed, {}, {}}, deviation{"deviation", plot::kRed, {}, {}},
      force{"force", plot::kBlue, {}, {}};
  for (const program::CutTraceSample& s : r.cut_trace) {
    blade.x.push_back(s.blade.x());
    blade.y.push_back(s.blade.y());
    deviation.x.push_back(s.time_s);
    deviation.y.push_back(s.lateral_error);
    force.x.push_back(s.time_s);
    force.y.push_back(s.force);
  }
  const cv::Mat plane =
      plot::line_chart({.title = "the cut in its plane",
                        .x_label = "x [mm]",
                        .y_label = "y [mm]",
                        .series = r.path_extracted ? std::vector{planned, extracted, blade}
                                                   : std::vector{planned, blade},
                        .equal_aspect = true,
                        .width = 720,
                        .height = 360});
  const cv::Mat error = plot::line_chart({.title = "deviation from the true path",
                                          .x_label = "program clock [s]",
                                          .y_label = "signed lateral error [mm]",
                                          .series = {deviation},
                                          .width = 720,
                                          .height = 300});
  const cv::Mat forces = plot::line_chart({.title = "virtual-fixture force sent to the master",
                                           .x_label = "program clock [s]",
                                           .y_label = "|f| [N]",
                                           .series = {force},
                                           .width = 720,
                                           .height = 300});
  return "<p>Deviation " + number(r.cut_rms_mm) + " mm RMS, " + number(r.cut_max_mm) +
         " mm max over " + number(r.cut_length_mm, "%.1f") +
         " mm of the planned path; largest "
         "force " +
         number(r.cut_max_force, "%.2f") + " N; " + std::to_string(r.cut_steps) +
         " haptic steps, " + std::to_string(r.vision_frames) +
         " vision frames. The blade is a planar kinematic model of the cut plane in this "
         "version, so the deviation is the guide's, not the arm's.</p>\n" +
         image_tag(plane, "cut in its plane") + "\n" + image_tag(error, "cut deviation") + "\n" +
         image_tag(forces, "fixture force") + "\n";
}

constexpr const char* kStyle =
    "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
    "text-align:left}tr.failed td{background:#fdd}tr.skipped td,tr.not_reached td{color:#888}"
    "img{max-width:100%;margin:4px 0}.row img{max-width:32%;vertical-align:top}"
    "h2{border-bottom:1px solid #ddd;margin-top:1.6em}</style>\n";

constexpr const char* kLoadCounter =
    "<script>window.addEventListener('load',function(){var n=0;for(var i of document.images)"
    "if(i.complete&&i.naturalWidth>0)n++;document.body.setAttribute('data-images-loaded',n);"
    "});</script>\n";

}  // namespace

std::string dissection_report_html(const program::SimulatedDissectionRun& run,
                                   const program::SimulatedDissectionOptions& options,
                                   const std::string& title) {
  const nlohmann::json summary = program::to_json(run);
  const program::GuidedDissectionResult& r = run.result;
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Guided "
          "dissection report</title>\n"
       << kStyle << "</head><body>\n<h1>Guided dissection</h1>\n<p>" << escape(title)
       << "</p>\n<p>Final state <b>" << escape(run.final_state) << "</b> after "
       << number(run.simulated_seconds, "%.2f") << " s on the program clock ("
       << number(run.wall_seconds, "%.2f")
       << " s wall); every command finite: " << (r.commands_finite ? "yes" : "<b>no</b>")
       << ".</p>\n"
       << "<h2>Steps</h2>\n"
       << steps_table(summary) << "<h2>State timeline</h2>\n"
       << state_timeline_svg(run) << transitions_table(run)
       << "<h2>1. Command gesture</h2>\n<p>Recognised <b>"
       << escape(summary["gesture"]["gesture"].get<std::string>()) << "</b> ("
       << escape(summary["gesture"]["status"].get<std::string>())
       << "), log-likelihood ratio against the manipulation model "
       << number(r.gesture.log_likelihood_ratio.value_or(0.0), "%.2f") << " (threshold "
       << number(r.gesture.ratio_threshold, "%.2f") << ").</p>\n"
       << "<h2>2. Laparoscope following</h2>\n"
       << follow_section(r) << "<h2>3. Visual servoing to the incision point</h2>\n"
       << servo_section(r) << "<h2>4. Tissue surface from the micro stereo camera</h2>\n"
       << depth_section(r, options.program.point_cloud_stride)
       << "<h2>5. Guided cut with virtual fixtures</h2>\n"
       << cut_section(run, options) << kLoadCounter << "</body></html>\n";
  return html.str();
}

}  // namespace onlinesurg::cli
