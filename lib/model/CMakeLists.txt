smartway_library(model
  SOURCES checkpoint.cpp checkpoint_file.cpp encoders.cpp nms.cpp predictor.cpp torchscript_export.cpp torch_archive.cpp waypoint_model.cpp weights.cpp
  DEPS smartway_core
  TORCH)
