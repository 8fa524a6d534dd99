# NIST StRD nonlinear regression problems on the generic solvers: the file
# reader, the model-expression parser (values, jets and symbolic derivatives)
# and the certified-value scoring of `bundlekit nist`.
bundle_add_library(NAME nist
  SOURCES expression.cc nist.cc
  PUBLIC_DEPS Bundle::solvers Bundle::util Ceres::ceres)
