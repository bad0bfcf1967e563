smartway_library(model
  SOURCES encoders.cpp nms.cpp predictor.cpp waypoint_model.cpp weights.cpp
  DEPS smartway_core
  TORCH)
