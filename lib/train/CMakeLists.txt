smartway_library(train
  SOURCES baselines.cpp distributed.cpp feature_cache.cpp trainer.cpp
  DEPS smartway_data smartway_model smartway_eval
  TORCH)
