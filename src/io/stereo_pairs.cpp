#include "onlinesurg/io/stereo_pairs.hpp"

#include <algorithm>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::io {
namespace fs = std::filesystem;

fs::path find_image_with_stem(const fs::path& dir, const std::string& stem) {
  for (const char* ext : kImageExtensions) {
    const fs::path p = dir / (stem + ext);
    std::error_code ec;
    if (fs::exists(p, ec)) return p;
  }
  return {};
}

std::vector<StereoPairFiles> discover_stereo_pairs(const fs::path& folder) {
  std::vector<StereoPairFiles> pairs;
  std::error_code ec;
  for (const auto& entry : list_folder(folder)) {
    if (entry.is_directory(ec)) {
      const fs::path& sub = entry.path();
      StereoPairFiles p{sub.filename().string(), find_image_with_stem(sub, "left"),
                        find_image_with_stem(sub, "right"), find_image_with_stem(sub, "gt"),
                        sub / "gt_scale.txt"};
      if (!p.left.empty() && !p.right.empty()) pairs.push_back(std::move(p));
      continue;
    }
    const std::string stem = entry.path().stem().string();
    if (stem.size() > 5 && stem.ends_with("_left")) {
      const std::string name = stem.substr(0, stem.size() - 5);
      StereoPairFiles p{name, entry.path(), find_image_with_stem(folder, name + "_right"),
                        find_image_with_stem(folder, name + "_gt"),
                        folder / (name + "_gt_scale.txt")};
      if (!p.right.empty()) pairs.push_back(std::move(p));
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const StereoPairFiles& x, const StereoPairFiles& y) { return x.name < y.name; });
  if (pairs.empty()) {
    throw InputError(
        folder.string(),
        "no stereo pairs (name_left.png + name_right.png, or sub-folders with left.* and right.*)");
  }
  return pairs;
}

}  // namespace onlinesurg::io
