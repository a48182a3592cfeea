# Training curves: metrics.jsonl into series, line charts as PNG (Cairo).
dtd3_library(dtd3_plot SOURCES metrics_series.cc line_chart.cc run_plots.cc DEPS PkgConfig::CAIRO)
dtd3_test(plot_test SOURCES metrics_series_test.cc line_chart_test.cc DEPS dtd3_plot)
