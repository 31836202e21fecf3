// ImuStream implementations (Xsens MTData2, CSV lines) and the "xsens:…" / "csv:…" spec parser.
#include "vinav/sensors/live/imu_stream.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/imu_csv_line.h"
#include "vinav/sensors/live/device_error.h"

namespace vinav::live {

namespace {

constexpr std::size_t kChunk = 4096;
constexpr std::size_t kMaxLine = 4096;

class XsensStream final : public ImuStream {
 public:
  XsensStream(ByteStream bytes, const HostClock& clock, const ImuStreamOptions& options)
      : bytes_(std::move(bytes)), clock_(clock), converter_(options.xsens) {}

  Status next(ImuSample* out, std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (drain(out)) return Status::Sample;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      std::size_t n = 0;
      const ByteStream::Read r = bytes_.read_some(chunk_.data(), chunk_.size(), &n, std::max(left, std::chrono::milliseconds(0)));
      if (r == ByteStream::Read::End) return Status::End;
      if (r == ByteStream::Read::Timeout) {
        if (left.count() <= 0) return Status::Timeout;
        continue;
      }
      arrival_ = clock_.now();
      stats_.bytes += n;
      parser_.push(chunk_.data(), n);
    }
  }
  const std::string& name() const override { return bytes_.name(); }
  ImuStreamStats stats() const override {
    ImuStreamStats s = stats_;
    s.framing = parser_.stats();
    s.lost_packets = converter_.lost_packets();
    return s;
  }

 private:
  bool drain(ImuSample* out) {
    while (std::optional<XsensMessage> m = parser_.next()) {
      if (m->message_id != xsens::kMidMtData2) {
        ++stats_.other_messages;
        continue;
      }
      XsensMtData2 packet;
      std::string error;
      if (!decode_mtdata2(m->data, m->size, &packet, &error)) {
        if (stats_.bad_records++ == 0) stats_.first_bad = bytes_.name() + ": " + error;
        continue;
      }
      if (std::optional<ImuSample> s = converter_.convert(packet, arrival_)) {
        *out = *s;
        ++stats_.samples;
        return true;
      }
    }
    return false;
  }

  ByteStream bytes_;
  const HostClock& clock_;
  XsensFrameParser parser_;
  XsensImuConverter converter_;
  std::array<std::uint8_t, kChunk> chunk_{};
  Timestamp arrival_ = 0;
  ImuStreamStats stats_;
};

class CsvStream final : public ImuStream {
 public:
  CsvStream(ByteStream bytes, const HostClock& clock, const ImuStreamOptions& options)
      : bytes_(std::move(bytes)),
        clock_(clock),
        options_(options),
        parser_(bytes_.name(), BadRecordPolicy{options.skip_bad}) {
    line_.reserve(kMaxLine);
    pending_.reserve(2 * kChunk);
  }

  Status next(ImuSample* out, std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (drain(out)) return Status::Sample;
      if (ended_) return Status::End;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      std::size_t n = 0;
      const ByteStream::Read r = bytes_.read_some(chunk_.data(), chunk_.size(), &n, std::max(left, std::chrono::milliseconds(0)));
      if (r == ByteStream::Read::End) {
        ended_ = true;
        pending_.push_back('\n');  // a last line without a newline still counts
        continue;
      }
      if (r == ByteStream::Read::Timeout) {
        if (left.count() <= 0) return Status::Timeout;
        continue;
      }
      arrival_ = clock_.now();
      stats_.bytes += n;
      pending_.erase(0, pos_);  // everything before pos_ was consumed by drain()
      pos_ = 0;
      pending_.append(reinterpret_cast<const char*>(chunk_.data()), n);
    }
  }
  const std::string& name() const override { return bytes_.name(); }
  ImuStreamStats stats() const override {
    ImuStreamStats s = stats_;
    s.bad_records = parser_.skipped().skipped + overlong_;
    if (s.first_bad.empty()) s.first_bad = parser_.skipped().first_reason;
    return s;
  }

