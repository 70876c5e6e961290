#include "onlinesurg/io/yaml.hpp"

#include <cmath>
#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::io {

cv::FileStorage open_storage(const std::filesystem::path& path) {
  const std::string text = read_file(path);  // existence and readability with our own messages
  cv::FileStorage storage;
  try {
    const std::string ext = path.extension().string();
    const int format = ext == ".json"  ? cv::FileStorage::FORMAT_JSON
                       : ext == ".xml" ? cv::FileStorage::FORMAT_XML
                                       : cv::FileStorage::FORMAT_YAML;
    std::string content = text;
    if (format == cv::FileStorage::FORMAT_YAML && content.rfind("%YAML", 0) != 0)
      content = "%YAML:1.0\n" + content;
    storage.open(content, cv::FileStorage::READ | cv::FileStorage::MEMORY | format);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), std::string("malformed YAML: ") + e.err);
  }
  if (!storage.isOpened()) throw InputError(path.string(), "cannot parse as OpenCV YAML");
  return storage;
}

cv::Mat read_matrix(const cv::FileStorage& storage, const std::string& key, int rows, int cols,
                    const std::string& source) {
  const cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) throw InputError(source, "missing key '" + key + "'");
  cv::Mat matrix;
  try {
    node >> matrix;
  } catch (const cv::Exception& e) {
    throw InputError(source, "key '" + key + "' is not a matrix: " + e.err);
  }
  if (matrix.empty()) throw InputError(source, "key '" + key + "' is not an opencv-matrix");
  if ((rows > 0 && matrix.rows != rows) || (cols > 0 && matrix.cols != cols)) {
    throw InputError(source, "key '" + key + "' is " + std::to_string(matrix.rows) + "x" +
                                 std::to_string(matrix.cols) + ", expected " +
                                 std::to_string(rows) + "x" + std::to_string(cols));
  }
  matrix.convertTo(matrix, CV_64F);
  for (int r = 0; r < matrix.rows; ++r) {
    for (int c = 0; c < matrix.cols; ++c) {
      if (!std::isfinite(matrix.at<double>(r, c))) {
        throw InputError(source, "key '" + key + "' holds a non-finite value at (" +
                                     std::to_string(r) + "," + std::to_string(c) + ")");
      }
    }
  }
  return matrix;
}

int read_int(const cv::FileStorage& storage, const std::string& key, const std::string& source) {
  const cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) throw InputError(source, "missing key '" + key + "'");
  if (!node.isInt()) throw InputError(source, "key '" + key + "' must be an integer");
  return static_cast<int>(node);
}

void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write) {
  cv::FileStorage storage(
      ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  write(storage);
  write_file_atomic(path, storage.releaseAndGetString());
}

}  // namespace onlinesurg::io
