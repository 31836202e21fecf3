// libFuzzer entry point for the live IMU parsers: the input, cut into chunks by its first byte, goes through the
// Xsens MT framing and MTData2 decoder, and line by line through the IMU CSV parser. Built only with a compiler
// that supports -fsanitize=fuzzer (tests/CMakeLists.txt); run: build-fuzz/tests/xsens_mt_fuzz -max_total_time=60.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "vinav/sensors/imu_csv_line.h"
#include "vinav/sensors/live/xsens_mt.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vinav;
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  live::XsensFrameParser parser;
  for (std::size_t pos = 1; pos < size; pos += chunk) {
    parser.push(data + pos, std::min(chunk, size - pos));
    while (auto m = parser.next()) {
      if (m->size > live::xsens::kMaxPayload) std::abort();
      live::XsensMtData2 d;
      std::string error;
      if (!live::decode_mtdata2(m->data, m->size, &d, &error) && error.rfind("MTData2 item ", 0) != 0) std::abort();
    }
    if (parser.buffered() > live::xsens::kMaxPayload + 8 + chunk) std::abort();
  }
  ImuCsvLineParser csv("fuzz");
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  int line_no = 0;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    try {
      if (auto s = csv.parse(text.substr(start, end - start), ++line_no))
        if (!s->gyro.allFinite() || !s->accel.allFinite()) std::abort();
    } catch (const InputError&) {
    }
    start = end + 1;
  }
  return 0;
}
