// Renders one evaluated episode to a PNG with Cairo: the arena, static
// obstacles, each threat's path (ending in its final disc), the UAV's path,
// start and goal, and the outcome in the title; when the trace has a
// perception front end's estimates, each track's estimated path and its
// predicted positions with their confidence. One call per picture; safe
// to call from one thread at a time.
#ifndef DTD3_COMMON_RENDER_EPISODE_RENDERER_H_
#define DTD3_COMMON_RENDER_EPISODE_RENDERER_H_

#include <string>

#include "common/eval/episode_trace.h"

namespace dtd3::render {

// Throws std::runtime_error if the file cannot be written.
void RenderEpisodePng(const eval::EpisodeTrace& trace, double arena_size_m, double goal_radius_m,
                      const std::string& title, const std::string& path, int size_px = 640);

}  // namespace dtd3::render

#endif  // DTD3_COMMON_RENDER_EPISODE_RENDERER_H_
