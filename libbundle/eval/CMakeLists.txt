# ATE, RPE (TUM benchmark definitions), trajectory plots, mesh accuracy and
# completeness.
bundle_add_library(NAME eval
  SOURCES trajectory_eval.cc trajectory_plot.cc mesh_eval.cc svg_chart.cc
          html_report.cc
  PUBLIC_DEPS Bundle::geometry Bundle::io
  PRIVATE_DEPS Bundle::util)
