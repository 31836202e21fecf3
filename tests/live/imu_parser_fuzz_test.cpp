// Deterministic mutation fuzzing of the live IMU parsers: the Xsens MT framing + MTData2 decoder, and the IMU CSV
// line parser. Valid inputs (MTData2 packets as an MTi streams them; real EuRoC lines from tests/data) are corrupted
// by seeded byte flips, insertions, deletions and truncations; each run checks what the parser accepts and that it
// finds the valid input after the damage again. Complements the random-bytes tests in xsens_mt_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "test_utils.h"
#include "vinav/sensors/imu_csv_line.h"
#include "vinav/sensors/live/xsens_mt.h"

namespace vinav::live {
namespace {

using Bytes = std::vector<std::uint8_t>;

/// A random edit of the bytes: flips, overwrites (often with the framing bytes 0xFA/0xFF), insertions (sometimes of
/// a false header, extended length included), deletions, truncation.
template <typename Seq, typename Rng>
void mutate(Seq* s, Rng& rng, const Seq& specials) {
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const std::size_t n = s->size();
    const std::size_t at = n ? rng() % n : 0;
    switch (rng() % 6) {
      case 0:
        if (n) (*s)[at] = static_cast<typename Seq::value_type>((*s)[at] ^ (1u << (rng() % 8)));
        break;
      case 1:
        if (n) (*s)[at] = rng() % 2 ? specials[rng() % specials.size()] : static_cast<typename Seq::value_type>(rng());
        break;
      case 2: {
        Seq ins(static_cast<std::size_t>(1 + rng() % 8), typename Seq::value_type{});
        for (auto& b : ins) b = rng() % 2 ? specials[rng() % specials.size()] : static_cast<typename Seq::value_type>(rng());
        s->insert(s->begin() + static_cast<std::ptrdiff_t>(n ? at : 0), ins.begin(), ins.end());
        break;
      }
      case 3:
        s->insert(s->begin() + static_cast<std::ptrdiff_t>(n ? at : 0), specials.begin(), specials.end());
        break;
      case 4:
        if (n) s->erase(s->begin() + static_cast<std::ptrdiff_t>(at),
                        s->begin() + static_cast<std::ptrdiff_t>(std::min(n, at + 1 + rng() % 8)));
        break;
      default:
        s->resize(n ? rng() % n : 0);
        break;
    }
  }
}

/// MTData2 packets as an MTi-100 streams them at 100 Hz: counter, sample time, delta-q/delta-v or rates, float32
/// or float64; every 7th with an unknown 600-byte item, so that it needs the extended length.
Bytes mt_packet(int k) {
  XsensMtData2 p;
  p.packet_counter = static_cast<std::uint16_t>(k);
  p.sample_time_fine = static_cast<std::uint32_t>(3'000'000 + 100 * k);
  const double a = 0.01 * k;
  if (k % 3) {
    p.delta_q = Quat(Eigen::AngleAxisd(1e-3 * std::sin(a), Vec3(0.3, -0.2, 0.9).normalized()));
    p.delta_v = Vec3(1e-3 * std::cos(a), 2e-4, 0.0981);
  } else {
    p.rate_of_turn = Vec3(0.1 * std::sin(a), -0.05, 0.2 * std::cos(a));
    p.acceleration = Vec3(0.3 * std::cos(a), 0.02, 9.81);
  }
  Bytes data = encode_mtdata2(p, k % 2 == 0);
  if (k % 7 == 3) {
    const Bytes unknown_item{0x70, 0x10, 200};  // an identifier vinav does not read: skipped by the decoder
    for (int i = 0; i < 3; ++i) {
      data.insert(data.end(), unknown_item.begin(), unknown_item.end());
      for (int j = 0; j < 200; ++j) data.push_back(static_cast<std::uint8_t>(k * 31 + j));
    }
  }
  return encode_xsens_message(xsens::kMidMtData2, data);
}

struct Span {
  std::size_t start = 0, size = 0;
  std::size_t end() const { return start + size; }
};

TEST(ImuParserFuzz, XsensMutatedPacketsAreRejectedOrValidAndTheStreamResynchronises) {
  std::mt19937 rng(20261217);
  const Bytes specials{xsens::kPreamble, xsens::kBusId, xsens::kMidMtData2, 0xFF, 0x07, 0xF0};
  std::size_t accepted_mutants = 0, swallowed = 0, trailing_total = 0;
  constexpr int kIterations = 20000;
  for (int it = 0; it < kIterations; ++it) {
    // leading valid packets | one mutated packet | trailing valid packets | zeros (the line carries on: every
    // candidate frame gets enough bytes to be decided)
    Bytes stream;
    std::vector<Span> leading, trailing;
    const int k0 = static_cast<int>(rng() % 1000);
    int k = k0;
    auto append_valid = [&](std::vector<Span>* spans) {
      const Bytes p = mt_packet(k++);
      spans->push_back(Span{stream.size(), p.size()});
      stream.insert(stream.end(), p.begin(), p.end());
    };
    for (int i = 0, n = 1 + static_cast<int>(rng() % 3); i < n; ++i) append_valid(&leading);
    Bytes bad = mt_packet(k++);
    mutate(&bad, rng, specials);
    const Span corrupted{stream.size(), bad.size()};
    stream.insert(stream.end(), bad.begin(), bad.end());
    for (int i = 0, n = 2 + static_cast<int>(rng() % 4); i < n; ++i) append_valid(&trailing);
    stream.resize(stream.size() + xsens::kMaxPayload + 8, 0x00);

    // Push in random chunks; locate every returned frame in the stream: the parser only skips bytes or consumes
    // whole frames, so a frame starts after everything skipped and consumed before it.
    XsensFrameParser parser;
    std::vector<Span> got;
    std::size_t consumed = 0, pos = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 300, stream.size() - pos);
      parser.push(stream.data() + pos, n);
      pos += n;
      while (auto m = parser.next()) {
        ASSERT_LE(got.size(), pos / 5) << "more frames than the bytes can hold: iteration " << it;
        ASSERT_LE(m->size, xsens::kMaxPayload);
        const std::size_t start = parser.stats().bytes_skipped + consumed;
        const std::size_t header = stream[start + 3] == 0xFF ? 6 : 4;  // LEN 0xFF: extended length follows
        const Span frame{start, header + m->size + 1};
        ASSERT_LE(frame.end(), pos) << "iteration " << it;
        // The frame as it is in the stream: preamble, bus id, length field, data, and a checksum that holds.
        EXPECT_EQ(stream[start], xsens::kPreamble);
        EXPECT_EQ(stream[start + 1], m->bus_id);
        EXPECT_EQ(stream[start + 2], m->message_id);
        EXPECT_TRUE(std::equal(m->data, m->data + m->size, stream.begin() + static_cast<std::ptrdiff_t>(start + header)));
        std::uint8_t sum = 0;
        for (std::size_t i = start + 1; i < frame.end(); ++i) sum = static_cast<std::uint8_t>(sum + stream[i]);
        EXPECT_EQ(sum, 0) << "iteration " << it;
        XsensMtData2 d;
        std::string error;
        if (m->message_id == xsens::kMidMtData2 && !decode_mtdata2(m->data, m->size, &d, &error)) {
          EXPECT_EQ(error.rfind("MTData2 item ", 0), 0u) << error;
        }
        if (d.acceleration) {
          EXPECT_TRUE(d.acceleration->allFinite());
        }
        if (d.delta_q) {
          EXPECT_NEAR(d.delta_q->norm(), 1.0, 1e-9);
        }
        consumed += frame.size;
        got.push_back(frame);
      }
    }
    EXPECT_LE(parser.buffered(), xsens::kMaxPayload + 8) << "iteration " << it;

