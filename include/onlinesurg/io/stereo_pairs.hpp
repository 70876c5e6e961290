#pragma once
/// The folder layout of a batch of stereo pairs, as `onlinesurg stereo --pairs` and the replay
/// stereo camera read it: sub-folders holding left.* and right.* (and optional gt.*,
/// gt_scale.txt), or files <name>_left.* / <name>_right.* (and optional <name>_gt.*,
/// <name>_gt_scale.txt) directly in the folder. Image extensions: kImageExtensions.
#include <filesystem>
#include <string>
#include <vector>

namespace onlinesurg::io {

/// The image extensions a pair's files may have, in the order they are looked for.
inline constexpr const char* kImageExtensions[] = {".png",  ".ppm", ".pgm", ".tif",
                                                   ".tiff", ".jpg", ".bmp"};

/// dir/stem with the first of kImageExtensions that exists; empty when none does.
[[nodiscard]] std::filesystem::path find_image_with_stem(const std::filesystem::path& dir,
                                                         const std::string& stem);

/// One pair's files.
struct StereoPairFiles {
  std::string name;  ///< the sub-folder's name or the <name> of <name>_left.*
  std::filesystem::path left;
  std::filesystem::path right;
  std::filesystem::path gt;        ///< empty when the pair has no ground truth image
  std::filesystem::path gt_scale;  ///< where gt_scale.txt would be (it may not exist)
};

/// The pairs of `folder`, sorted by name (a left without its right is skipped). Throws
/// InputError naming the folder when it is missing or holds no pair.
[[nodiscard]] std::vector<StereoPairFiles> discover_stereo_pairs(
    const std::filesystem::path& folder);

}  // namespace onlinesurg::io
