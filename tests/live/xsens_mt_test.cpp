// Xsens MT framing and MTData2 decoding on synthesised byte streams: round trips, chunking, corruption,
// truncation, resynchronisation, random bytes.
#include "vinav/sensors/live/xsens_mt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vinav/sensors/geometry.h"
#include "vinav/sensors/live/xsens_imu.h"

namespace vinav::live {
namespace {

XsensMtData2 sample_packet(int k) {
  XsensMtData2 p;
  p.packet_counter = static_cast<std::uint16_t>(k);
  p.sample_time_fine = static_cast<std::uint32_t>(1000000 + 100 * k);  // 100 Hz in 10 kHz ticks
  p.rate_of_turn = Vec3(0.01 * k, -0.02, 0.3);
  p.acceleration = Vec3(0.1, -0.2 * k, 9.81);
  return p;
}

std::vector<std::uint8_t> message(int k) {
  return encode_xsens_message(xsens::kMidMtData2, encode_mtdata2(sample_packet(k)));
}

/// Pushes the stream in chunks of the given sizes (cycled) and returns the packet counters of every MTData2
/// message that decodes.
std::vector<int> parse_counters(const std::vector<std::uint8_t>& stream, const std::vector<std::size_t>& chunks,
                                XsensParserStats* stats = nullptr) {
  XsensFrameParser parser;
  std::vector<int> counters;
  std::size_t pos = 0, c = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(chunks[c++ % chunks.size()], stream.size() - pos);
    parser.push(stream.data() + pos, n);
    pos += n;
    while (auto m = parser.next()) {
      XsensMtData2 d;
      std::string error;
      if (m->message_id == xsens::kMidMtData2 && decode_mtdata2(m->data, m->size, &d, &error) && d.packet_counter)
        counters.push_back(*d.packet_counter);
    }
  }
  if (stats) *stats = parser.stats();
  return counters;
}

std::vector<int> range(int a, int b) {
  std::vector<int> v;
  for (int i = a; i < b; ++i) v.push_back(i);
  return v;
}

TEST(XsensMt, RoundTripFloat32AndFloat64) {
  for (bool dbl : {false, true}) {
    XsensMtData2 in = sample_packet(7);
    in.delta_q = so3_exp(Vec3(0.001, -0.002, 0.003));
    in.delta_v = Vec3(0.01, 0.02, 0.098);
    const auto bytes = encode_xsens_message(xsens::kMidMtData2, encode_mtdata2(in, dbl));
    XsensFrameParser parser;
    parser.push(bytes.data(), bytes.size());
    auto m = parser.next();
    ASSERT_TRUE(m);
    EXPECT_EQ(m->bus_id, 0xFF);
    EXPECT_EQ(m->message_id, 0x36);
    XsensMtData2 out;
    std::string error;
    ASSERT_TRUE(decode_mtdata2(m->data, m->size, &out, &error)) << error;
    const double tol = dbl ? 1e-15 : 1e-6;
    EXPECT_EQ(*out.packet_counter, 7);
    EXPECT_EQ(*out.sample_time_fine, 1000700u);
    EXPECT_LT((*out.rate_of_turn - *in.rate_of_turn).norm(), tol);
    EXPECT_LT((*out.acceleration - *in.acceleration).norm(), 10 * tol);
    EXPECT_LT(out.delta_q->angularDistance(*in.delta_q), 1e-6);
    EXPECT_LT((*out.delta_v - *in.delta_v).norm(), tol);
    EXPECT_FALSE(parser.next());
  }
}

TEST(XsensMt, KnownBytesOfAHandWrittenMessage) {
  // FA FF 36 | 05 | 10 20 02 12 34 | CS: 0xFF + 0x36 + 0x05 + 0x10 + 0x20 + 0x02 + 0x12 + 0x34 + CS ≡ 0.
  const std::vector<std::uint8_t> bytes{0xFA, 0xFF, 0x36, 0x05, 0x10, 0x20, 0x02, 0x12, 0x34, 0x4E};
  EXPECT_EQ(encode_xsens_message(0x36, {0x10, 0x20, 0x02, 0x12, 0x34}), bytes);
  XsensFrameParser parser;
  parser.push(bytes.data(), bytes.size());
  auto m = parser.next();
  ASSERT_TRUE(m);
  XsensMtData2 d;
  std::string error;
  ASSERT_TRUE(decode_mtdata2(m->data, m->size, &d, &error)) << error;
  EXPECT_EQ(*d.packet_counter, 0x1234);
}

TEST(XsensMt, ExtendedLength) {
  XsensMtData2 p = sample_packet(3);
  std::vector<std::uint8_t> payload = encode_mtdata2(p);
  for (int i = 0; i < 40; ++i) {  // unknown items (temperature, 0x0810) pad the payload past 254 bytes
    const std::vector<std::uint8_t> item{0x08, 0x10, 0x04, 0x41, 0xC8, 0x00, 0x00};
    payload.insert(payload.end(), item.begin(), item.end());
  }
  ASSERT_GT(payload.size(), 254u);
  const auto bytes = encode_xsens_message(xsens::kMidMtData2, payload);
  EXPECT_EQ(bytes[3], 0xFF);
  XsensFrameParser parser;
  parser.push(bytes.data(), bytes.size());
  auto m = parser.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->size, payload.size());
  XsensMtData2 d;
  std::string error;
  ASSERT_TRUE(decode_mtdata2(m->data, m->size, &d, &error)) << error;
  EXPECT_EQ(d.unknown_items, 40);
  EXPECT_EQ(*d.packet_counter, 3);
}

