smartway_library(nav
  SOURCES episode.cpp episode_generator.cpp navigator.cpp navigator_registry.cpp runner.cpp scene_assets.cpp tagger.cpp
          turns.cpp
  DEPS smartway_core smartway_sim smartway_data smartway_model smartway_eval ZLIB::ZLIB
  TORCH)
