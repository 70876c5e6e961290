#pragma once
/// Readers for the public instrument ground-truth formats users have, all delivering one
/// EndoVisFrame per frame (NaN entries where a frame is not labelled) for `track DIR --gt FILE`:
/// - the EndoVis 2015 robotic instrument pose annotation JSON (Du et al. 2018, the multi-joint
///   labels of the 720×576 Tracking_Robotic sequences): an array of
///   {"filename": ".../img_000060_raw.png", "class": "image",
///    "annotations": [{"class": "LeftClasperPoint" | "RightClasperPoint" | "HeadPoint" |
///                     "ShaftPoint" | "TrackedPoint" | "EndPoint", "id": "tool1", "x", "y"}...]};
/// - a plain per-frame CSV with a header naming its columns: tip_x, tip_y (required), and any of
///   frame (0-based index; default the line number), shaft_end_x, shaft_end_y, rotation, clasper;
/// - the 6-column EndoVis 2015 tracking CSV (read_endovis_csv).
///
/// Thread safety: pure functions.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "onlinesurg/tracking/evaluation.hpp"

namespace onlinesurg::tracking {

/// Largest frame index a ground-truth file may name (a 2-hour PAL video has 180 000 frames).
inline constexpr int kMaxGroundTruthFrame = 10'000'000;

/// Parses the pose annotation JSON for one instrument (`tool`, e.g. "tool1"). The frame index is
/// the last run of digits in the file name, 1-based as the dataset numbers its images (so
/// img_000060_raw.png is frame 59); entries without a file-name number take their array position.
/// Mapping onto the tracker's model: shaft_end = HeadPoint (the shaft–wrist joint); head (the tip)
/// = the midpoint of the two clasper points; rotation = direction HeadPoint → ShaftPoint (rad,
/// towards the trocar, as ShaftState::theta); clasper = the image angle ∠(left, HeadPoint, right).
/// A point missing from a frame leaves the values that need it NaN. Throws InputError naming
/// `source` and the entry/field for anything malformed, a point given twice, a frame index beyond
/// kMaxGroundTruthFrame or a file without a single annotation of `tool`.
[[nodiscard]] std::vector<EndoVisFrame> parse_endovis_pose_json(std::string_view text,
                                                                const std::string& source,
                                                                const std::string& tool = "tool1");
[[nodiscard]] std::vector<EndoVisFrame> read_endovis_pose_json(const std::filesystem::path& path,
                                                               const std::string& tool = "tool1");

/// Parses the plain CSV above. Frames not listed are NaN. Throws InputError naming `source` and the
/// column or line (no header, no tip_x/tip_y, unknown column, bad or repeated frame index).
[[nodiscard]] std::vector<EndoVisFrame> parse_tip_csv(std::string_view text,
                                                      const std::string& source);
[[nodiscard]] std::vector<EndoVisFrame> read_tip_csv(const std::filesystem::path& path);

/// Any of the three by content: a .json file is the pose annotation (for `tool`), a CSV whose
/// header has tip_x the plain CSV, any other CSV the 6-column EndoVis CSV.
[[nodiscard]] std::vector<EndoVisFrame> read_ground_truth(const std::filesystem::path& path,
                                                          const std::string& tool = "tool1");

}  // namespace onlinesurg::tracking