TEST(XsensMt, AnyChunkingGivesTheSameMessages) {
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 50; ++k) {
    const auto m = message(k);
    stream.insert(stream.end(), m.begin(), m.end());
  }
  for (const std::vector<std::size_t>& chunks :
       std::vector<std::vector<std::size_t>>{{1}, {2, 3}, {7}, {64}, {4096}, {1, 50, 3, 17}})
    EXPECT_EQ(parse_counters(stream, chunks), range(0, 50));
}

TEST(XsensMt, CorruptByteLosesOnlyThatMessage) {
  std::vector<std::uint8_t> stream;
  std::vector<std::size_t> start;
  for (int k = 0; k < 30; ++k) {
    const auto m = message(k);
    start.push_back(stream.size());
    stream.insert(stream.end(), m.begin(), m.end());
  }
  stream[start[10] + 12] ^= 0x40;  // one bit flipped inside message 10's payload
  XsensParserStats stats;
  std::vector<int> expected = range(0, 30);
  expected.erase(expected.begin() + 10);
  EXPECT_EQ(parse_counters(stream, {5}, &stats), expected);
  EXPECT_EQ(stats.checksum_errors, 1u);
}

TEST(XsensMt, TruncatedMessageDoesNotSwallowTheNext) {
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 30; ++k) {
    auto m = message(k);
    if (k == 12) m.resize(m.size() / 2);  // the device reset mid-message
    stream.insert(stream.end(), m.begin(), m.end());
  }
  std::vector<int> expected = range(0, 30);
  expected.erase(expected.begin() + 12);
  XsensParserStats stats;
  EXPECT_EQ(parse_counters(stream, {3}, &stats), expected);
  EXPECT_GE(stats.checksum_errors, 1u);
}

TEST(XsensMt, GarbageWithFalsePreamblesBetweenMessages) {
  std::mt19937 rng(5);
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 40; ++k) {
    // Garbage heavy in preamble and bus-id bytes, including a false extended-length header.
    const std::vector<std::uint8_t> junk{0x00, 0xFA, 0x12, 0xFA, 0xFF, 0x36, 0x02, 0xFA, 0xFA, 0xFF};
    stream.insert(stream.end(), junk.begin(), junk.begin() + static_cast<std::ptrdiff_t>(rng() % junk.size()));
    const auto m = message(k);
    stream.insert(stream.end(), m.begin(), m.end());
  }
  const std::vector<std::uint8_t> tail{0xFA, 0xFF, 0x36, 0xFF, 0x09, 0x00};  // false 2304-byte frame: oversize
  stream.insert(stream.begin(), tail.begin(), tail.end());
  XsensParserStats stats;
  EXPECT_EQ(parse_counters(stream, {1, 9, 31}, &stats), range(0, 40));
  EXPECT_GE(stats.oversize, 1u);
  EXPECT_GT(stats.bytes_skipped, 0u);
}

