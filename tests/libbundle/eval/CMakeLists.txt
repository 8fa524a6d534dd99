foreach(name trajectory_eval_test trajectory_plot_test mesh_eval_test
    svg_chart_test html_report_test)
  bundle_add_test(SOURCE ${name}.cc DEPS Bundle::eval)
endforeach()
