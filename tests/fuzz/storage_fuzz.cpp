// cv::FileStorage text in all three formats through io::parse_storage (format sniffed from the
// first byte, so the YAML, JSON and XML seeds stay what they are), then every top-level key read
// as a matrix and as an int.
#include "fuzz_common.hpp"
#include "onlinesurg/io/yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const std::string text(fuzz::text(data, size));
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  const char c = first == std::string::npos ? ' ' : text[first];
  const io::StorageFormat format = c == '<'   ? io::StorageFormat::kXml
                                   : c == '{' ? io::StorageFormat::kJson
                                              : io::StorageFormat::kYaml;
  fuzz::expect_only_input_errors([&] {
    const cv::FileStorage fs = io::parse_storage(text, format, "fuzz");
    for (const std::string& key : fs.root().keys()) {
      fuzz::expect_only_input_errors([&] { (void)io::read_matrix(fs, key, 0, 0, "fuzz"); });
      fuzz::expect_only_input_errors([&] { (void)io::read_int(fs, key, "fuzz"); });
    }
  });
  return 0;
}
