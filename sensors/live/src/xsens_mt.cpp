// Xsens MT message framing (preamble search, extended length, checksum, resync) and MTData2 item decoding.
#include "vinav/sensors/live/xsens_mt.h"

#include <cmath>
#include <cstring>

namespace vinav::live {

namespace {

constexpr std::size_t kHeader = 4;  // preamble, BID, MID, LEN

std::uint32_t be_u32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

double be_real(const std::uint8_t* p, bool is_double) {
  if (is_double) {
    const std::uint64_t bits = (std::uint64_t{be_u32(p)} << 32) | be_u32(p + 4);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  const std::uint32_t bits = be_u32(p);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void put_be(std::vector<std::uint8_t>* out, std::uint64_t bits, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

void put_real(std::vector<std::uint8_t>* out, double v, bool is_double) {
  if (is_double) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    put_be(out, bits, 8);
  } else {
    const float f = static_cast<float>(v);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    put_be(out, bits, 4);
  }
}

std::string hex16(std::uint16_t v) {
  static const char* kDigits = "0123456789ABCDEF";
  std::string s = "0x";
  for (int i = 3; i >= 0; --i) s += kDigits[(v >> (4 * i)) & 0xF];
  return s;
}

}  // namespace

XsensFrameParser::XsensFrameParser() { buffer_.reserve(2 * (xsens::kMaxPayload + 8)); }

void XsensFrameParser::push(const std::uint8_t* bytes, std::size_t n) {
  if (head_ > 0 && head_ >= buffer_.size() / 2) {  // compact: the consumed front is at least half the buffer
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes, bytes + n);
}

std::optional<XsensMessage> XsensFrameParser::next() {
  while (true) {
    // Search for a preamble followed by the MT bus id.
    while (head_ < buffer_.size() && buffer_[head_] != xsens::kPreamble) {
      ++head_;
      ++stats_.bytes_skipped;
    }
    const std::size_t avail = buffer_.size() - head_;
    if (avail < 2) return std::nullopt;
    const std::uint8_t* m = buffer_.data() + head_;
    if (m[1] != xsens::kBusId) {
      ++head_;
      ++stats_.bytes_skipped;
      continue;
    }
    if (avail < kHeader) return std::nullopt;
    std::size_t length = m[3], header = kHeader;
    if (m[3] == 0xFF) {
      if (avail < kHeader + 2) return std::nullopt;
      length = (std::size_t{m[4]} << 8) | m[5];
      header += 2;
      if (length > xsens::kMaxPayload) {
        ++stats_.oversize;
        ++head_;
        ++stats_.bytes_skipped;
        continue;
      }
    }
    const std::size_t total = header + length + 1;
    if (avail < total) return std::nullopt;
    std::uint8_t sum = 0;
    for (std::size_t i = 1; i < total; ++i) sum = static_cast<std::uint8_t>(sum + m[i]);
    if (sum != 0) {
      ++stats_.checksum_errors;
      ++head_;  // resync right after this preamble: the message may have been truncated by the next one
      ++stats_.bytes_skipped;
      continue;
    }
    XsensMessage msg;
    msg.bus_id = m[1];
    msg.message_id = m[2];
    msg.data = m + header;
    msg.size = length;
    head_ += total;
    ++stats_.messages;
    return msg;
  }
}

bool decode_mtdata2(const std::uint8_t* data, std::size_t size, XsensMtData2* out, std::string* error) {
  *out = XsensMtData2{};
  std::size_t pos = 0;
  int index = 0;
  auto fail = [&](const std::string& what) {
    if (error) *error = "MTData2 item " + std::to_string(index) + " at byte " + std::to_string(pos) + ": " + what;
    return false;
  };
  while (pos < size) {
    if (size - pos < 3) return fail("truncated item header (" + std::to_string(size - pos) + " bytes left)");
    const std::uint16_t xdi = static_cast<std::uint16_t>((data[pos] << 8) | data[pos + 1]);
    const std::size_t item = data[pos + 2];
    const std::uint8_t* v = data + pos + 3;
    if (size - pos - 3 < item)
      return fail("identifier " + hex16(xdi) + " claims " + std::to_string(item) + " bytes, " +
                  std::to_string(size - pos - 3) + " left");
    const std::uint16_t type = xdi & 0xFFF0;
    const int precision = xdi & 0x3;
    auto reals = [&](int count, double* dst) {
      if (precision == 1 || precision == 2) {
        ++out->unsupported_items;
        return true;  // fixed point: skipped, counted
      }
      const bool is_double = precision == 3;
      const std::size_t want = static_cast<std::size_t>(count) * (is_double ? 8 : 4);
      if (item != want)
        return fail("identifier " + hex16(xdi) + " has " + std::to_string(item) + " bytes, expected " +
                    std::to_string(want));
      for (int k = 0; k < count; ++k) {
        dst[k] = be_real(v + k * (is_double ? 8 : 4), is_double);
        if (!std::isfinite(dst[k])) return fail("identifier " + hex16(xdi) + " holds a non-finite value");
      }
      return true;
    };
    double r[4];
    switch (type) {
      case xsens::kPacketCounter:
        if (item != 2) return fail("packet counter has " + std::to_string(item) + " bytes, expected 2");
        out->packet_counter = static_cast<std::uint16_t>((v[0] << 8) | v[1]);
        break;
      case xsens::kSampleTimeFine:
        if (item != 4) return fail("sample time fine has " + std::to_string(item) + " bytes, expected 4");
        out->sample_time_fine = be_u32(v);
        break;
      case xsens::kAcceleration:
      case xsens::kDeltaV:
      case xsens::kRateOfTurn: {
        const int unsupported = out->unsupported_items;
        if (!reals(3, r)) return false;
        if (out->unsupported_items != unsupported) break;
        const Vec3 x(r[0], r[1], r[2]);
        (type == xsens::kAcceleration ? out->acceleration : type == xsens::kDeltaV ? out->delta_v : out->rate_of_turn) = x;
        break;
      }
      case xsens::kDeltaQ: {
        const int unsupported = out->unsupported_items;
        if (!reals(4, r)) return false;
        if (out->unsupported_items != unsupported) break;
        const Quat q(r[0], r[1], r[2], r[3]);
        if (std::abs(q.norm() - 1.0) > 1e-3)
          return fail("delta-q is not a unit quaternion (norm " + std::to_string(q.norm()) + ")");
        out->delta_q = q.normalized();
        break;
      }
      default:
        ++out->unknown_items;
        break;
    }
    pos += 3 + item;
    ++index;
  }
  return true;
}

std::vector<std::uint8_t> encode_xsens_message(std::uint8_t message_id, const std::vector<std::uint8_t>& data,
                                               std::uint8_t bus_id) {
  std::vector<std::uint8_t> out{xsens::kPreamble, bus_id, message_id};
  if (data.size() < 0xFF) {
    out.push_back(static_cast<std::uint8_t>(data.size()));
  } else {
    out.push_back(0xFF);
    put_be(&out, data.size(), 2);
  }
  out.insert(out.end(), data.begin(), data.end());
  std::uint8_t sum = 0;
  for (std::size_t i = 1; i < out.size(); ++i) sum = static_cast<std::uint8_t>(sum + out[i]);
  out.push_back(static_cast<std::uint8_t>(-sum));
  return out;
}

std::vector<std::uint8_t> encode_mtdata2(const XsensMtData2& f, bool double_precision) {
  std::vector<std::uint8_t> out;
  const int precision = double_precision ? 3 : 0;
  const int real_bytes = double_precision ? 8 : 4;
  auto header = [&](std::uint16_t xdi, int bytes) {
    put_be(&out, xdi, 2);
    out.push_back(static_cast<std::uint8_t>(bytes));
  };
  if (f.packet_counter) {
    header(xsens::kPacketCounter, 2);
    put_be(&out, *f.packet_counter, 2);
  }
  if (f.sample_time_fine) {
    header(xsens::kSampleTimeFine, 4);
    put_be(&out, *f.sample_time_fine, 4);
  }
  auto vec = [&](std::uint16_t type, const std::optional<Vec3>& x) {
    if (!x) return;
    header(static_cast<std::uint16_t>(type | precision), 3 * real_bytes);
    for (int k = 0; k < 3; ++k) put_real(&out, (*x)[k], double_precision);
  };
  vec(xsens::kRateOfTurn, f.rate_of_turn);
  vec(xsens::kAcceleration, f.acceleration);
  if (f.delta_q) {
    header(static_cast<std::uint16_t>(xsens::kDeltaQ | precision), 4 * real_bytes);
    const double q[4] = {f.delta_q->w(), f.delta_q->x(), f.delta_q->y(), f.delta_q->z()};
    for (double x : q) put_real(&out, x, double_precision);
  }
  vec(xsens::kDeltaV, f.delta_v);
  return out;
}

}  // namespace vinav::live
