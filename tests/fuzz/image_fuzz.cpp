// Encoded images (io::decode_image: header limits, then OpenCV's decoders), as read by every
// command that takes a PNG/JPEG/TIFF.
#include "fuzz_common.hpp"
#include "onlinesurg/io/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors(
      [&] { (void)io::decode_image(fuzz::text(data, size), "image", io::ImageMode::kGray); });
  return 0;
}
