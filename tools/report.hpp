#pragma once
/// The page a surgeon-engineer looks at after a guided dissection run: one self-contained HTML
/// file (every picture embedded as a PNG data URI, no script or style from elsewhere) with the
/// steps and their errors, the state timeline, the gesture decision, the tracked instrument
/// overlay and the centring error of the laparoscope following, the servo convergence, the
/// micro camera's disparity map next to the simulator's truth, the tissue point cloud (PLplot, 3D)
/// and the cut (planned path, blade, deviation, force). The numbers come from program::to_json, the
/// same object demo.json holds.

#include <string>

#include "onlinesurg/program/simulated_run.hpp"

namespace onlinesurg::cli {

/// The page's HTML. `title` heads it (e.g. the data it ran on). On load, a script sets
/// `data-images-loaded` on <body> to the number of pictures the browser decoded (the Chromium
/// test reads it back).
[[nodiscard]] std::string dissection_report_html(const program::SimulatedDissectionRun& run,
                                                 const program::SimulatedDissectionOptions& options,
                                                 const std::string& title);

}  // namespace onlinesurg::cli
