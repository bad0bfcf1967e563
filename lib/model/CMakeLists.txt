smartway_library(model
  SOURCES encoders.cpp nms.cpp predictor.cpp torchscript_export.cpp waypoint_model.cpp weights.cpp
  DEPS smartway_core
  TORCH)
