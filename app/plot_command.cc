// dtd3 plot: the training curves of a run directory as PNG files, from its
// metrics.jsonl (common/plot/run_plots.h). Needs no DDS and no running
// process; `dtd3 launch` calls the same function when a run ends.
#include <cstdio>
#include <memory>
#include <string>

#include "app/command.h"
#include "common/plot/run_plots.h"

namespace dtd3::app {
namespace {

struct PlotArgs {
  std::string run_dir;
  std::string out_dir;
};

int RunPlot(const PlotArgs& args) {
  plot::RunPlots plots;
  try {
    plots = plot::PlotRun(args.run_dir, args.out_dir);
  } catch (const plot::MetricsError& e) {
    throw BadInput{e.what()};
  }
  std::printf("%s\n", plot::Summary(plots).c_str());
  for (const std::string& png : plots.pngs) std::printf("wrote %s\n", png.c_str());
  return kExitOk;
}

}  // namespace

Command AddPlotCommand(CLI::App* parent) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* app = parent->add_subcommand(
      "plot", "training curves of a run as PNG: <RUN_DIR>/metrics.jsonl against total env steps");
  app->add_option("RUN_DIR", args->run_dir, "run directory (holds metrics.jsonl, written by dtd3 launch)")->required();
  app->add_option("--out", args->out_dir, "where to write the PNG files (default: RUN_DIR/plots)")->type_name("DIR");
  return {app, [args] { return RunPlot(*args); }};
}

}  // namespace dtd3::app
