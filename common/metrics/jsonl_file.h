// JsonlFile: the run's metrics.jsonl, appended one whole line at a time.
//
// A write that fails (a full disk) loses that line only: the file keeps no
// part of it (a partial write is cut off again), the next line is tried as
// usual, and the lines lost are counted. An std::ofstream would instead
// stop writing for good after its first failure and keep half a line,
// which the plot reader refuses (found by deploy/soak.sh; docs/SOAK.md).
//
// Not thread-safe. Transport-free.
#ifndef DTD3_COMMON_METRICS_JSONL_FILE_H_
#define DTD3_COMMON_METRICS_JSONL_FILE_H_

#include <cstdint>
#include <string>

namespace dtd3::metrics {

class JsonlFile {
 public:
  // Opens `path` for appending (created if missing); throws
  // std::runtime_error naming it if it cannot be opened.
  explicit JsonlFile(const std::string& path);
  ~JsonlFile();
  JsonlFile(const JsonlFile&) = delete;
  JsonlFile& operator=(const JsonlFile&) = delete;

  // Appends `line` (which ends with '\n'); false if it could not be written
  // whole (then nothing of it stays), with the reason in last_error().
  bool Append(const std::string& line);

  uint64_t written() const { return written_; }
  uint64_t dropped() const { return dropped_; }
  const std::string& last_error() const { return last_error_; }

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t written_ = 0;
  uint64_t dropped_ = 0;
  std::string last_error_;
};

}  // namespace dtd3::metrics

#endif  // DTD3_COMMON_METRICS_JSONL_FILE_H_
