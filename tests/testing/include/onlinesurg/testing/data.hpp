#pragma once
/// Where tests and benchmarks find their data: the repository's data/ (small embedded defaults)
/// and the optional shared real data (Middlebury, meshes), which they skip without.
#include <cstdlib>
#include <filesystem>

namespace onlinesurg::testing {

/// The repository's data/ folder (compiled in by onlinesurg_testing).
inline std::filesystem::path data_dir() { return ONLINESURG_DATA_DIR; }

/// The shared real data: $ONLINESURG_SHARED_DATA_DIR when set, else the configured
/// ONLINESURG_SHARED_DATA_DIR (CMake cache). May not exist.
inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("ONLINESURG_SHARED_DATA_DIR"); env != nullptr && *env != 0)
    return env;
  return ONLINESURG_SHARED_DATA_DIR;
}

}  // namespace onlinesurg::testing