    auto returned_exactly = [&](const Span& s) {
      for (const Span& g : got)
        if (g.start == s.start && g.size == s.size) return true;
      return false;
    };
    auto overlapped = [&](const Span& s) {
      for (const Span& g : got)
        if (g.start < s.end() && s.start < g.end()) return true;
      return false;
    };
    for (const Span& s : leading) ASSERT_TRUE(returned_exactly(s)) << "leading packet lost, iteration " << it;
    for (const Span& g : got)
      if (g.start >= corrupted.start && g.start < corrupted.end()) ++accepted_mutants;
    // A trailing packet is lost only under a frame that passed its checksum by chance (1 in 256 per false start).
    for (const Span& s : trailing) {
      ++trailing_total;
      if (returned_exactly(s)) continue;
      EXPECT_TRUE(overlapped(s)) << "trailing packet not recovered, iteration " << it;
      ++swallowed;
    }
  }
  // Measured with this seed: 135 of 70,182 trailing packets under a by-chance frame, 143 frames accepted from the
  // mutated bytes (edits that leave a frame intact, e.g. bytes inserted before its preamble).
  EXPECT_LT(swallowed, trailing_total / 200) << swallowed << " of " << trailing_total;
  EXPECT_GT(accepted_mutants, 0u);
  EXPECT_LT(accepted_mutants, kIterations / 50u) << accepted_mutants;
}