TEST(XsensMt, RandomBytesNeverCrashAndMessagesSurvive) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  // 1) pure noise, 256 kB, random chunk sizes: whatever frames by chance must decode or fail cleanly.
  {
    std::vector<std::uint8_t> noise(256 * 1024);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? (rng() % 2 ? 0xFA : 0xFF) : byte(rng));
    XsensFrameParser parser;
    std::size_t pos = 0;
    while (pos < noise.size()) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 700, noise.size() - pos);
      parser.push(noise.data() + pos, n);
      pos += n;
      while (auto m = parser.next()) {
        XsensMtData2 d;
        std::string error;
        decode_mtdata2(m->data, m->size, &d, &error);
      }
      EXPECT_LE(parser.buffered(), xsens::kMaxPayload + 7 + 700);
    }
  }
  // 2) valid messages in noise: a random byte run can fake a header that swallows a message only if its
  // checksum also matches (1 in 256), so nearly all survive.
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 500; ++k) {
    const int junk = static_cast<int>(rng() % 20);
    for (int j = 0; j < junk; ++j) stream.push_back(static_cast<std::uint8_t>(byte(rng)));
    const auto m = message(k);
    stream.insert(stream.end(), m.begin(), m.end());
  }
  const std::vector<int> got = parse_counters(stream, {13, 1, 200});
  EXPECT_GE(got.size(), 490u);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_LT(got[i - 1], got[i]);  // in order, no duplicates
}

TEST(XsensMt, RandomPayloadsDecodeOrFailWithAReason) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<std::uint8_t> payload(rng() % 64);
    for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
    if (!payload.empty() && trial % 2) payload[0] = 0x80;  // steer towards known identifiers
    XsensMtData2 d;
    std::string error;
    if (!decode_mtdata2(payload.data(), payload.size(), &d, &error)) {
      EXPECT_NE(error.find("MTData2 item"), std::string::npos);
    }
  }
}

TEST(XsensMt, DecodeErrorsNameTheItem) {
  XsensMtData2 d;
  std::string error;
  const std::vector<std::uint8_t> short_gyro{0x80, 0x20, 0x08, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_FALSE(decode_mtdata2(short_gyro.data(), short_gyro.size(), &d, &error));
  EXPECT_NE(error.find("0x8020 has 8 bytes, expected 12"), std::string::npos) << error;
  const std::vector<std::uint8_t> overrun{0x10, 0x20, 0x02, 0x00};
  EXPECT_FALSE(decode_mtdata2(overrun.data(), overrun.size(), &d, &error));
  EXPECT_NE(error.find("claims 2 bytes, 1 left"), std::string::npos) << error;
  std::vector<std::uint8_t> nan_acc{0x40, 0x20, 0x0C, 0x7F, 0xC0, 0x00, 0x00, 0x7F, 0xC0, 0x00, 0x00, 0x7F, 0xC0, 0x00, 0x00};
  EXPECT_FALSE(decode_mtdata2(nan_acc.data(), nan_acc.size(), &d, &error));
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  const std::vector<std::uint8_t> fixed_point{0x80, 0x21, 0x0C, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3};
  ASSERT_TRUE(decode_mtdata2(fixed_point.data(), fixed_point.size(), &d, &error));
  EXPECT_EQ(d.unsupported_items, 1);
  EXPECT_FALSE(d.rate_of_turn);
}

TEST(XsensImu, RatesFromIncrementsAndSampleTimeUnwrap) {
  XsensImuConverter conv;
  const Vec3 w(0.2, -0.1, 0.5), a(0.3, 0.1, 9.8);
  const std::uint32_t t0 = 0xFFFFFFFFu - 150;  // wraps after the second sample
  Timestamp prev = 0;
  for (int k = 0; k < 5; ++k) {
    XsensMtData2 p;
    p.packet_counter = static_cast<std::uint16_t>(65534 + k + (k >= 3 ? 2 : 0));  // wraps, loses 2 packets
    p.sample_time_fine = t0 + 100u * static_cast<std::uint32_t>(k);  // 100 Hz
    p.delta_q = so3_exp(w * 0.01);
    p.delta_v = a * 0.01;
    const Timestamp arrival = 5'000'000'000LL + k * 10'000'000LL + (k % 2) * 3'000'000;  // 0/3 ms jitter
    auto s = conv.convert(p, arrival);
    ASSERT_TRUE(s);
    EXPECT_LT((s->gyro - w).norm(), 1e-9);
    EXPECT_LT((s->accel - a).norm(), 1e-9);
    EXPECT_LE(s->t, arrival);
    if (k > 0) {
      EXPECT_NEAR(s->t - prev, 10'000'000, 2100);  // device clock: 3 ms jitter removed (2 µs drift leak), wrap unwrapped
    }
    prev = s->t;
  }
  EXPECT_EQ(conv.lost_packets(), 2u);
  XsensMtData2 counter_only;
  counter_only.packet_counter = 1;
  EXPECT_FALSE(conv.convert(counter_only, 6'000'000'000LL));
}

}  // namespace
}  // namespace vinav::live
