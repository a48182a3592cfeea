// The numbered copies of the learner's checkpoint: after each checkpoint
// <dir> the learner copies it to <dir>-<updates> and keeps the newest
// learner.checkpoints_kept of them. The copies are found on disk, not
// remembered, so those of an earlier learner process of the run (killed and
// restarted: it resumes from <dir>) are counted and pruned too; remembering
// only its own let every restart leave its copies behind until the run's
// disk was full (found by the chaos soak, docs/SOAK.md). Newest by
// modification time, then by number: a learner that started afresh counts
// its updates from 0 again. Torch-free.
#ifndef DTD3_LEARNER_CHECKPOINT_COPIES_H_
#define DTD3_LEARNER_CHECKPOINT_COPIES_H_

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <tuple>
#include <vector>

namespace dtd3::learner {

// The directories <dir>-<digits> beside `dir`, oldest first.
inline std::vector<std::filesystem::path> CheckpointCopies(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path base(dir);
  const std::string prefix = base.filename().string() + "-";
  struct Copy {
    fs::file_time_type time;
    unsigned long long updates;
    fs::path path;
  };
  std::vector<Copy> copies;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(base.parent_path().empty() ? "." : base.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 19 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code dir_ec, time_ec;
    if (!e.is_directory(dir_ec)) continue;
    const fs::file_time_type time = fs::last_write_time(e.path(), time_ec);
    copies.push_back({time_ec ? fs::file_time_type::min() : time, std::stoull(digits), e.path()});
  }
  std::sort(copies.begin(), copies.end(),
            [](const Copy& a, const Copy& b) { return std::tie(a.time, a.updates) < std::tie(b.time, b.updates); });
  std::vector<fs::path> out;
  for (Copy& c : copies) out.push_back(std::move(c.path));
  return out;
}

// Removes all but the newest `keep` copies (keep >= 0); returns how many it
// removed. A copy that cannot be removed is left and not counted.
inline int PruneCheckpointCopies(const std::string& dir, int keep) {
  const std::vector<std::filesystem::path> copies = CheckpointCopies(dir);
  int removed = 0;
  for (size_t i = 0; i + static_cast<size_t>(std::max(keep, 0)) < copies.size(); ++i) {
    std::error_code ec;
    std::filesystem::remove_all(copies[i], ec);
    removed += ec ? 0 : 1;
  }
  return removed;
}

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_CHECKPOINT_COPIES_H_