/// Real EuRoC lines (tests/data/euroc_30s/imu0.csv, CRLF kept): the header and the first records.
std::vector<std::string> euroc_lines(int n) {
  std::ifstream in(test::data_path("euroc_30s/imu0.csv"));
  std::vector<std::string> lines;
  std::string line;
  while (static_cast<int>(lines.size()) < n + 1 && std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(ImuParserFuzz, CsvMutatedLinesAreRejectedWithTheLineOrParsedToFiniteIncreasingSamples) {
  const std::vector<std::string> lines = euroc_lines(400);
  ASSERT_EQ(lines.size(), 401u);
  ASSERT_EQ(lines[0][0], '#');
  std::mt19937 rng(1217);
  const std::string specials = ",.-+e\r #nNaIif0123456789";
  const std::string source = "/dev/ttyUSB0";
  int rejected = 0, accepted = 0;
  for (int it = 0; it < 20000; ++it) {
    ImuCsvLineParser parser(source);
    const std::size_t first = 1 + rng() % (lines.size() - 8);
    Timestamp last = std::numeric_limits<Timestamp>::min();
    auto feed = [&](const std::string& line, int line_no, bool must_parse) {
      try {
        const std::optional<ImuSample> s = parser.parse(line, line_no);
        if (must_parse) {
          EXPECT_TRUE(s.has_value()) << line;
        }
        if (s) {
          EXPECT_GT(s->t, last) << line;
          EXPECT_TRUE(s->gyro.allFinite() && s->accel.allFinite()) << line;
          last = s->t;
        }
        return true;
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), source);
        EXPECT_EQ(e.line(), line_no);
        EXPECT_FALSE(e.detail().empty());
        EXPECT_EQ(std::string(e.what()).rfind(source + ":" + std::to_string(line_no) + ":", 0), 0u) << e.what();
        return false;
      }
    };
    int no = 1;
    feed(lines[0], no++, false);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(feed(lines[first + i], no++, true));
    std::string bad = lines[first + 3];
    mutate(&bad, rng, specials);
    const Timestamp before = last;
    if (feed(bad, no++, false)) ++accepted;
    else ++rejected;
    // The records after it parse as they are, unless the mutant was taken with a stamp at or beyond theirs (a
    // digit more in the stamp): then they fail with the reason and the line.
    const bool stamp_jumped = last != before;
    for (int i = 4; i < 7; ++i) {
      const std::string& line = lines[first + i];
      const Timestamp t = std::stoll(line.substr(0, line.find(',')));
      if (!stamp_jumped || t > last) {
        EXPECT_TRUE(feed(line, no++, true)) << "after mutant '" << bad << "'";
      } else {
        try {
          parser.parse(line, no);
          ADD_FAILURE() << "a stamp not after " << last << " was accepted: " << line;
        } catch (const InputError& e) {
          EXPECT_EQ(e.line(), no);
        }
        ++no;
      }
    }
  }
  EXPECT_GT(rejected, 10000) << rejected;  // measured: 18,384 rejected, 1,616 taken (comments, blanks, valid edits)
  EXPECT_GT(accepted, 100) << accepted;
}

}  // namespace
}  // namespace vinav::live
