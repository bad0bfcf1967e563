smartway_library(train
  SOURCES distributed.cpp evaluation.cpp feature_cache.cpp loss.cpp trainer.cpp
  DEPS smartway_data smartway_model smartway_eval
  TORCH)
