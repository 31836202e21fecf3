// Xsens MT binary protocol (MT Low-Level Communication Protocol): message framing with resynchronisation, and the
// MTData2 data packets an MTi streams (packet counter, sample time fine, rate of turn, acceleration, delta-q,
// delta-v), as a pure byte-stream parser with no I/O.
//
// A message is   0xFA (preamble) | BID (bus id, 0xFF for a directly connected MT) | MID | LEN | [EXTLEN hi, lo]
//                | LEN data bytes | CS,
// with LEN = 0xFF meaning "extended": the length is then the 16-bit big-endian EXTLEN (at most 2048 here), and
// CS chosen so that BID + MID + LEN (+ EXTLEN bytes) + data + CS ≡ 0 (mod 256).
// MTData2 (MID 0x36) data is a sequence of items  XDI (16-bit big-endian data identifier) | size (1 byte) | value,
// values big-endian; the two low bits of an XDI give its precision (0: float32, 3: float64; the fixed-point
// formats 1 and 2 are counted as unsupported), bits 2-3 the coordinate system (not used for sensor-frame data).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vinav/sensors/geometry.h"

namespace vinav::live {

namespace xsens {
inline constexpr std::uint8_t kPreamble = 0xFA;
inline constexpr std::uint8_t kBusId = 0xFF;
inline constexpr std::uint8_t kMidMtData2 = 0x36;
inline constexpr std::size_t kMaxPayload = 2048;  ///< longest extended payload accepted (larger: a false sync)
// Data identifiers (precision bits cleared).
inline constexpr std::uint16_t kPacketCounter = 0x1020;    ///< uint16
inline constexpr std::uint16_t kSampleTimeFine = 0x1060;   ///< uint32, 10 kHz ticks
inline constexpr std::uint16_t kAcceleration = 0x4020;     ///< 3 reals, m/s^2, sensor frame
inline constexpr std::uint16_t kDeltaV = 0x4010;           ///< 3 reals, m/s over one sample interval
inline constexpr std::uint16_t kRateOfTurn = 0x8020;       ///< 3 reals, rad/s, sensor frame
inline constexpr std::uint16_t kDeltaQ = 0x8030;           ///< 4 reals q0 (w), q1, q2, q3 over one interval
inline constexpr double kSampleTimeFineHz = 10000.0;
}  // namespace xsens

/// One framed message, checksum verified. data points into the parser's buffer: valid until the next call.
struct XsensMessage {
  std::uint8_t bus_id = 0, message_id = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

struct XsensParserStats {
  std::size_t messages = 0;          ///< valid messages returned
  std::size_t checksum_errors = 0;   ///< candidate frames whose checksum failed (each costs a resync)
  std::size_t oversize = 0;          ///< candidate frames with an extended length above kMaxPayload
  std::size_t bytes_skipped = 0;     ///< bytes discarded while searching for a preamble
};

/// Framing state machine. push() bytes as they arrive (any chunking), then call next() until it returns nullopt.
/// On a bad checksum only the preamble byte is dropped and the search restarts right after it, so a truncated
/// message never takes the following good message with it. Memory is bounded by one maximal message plus the
/// largest chunk pushed; no allocation once the buffer has grown to that size.
class XsensFrameParser {
 public:
  XsensFrameParser();
  void push(const std::uint8_t* bytes, std::size_t n);
  std::optional<XsensMessage> next();
  const XsensParserStats& stats() const { return stats_; }
  /// Bytes held waiting for the rest of a message.
  std::size_t buffered() const { return buffer_.size() - head_; }

 private:
  std::vector<std::uint8_t> buffer_;
  std::size_t head_ = 0;
  XsensParserStats stats_;
};

/// The decoded content of one MTData2 message; fields the device did not send are empty.
struct XsensMtData2 {
  std::optional<std::uint16_t> packet_counter;
  std::optional<std::uint32_t> sample_time_fine;  ///< 10 kHz ticks (wraps after 2^32)
  std::optional<Vec3> rate_of_turn;               ///< rad/s
  std::optional<Vec3> acceleration;               ///< m/s^2
  std::optional<Quat> delta_q;                    ///< orientation increment over the sample interval
  std::optional<Vec3> delta_v;                    ///< velocity increment over the sample interval, m/s
  int unknown_items = 0;                          ///< items with an identifier not listed above (skipped)
  int unsupported_items = 0;                      ///< known items in fixed-point precision (skipped)
};

/// Decodes an MTData2 payload. False with a reason (item index, identifier, what is wrong) when an item runs past
/// the end, a known item has the wrong size for its precision, or a value is not finite.
bool decode_mtdata2(const std::uint8_t* data, std::size_t size, XsensMtData2* out, std::string* error);

/// The framed bytes of a message (preamble … checksum), extended length when size > 254. For tests, simulators,
/// and replaying recorded IMU logs through a serial port.
std::vector<std::uint8_t> encode_xsens_message(std::uint8_t message_id, const std::vector<std::uint8_t>& data,
                                               std::uint8_t bus_id = xsens::kBusId);
/// An MTData2 payload holding the fields that are set, in float32 (float64 when double_precision).
std::vector<std::uint8_t> encode_mtdata2(const XsensMtData2& fields, bool double_precision = false);

}  // namespace vinav::live