 private:
  bool drain(ImuSample* out) {
    while (pos_ < pending_.size()) {
      const char c = pending_[pos_++];
      if (c != '\n') {
        if (line_.size() < kMaxLine) line_.push_back(c);
        else overflow_ = true;
        continue;
      }
      ++line_no_;
      if (overflow_) {
        const std::string what = bytes_.name() + ":" + std::to_string(line_no_) + ": line longer than " +
                                 std::to_string(kMaxLine) + " characters";
        line_.clear();
        overflow_ = false;
        if (!options_.skip_bad) throw InputError(bytes_.name(), line_no_, "line longer than 4096 characters");
        if (overlong_++ == 0 && stats_.first_bad.empty()) stats_.first_bad = what;
        continue;
      }
      std::optional<ImuSample> s = parser_.parse(line_, line_no_);
      line_.clear();
      if (!s) continue;
      if (options_.csv_host_stamps) s->t = std::max(arrival_, last_t_ + 1);
      last_t_ = s->t;
      *out = *s;
      ++stats_.samples;
      return true;
    }
    return false;
  }

  ByteStream bytes_;
  const HostClock& clock_;
  ImuStreamOptions options_;
  ImuCsvLineParser parser_;
  std::array<std::uint8_t, kChunk> chunk_{};
  std::string pending_;  // bytes read, not yet split into lines; [0, pos_) consumed
  std::size_t pos_ = 0;
  std::string line_;
  bool overflow_ = false, ended_ = false;
  int line_no_ = 0;
  std::uint64_t overlong_ = 0;
  Timestamp arrival_ = 0, last_t_ = 0;
  ImuStreamStats stats_;
};

/// "PATH@BAUD" → (PATH, BAUD); no '@': (spec, default_baud).
std::pair<std::string, int> split_baud(const std::string& spec, int default_baud) {
  const std::size_t at = spec.rfind('@');
  if (at == std::string::npos) return {spec, default_baud};
  const std::string digits = spec.substr(at + 1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 8)
    throw std::invalid_argument("IMU '" + spec + "': '" + digits + "' after '@' is not a baud rate");
  return {spec.substr(0, at), std::stoi(digits)};
}

bool is_character_device(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

ByteStream open_plain(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) throw DeviceError(DeviceError::Kind::NotFound, path + ": no such file or port");
    if (err == EACCES) throw DeviceError(DeviceError::Kind::PermissionDenied, path + ": permission denied");
    throw DeviceError(DeviceError::Kind::Io, path + ": cannot open: " + std::strerror(err));
  }
  return ByteStream(fd, true, path);
}

}  // namespace

std::unique_ptr<ImuStream> make_xsens_stream(ByteStream bytes, const HostClock& clock, const ImuStreamOptions& options) {
  std::string error;
  if (!options.xsens.IsValid(&error)) throw std::invalid_argument("xsens: " + error);
  return std::make_unique<XsensStream>(std::move(bytes), clock, options);
}

std::unique_ptr<ImuStream> make_csv_stream(ByteStream bytes, const HostClock& clock, const ImuStreamOptions& options) {
  return std::make_unique<CsvStream>(std::move(bytes), clock, options);
}

std::unique_ptr<ImuStream> open_imu_stream(const std::string& spec, const HostClock& clock,
                                           const ImuStreamOptions& options) {
  const std::size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? "" : spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if ((kind != "xsens" && kind != "csv") || rest.empty())
    throw std::invalid_argument("IMU '" + spec + "': expected xsens:PORT[@BAUD], csv:- or csv:PORT|FILE");
  if (kind == "csv" && rest == "-") return make_csv_stream(standard_input(), clock, options);
  const auto [path, baud] = split_baud(rest, options.baud);
  if (kind == "xsens") return make_xsens_stream(open_serial_port(path, baud), clock, options);
  // CSV: a serial port is set up through termios, a file or named pipe is read as it is.
  if (is_character_device(path)) return make_csv_stream(open_serial_port(path, baud), clock, options);
  return make_csv_stream(open_plain(path), clock, options);
}

}  // namespace vinav::live
