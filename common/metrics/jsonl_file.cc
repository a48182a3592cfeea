#include "common/metrics/jsonl_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace dtd3::metrics {

JsonlFile::JsonlFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path + " for appending: " + std::strerror(errno));
}

JsonlFile::~JsonlFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool JsonlFile::Append(const std::string& line) {
  struct stat st;
  const off_t before = ::fstat(fd_, &st) == 0 ? st.st_size : -1;
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      last_error_ = n < 0 ? std::strerror(errno) : "wrote nothing";
      // Nothing of a line that did not fit stays: the next line starts
      // where this one would have.
      if (done > 0 && before >= 0 && ::ftruncate(fd_, before) != 0) last_error_ += "; and cannot cut it off";
      ++dropped_;
      return false;
    }
    done += static_cast<size_t>(n);
  }
  ++written_;
  return true;
}

}  // namespace dtd3::metrics
