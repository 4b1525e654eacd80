#pragma once
// 8-bit grey PNG files without a compressor: the pixels go into the zlib
// stream as stored (uncompressed) deflate blocks, each row with filter 0, so
// no zlib or image codec is needed (the static i686 image has neither) and
// every browser shows the result. About width * height + 6 bytes per 64 KiB
// more than the PGM: a 752x480 frame is 361 kB either way. For the
// surveyor's report (firmware/tools/survey_report.hpp).
#include <cstdint>
#include <string>

#include "payload/catalog/capture.hpp"

namespace payload::catalog {

// The whole file's bytes; empty when the view has no pixels.
std::string encode_grey_png(const GreyImageView& image);

}  // namespace payload::catalog
