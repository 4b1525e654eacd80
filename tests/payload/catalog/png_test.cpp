// The report's PNG files: read back by an independent decoder (OpenCV's
// imgcodecs, host only) pixel for pixel, for sizes that need one and
// several stored blocks and a stride wider than the row.
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "payload/catalog/png.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;

TEST_CASE("grey PNG: OpenCV decodes every pixel back", "[catalog][png]") {
  struct Size {
    std::uint32_t w, h, stride;
  };
  for (const Size s : {Size{1, 1, 1}, Size{7, 5, 9}, Size{752, 480, 752}, Size{300, 220, 320}}) {
    INFO(s.w << "x" << s.h << " stride " << s.stride);
    const auto px = catalog_test::make_pixels(s.stride, s.h, s.w + s.h);
    const std::string png = encode_grey_png(GreyImageView{px.data(), s.w, s.h, s.stride});
    REQUIRE(png.size() > 8);
    const std::vector<std::uint8_t> bytes(png.begin(), png.end());
    const cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    REQUIRE(!m.empty());
    CHECK(m.type() == CV_8UC1);
    REQUIRE(m.cols == static_cast<int>(s.w));
    REQUIRE(m.rows == static_cast<int>(s.h));
    std::size_t wrong = 0;
    for (std::uint32_t v = 0; v < s.h; ++v) {
      for (std::uint32_t u = 0; u < s.w; ++u) wrong += m.at<std::uint8_t>(static_cast<int>(v), static_cast<int>(u)) != px[v * s.stride + u];
    }
    CHECK(wrong == 0);
  }
}

TEST_CASE("grey PNG: nothing to encode gives nothing", "[catalog][png]") {
  CHECK(encode_grey_png(GreyImageView{}).empty());
  const std::uint8_t one = 1;
  CHECK(encode_grey_png(GreyImageView{&one, 2, 1, 1}).empty());  // stride below the width
}
