smartway_library(nav
  SOURCES episode.cpp episode_generator.cpp navigator.cpp runner.cpp scene_assets.cpp top_down.cpp vln_evaluation.cpp
  DEPS smartway_core smartway_sim smartway_data smartway_model smartway_eval ZLIB::ZLIB
  TORCH)
