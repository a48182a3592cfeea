// Several PNG pictures side by side in one PNG (Cairo): a grid of
// `columns` tiles, each picture scaled to fit its tile under its label, and
// a title on top. `dtd3 experiment` draws the same evaluation episode for
// every agent and planner this way. A missing or unreadable picture leaves
// its tile blank with "(no picture)" under its label. Safe to call from
// one thread at a time.
#ifndef DTD3_COMMON_RENDER_MONTAGE_H_
#define DTD3_COMMON_RENDER_MONTAGE_H_

#include <string>
#include <vector>

namespace dtd3::render {

// pictures[i] is labelled labels[i] (the same size; std::invalid_argument
// otherwise, or for columns < 1 or a tile outside [64, 4096] px). Throws
// std::runtime_error if `path` cannot be written.
void WriteMontagePng(const std::vector<std::string>& pictures, const std::vector<std::string>& labels, int columns,
                     const std::string& title, const std::string& path, int tile_px = 420);

}  // namespace dtd3::render

#endif  // DTD3_COMMON_RENDER_MONTAGE_H_
